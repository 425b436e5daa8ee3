#!/usr/bin/env python3
"""End-to-end tests of site_decider: the bundled scenarios, the broken-scenario corpus,
every output format (JSON against its schema, SVG parsed as XML and rendered to PNG,
GeoJSON, CSV), exit codes and all-or-nothing output writing.

usage: run_cli_tests.py SITE_DECIDER SOURCE_DIR GROUP    (GROUP: broken | data | outputs | trajectory)
Prints one line per case and closes with 'N passed, N failed'.
"""
import csv, glob, io, json, os, re, subprocess, sys, tempfile
import xml.etree.ElementTree as ET

exe, src, group = sys.argv[1], sys.argv[2], sys.argv[3]
passed = failed = 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print(f"PASS {name}")
    else:
        failed += 1
        print(f"FAIL {name}: {detail}")


def run(*args, timeout=900):
    p = subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def validate_schema(doc, schema):
    import jsonschema
    jsonschema.validate(doc, schema)


def check_svg(name, path, tmp):
    try:
        root = ET.parse(path).getroot()
        ok = root.tag.endswith("svg")
    except ET.ParseError as e:
        check(name + " parses as XML", False, str(e))
        return
    check(name + " parses as XML", ok, root.tag)
    png = os.path.join(tmp, os.path.basename(path) + ".png")
    r = subprocess.run(["rsvg-convert", path, "-o", png], capture_output=True, text=True)
    check(name + " renders to PNG", r.returncode == 0 and os.path.getsize(png) > 1000, r.stderr)


if group == "broken":
    files = sorted(glob.glob(os.path.join(src, "tests/cli/broken/*.yaml")))
    check("corpus has at least 30 broken scenarios", len(files) >= 30, str(len(files)))
    for f in files:
        head = open(f).readline()
        m = re.match(r"# expect: exit=(\d+) line=(\d+) key=(\S*)", head)
        want_exit, want_line, want_key = int(m.group(1)), int(m.group(2)), m.group(3)
        code, out, err = run("--map", f)
        name = os.path.basename(f)
        check(name + " exit code", code == want_exit, f"got {code}: {err.strip()}")
        mm = re.match(re.escape(f) + r":(\d+):(\d+): (.*)", err.strip())
        check(name + " message is FILE:LINE:COLUMN", mm is not None, err.strip())
        if mm:
            check(name + " names the line", int(mm.group(1)) == want_line, f"line {mm.group(1)} != {want_line}: {err.strip()}")
            if want_key:
                check(name + " names the key", f"'{want_key}'" in mm.group(3), err.strip())
        check(name + " prints nothing on stdout", out == "", out)
    code, out, err = run("--map", os.path.join(src, "does/not/exist.yaml"))
    check("missing file is refused", code != 0 and "exist.yaml" in err, err)
    code, out, err = run("--map", os.path.join(src, "data/paper_scenario.yaml"), "--no-such-flag")
    check("unknown flag is a usage error (exit 1)", code == 1, f"{code} {err}")
    code, out, err = run("--help")
    check("--help exits 0", code == 0 and "--map" in out, err)
    code, out, err = run("--version")
    check("--version exits 0", code == 0 and "site_decider" in out, out + err)

elif group == "data":
    expect = {"paper_scenario.yaml": 0, "dense_craters.yaml": 0, "overlapping_rocks.yaml": 0,
              "enclosed_target.yaml": 3}
    for name, want in expect.items():
        code, out, err = run("--map", os.path.join(src, "data", name))
        check(f"{name} exit {want}", code == want, f"got {code}: {err}")
    code, out, err = run("--map", os.path.join(src, "data/paper_scenario.yaml"))
    check("paper scenario chooses candidate 61", "candidate 61 at (-10.9949, -0.5762) km" in out, out)
    code, out, err = run("--map", os.path.join(src, "data/enclosed_target.yaml"))
    check("enclosed target says so", "target_enclosed" in err, err)
    code, out, err = run("--map", os.path.join(src, "data/paper_scenario.yaml"), "--quiet")
    check("--quiet prints nothing", code == 0 and out == "" and err == "", out + err)
    code, out, err = run("--map", os.path.join(src, "data/paper_scenario.yaml"), "--radius", "5", "--candidates", "36",
                         "--clearance", "0.3", "--verbose")
    check("overrides are applied", code == 0 and "(from the --radius option)" in out and "/ 36 total" in out, out)
    check("--verbose reports progress on stderr", "visibility graph" in err, err)

elif group == "outputs":
    schema = json.load(open(os.path.join(src, "docs/output.schema.json")))
    with tempfile.TemporaryDirectory() as tmp:
        for scen in ["paper_scenario.yaml", "overlapping_rocks.yaml", "dense_craters.yaml"]:
            j, s, g = (os.path.join(tmp, scen + ext) for ext in (".json", ".svg", ".geojson"))
            code, out, err = run("--map", os.path.join(src, "data", scen), "--json", j, "--svg", s, "--geojson", g,
                                 "--show-graph")
            check(f"{scen} with outputs exits 0", code == 0, err)
            doc = json.load(open(j))
            try:
                validate_schema(doc, schema)
                check(f"{scen} JSON matches the schema", True)
            except Exception as e:  # jsonschema.ValidationError
                check(f"{scen} JSON matches the schema", False, str(e)[:400])
            total = sum(p["length_km"] for p in doc["chosen"]["path"]["primitives"])
            check(f"{scen} path primitives sum to the length", abs(total - doc["chosen"]["path"]["length_km"]) < 1e-9,
                  f"{total} vs {doc['chosen']['path']['length_km']}")
            check_svg(scen + " SVG", s, tmp)
            gj = json.load(open(g))
            kinds = {f["properties"]["kind"] for f in gj["features"]}
            check(f"{scen} GeoJSON has path, target and chosen site", {"path", "target", "chosen_site"} <= kinds, str(kinds))
        # JSON to stdout stays parseable: the summary goes to stderr.
        code, out, err = run("--map", os.path.join(src, "data/paper_scenario.yaml"), "--json", "-")
        try:
            json.loads(out)
            check("--json - writes only JSON to stdout", code == 0 and "chosen site" in err)
        except ValueError as e:
            check("--json - writes only JSON to stdout", False, str(e))
        # All or nothing: one unwritable output means none is written, exit 5.
        j = os.path.join(tmp, "partial.json")
        code, out, err = run("--map", os.path.join(src, "data/paper_scenario.yaml"), "--json", j, "--svg",
                             os.path.join(tmp, "no/such/dir/map.svg"))
        check("unwritable output exits 5", code == 5, f"{code} {err}")
        check("no output is written half-way", not os.path.exists(j) and not glob.glob(os.path.join(tmp, "*.tmp")),
              str(os.listdir(tmp)))
        # A failing run writes nothing either.
        j = os.path.join(tmp, "enclosed.json")
        code, out, err = run("--map", os.path.join(src, "data/enclosed_target.yaml"), "--json", j)
        check("a run without a site writes no output", code == 3 and not os.path.exists(j), f"{code}")

elif group == "trajectory":
    with tempfile.TemporaryDirectory() as tmp:
        scen = os.path.join(tmp, "no_radius.yaml")
        text = open(os.path.join(src, "data/paper_scenario.yaml")).read().replace("  radius: 11.01\n", "")
        open(scen, "w").write(text)
        c, t, j = (os.path.join(tmp, n) for n in ("traj.csv", "traj.svg", "out.json"))
        code, out, err = run("--map", scen, "--trajectory-csv", c, "--trajectory-svg", t, "--json", j)
        check("solves the reach when the radius is absent", code == 0 and "(solved: converged" in out, out + err)
        doc = json.load(open(j))
        check("solved radius is about 10.92 km", abs(doc["radius"]["km"] - 10.9205) < 1.1e-3 and doc["radius"]["source"] == "solved",
              str(doc["radius"]))
        validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
        check("JSON with a trajectory matches the schema", True)
        rows = list(csv.DictReader(open(c)))
        check("trajectory CSV has the columns", set(rows[0]) == {"t_s", "x_m", "h_m", "vx_m_s", "vh_m_s", "m_kg",
                                                                  "theta_deg", "q_deg_s", "td_n", "tatt_n"}, str(rows[0]))
        check("trajectory CSV lands softly", abs(float(rows[-1]["h_m"])) < 1e-3 and abs(float(rows[-1]["vx_m_s"])) < 1e-3,
              str(rows[-1]))
        check_svg("trajectory SVG", t, tmp)
        bad = os.path.join(tmp, "no_fuel.yaml")
        open(bad, "w").write(text + "vehicle:\n  m_min: 390\n")
        code, out, err = run("--map", bad)
        check("too little fuel exits 4 with the reason", code == 4 and "fuel exhausted" in err, f"{code} {err}")

print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
