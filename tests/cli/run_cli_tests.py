#!/usr/bin/env python3
"""End-to-end tests of site_decider: the bundled scenarios, the broken-scenario corpus,
every output format (JSON against its schema, SVG parsed as XML and rendered to PNG,
GeoJSON, CSV), exit codes, option values, output destinations (symlinks, FIFOs, /dev/fd,
'-'), all-or-nothing writing, outcomes that are answers, and interrupting a solve.

usage: run_cli_tests.py SITE_DECIDER SOURCE_DIR GROUP    (GROUP: broken | data | outputs | trajectory | moving | terrain | campaign)
Prints one line per case and closes with 'N passed, N failed'.
"""
import csv, glob, io, json, math, os, re, resource, shutil, signal, stat, subprocess, sys, tempfile, threading, time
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


def run(*args, timeout=900, stdin=None, pass_fds=()):
    p = subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout, input=stdin, pass_fds=pass_fds)
    return p.returncode, p.stdout, p.stderr


def cpu_seconds(*args):
    """Runs site_decider once and returns (exit code, its user + system CPU seconds)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    code = run(*args)[0]
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return code, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


PAPER = os.path.join(src, "data/paper_scenario.yaml")
FAST = ("--map", PAPER, "--radius", "11.01")  # the paper's map without the reach solve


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
        head = open(f, encoding="utf-8", errors="replace").readline()
        # An optional says="..." is a phrase the message must hold.
        m = re.match(r'# expect: exit=(\d+) line=(\d+) key=(\S*)(?: says="([^"]*)")?', head)
        want_exit, want_line, want_key, want_words = int(m.group(1)), int(m.group(2)), m.group(3), m.group(4)
        code, out, err = run("--map", f)
        name = os.path.basename(f)
        check(name + " exit code", code == want_exit, f"got {code}: {err.strip()}")
        mm = re.match(re.escape(f) + r":(\d+):(\d+): (.*)", err.strip())
        check(name + " message is FILE:LINE:COLUMN", mm is not None, err.strip())
        if mm:
            check(name + " names the line", int(mm.group(1)) == want_line, f"line {mm.group(1)} != {want_line}: {err.strip()}")
            if want_key:
                check(name + " names the key", f"'{want_key}'" in mm.group(3), err.strip())
            if want_words:
                check(name + " says why", want_words in mm.group(3), err.strip())
        check(name + " prints nothing on stdout", out == "", out)
    code, out, err = run("--map", os.path.join(src, "does/not/exist.yaml"))
    check("missing file is refused", code == 2 and "exist.yaml" in err, err)
    check("missing file gives the OS's reason, not :0:0:", "No such file or directory" in err and ":0:0:" not in err, err)
    code, out, err = run("--map", src)
    check("a directory as the map is refused with the reason", code == 2 and "directory" in err, err)
    code, out, err = run("--map", PAPER, "--no-such-flag")
    check("unknown flag is a usage error (exit 1)", code == 1, f"{code} {err}")
    code, out, err = run("--help")
    check("--help exits 0", code == 0 and "--map" in out, err)
    check("--help lists the exit codes", "Exit codes" in out and "130/143" in out
          and "8 the lander cannot land softly" in out, out)
    check("--help shows the defaults", "default 300" in out and "default 1e-06" in out and re.search(r"--threads.*=\d+", out),
          out)
    for flag in ("--version", "-V"):
        code, out, err = run(flag)
        check(f"{flag} exits 0", code == 0 and "site_decider" in out, out + err)
    # Option values: readable, exit 1, not blamed on the scenario.
    for flag, val, words in [("--radius", "0", "out of range"), ("--radius", "abc", "not a number"),
                             ("--radius", "nan", "not finite"), ("--clearance", "-1", "out of range"),
                             ("--time-limit", "inf", "not finite"), ("--candidates", "2.5", "not a whole number"),
                             ("--candidates", "100001", "out of range"), ("--threads", "0", "out of range"),
                             ("--mesh-tolerance", "-1e-3", "out of range"),
                             # numbers no double or long holds are numbers, not "not a number" (until 25 December)
                             ("--radius", "1e400", "beyond a double's range"), ("--clearance", "1e-400", "beyond a double's range"),
                             ("--candidates", "99999999999999999999", "out of range")]:
        code, out, err = run(*FAST, flag, val)
        check(f"{flag} {val}: exit 1 with a readable message", code == 1 and words in err and len(err) < 300
              and "paper_scenario" not in err, f"{code} {err}")
    # An empty file name (an unset shell variable, --json "$OUT") is refused, not taken as "no output":
    # it was, and the run ended 0 with nothing written.
    for flag in ("--json", "--svg", "--geojson", "--trajectory-csv", "--trajectory-svg", "--gpkg"):
        code, out, err = run(*FAST, flag, "")
        check(f"{flag} '': exit 1, the empty name refused", code == 1 and "empty file name" in err, f"{code} {err}")
    code, out, err = run("--map", "")
    check("--map '': exit 1, the empty name refused", code == 1 and "empty file name" in err, f"{code} {err}")
    code, out, err = run("--map", PAPER, "--dispersions", os.path.join(src, "data/dispersions.yaml"), "--jsonl", "")
    check("--jsonl '': exit 1, the empty name refused", code == 1 and "empty file name" in err, f"{code} {err}")
    code, out, err = run(*FAST, "--show-graph")
    check("--show-graph without --svg is a usage error", code == 1 and "--svg" in err, f"{code} {err}")
    # No obstacle: the rover drives straight, one piece.
    code, out, err = run("--map", "-", "--radius", "5", stdin="lander: {position: [0, 0]}\ntarget: [-40, 25]\n"
                         "reachable: {candidates: 12}\nobstacles: []\n")
    check("a straight rover path is one piece", code == 0 and re.search(r"rover path [0-9.]+ km \(1 piece\)\n", out),
          f"{code} {out} {err}")
    code, out, err = run("--map", "-", "--radius", "11.01", stdin=open(PAPER).read())
    check("--map - reads stdin", code == 0 and "candidate 61" in out and "<stdin>" in out, f"{code} {out} {err}")
    # A moving lander: no radius and no (planar) trajectory on the command line; refused before any solve.
    moving = "lander: {position: [0, 0], velocity: [30, 0, 0]}\ntarget: [5, 5]\nreachable: {candidates: 12}\n"
    code, out, err = run("--map", "-", "--radius", "5", stdin=moving)
    check("a moving lander with --radius is a usage error", code == 1 and "at rest" in err, f"{code} {err}")
    code, out, err = run("--map", "-", stdin="lander: {position: [0, 0]}\ntarget: 5\n")
    check("errors in stdin name <stdin>:LINE", code == 2 and err.startswith("<stdin>:2:"), err)

elif group == "data":
    expect = {"paper_scenario.yaml": 0, "dense_craters.yaml": 0, "overlapping_rocks.yaml": 0,
              "enclosed_target.yaml": 3}
    for name, want in expect.items():
        code, out, err = run("--map", os.path.join(src, "data", name))
        check(f"{name} exit {want}", code == want, f"got {code}: {err}")
    # The front door: the paper scenario solves its reach in the paper's setting.
    code, out, err = run("--map", PAPER)
    check("paper scenario solves the reach: 11.014 km", re.search(r"solved reach: 11\.01[34]\d km \(converged", out)
          and re.search(r"radius used: +11\.01[34]\d km \(solved\)", out), out)
    check("paper scenario chooses candidate 61", "chosen site: candidate 61 at (-10.99" in out, out)
    check("... and counts the candidates on obstacles", "candidates: 100 feasible / 120 total (20 on an obstacle)\n" in out, out)
    code, out, err = run(*FAST)
    check("with the paper's radius: candidate 61 at (-10.9949, -0.5762)", "candidate 61 at (-10.9949, -0.5762) km" in out
          and "given radius: 11.0100 km (from the --radius option)" in out and "not solved" in out, out)
    code, out, err = run("--map", os.path.join(src, "data/enclosed_target.yaml"))
    check("enclosed target says so", "target_enclosed" in err, err)
    # The summary says why no candidate is feasible: on obstacles, or cut off from the target.
    mm = re.search(r"^candidates: 0 feasible / 120 total \((?:(\d+) on an obstacle, )?(\d+) with no path to the target\)$",
                   out, re.M)
    check("the enclosed target's summary counts the candidates on obstacles and those cut off",
          mm is not None and int(mm.group(1) or 0) + int(mm.group(2)) == 120 and int(mm.group(2)) > 0, out)
    code, out, err = run(*FAST, "--quiet")
    check("--quiet prints nothing", code == 0 and out == "" and err == "", out + err)
    code, out, err = run(*FAST, "-q")
    check("-q prints nothing", code == 0 and out == "" and err == "", out + err)
    code, out, err = run("--map", PAPER, "--radius", "5", "--candidates", "36", "--clearance", "0.3", "--verbose")
    check("overrides are applied", code == 0 and "(from the --radius option)" in out and "/ 36 total" in out, out)
    check("--verbose reports progress on stderr", "visibility graph" in err, err)
    code, out, err = run(*FAST, "-v")
    check("-v reports progress", code == 0 and "visibility graph" in err, err)
    code, out, err = run(*FAST, "--quiet", "--verbose")
    check("--quiet and --verbose exclude each other", code == 1, f"{code} {err}")
    # A crater below the geometry's resolution on the route: the path crosses it, and a warning names it
    # on stderr and in the JSON (exit 0); grown by a clearance it blocks, and nothing is said.
    with tempfile.TemporaryDirectory() as tmp:
        tiny = os.path.join(tmp, "tiny.yaml")
        with open(tiny, "w") as f:
            f.write("lander:\n  position: [0.0, 0.0]\ntarget: [-30.0, 0.0]\nreachable: {radius: 10.0, candidates: 8}\n"
                    "obstacles:\n  - circle: {center: [-20.0, 0.0], radius: 1.0e-12}\n")
        js = os.path.join(tmp, "tiny.json")
        code, out, err = run("--map", tiny, "--json", js)
        words = "obstacle #0 is no thicker than the geometry's tolerance on this map"
        check("a crater below the resolution: exit 0, a warning naming it, in the JSON too",
              code == 0 and words in err and "rover path 20.0000 km" in out and
              any(words in w for w in json.load(open(js))["warnings"]), f"{code} {out} {err}")
        code, out, err = run("--map", tiny, "--clearance", "0.5")
        check("grown by a clearance it blocks, without a warning", code == 0 and "warning" not in err and
              "rover path 20.0000 km" not in out, f"{code} {out} {err}")
    # Candidates are sinks: the documented maximum finishes in seconds.
    t0 = time.time()
    code, out, err = run(*FAST, "--candidates", "100000", timeout=120)
    dt = time.time() - t0
    m = re.search(r"\((\d+) nodes, (\d+) edges\)", out)
    check("--candidates 100000 finishes within 60 s", code == 0 and dt < 60, f"{code} {dt:.1f} s {err}")
    check("--candidates 100000: edges grow linearly (< 60 per candidate)", m and int(m.group(2)) < 60 * 100000,
          out)

elif group == "outputs":
    schema = json.load(open(os.path.join(src, "docs/output.schema.json")))
    with tempfile.TemporaryDirectory() as tmp:
        for scen in ["paper_scenario.yaml", "overlapping_rocks.yaml", "dense_craters.yaml"]:
            j, s, g = (os.path.join(tmp, scen + ext) for ext in (".json", ".svg", ".geojson"))
            extra = ["--radius", "11.01"] if scen == "paper_scenario.yaml" else []
            code, out, err = run("--map", os.path.join(src, "data", scen), *extra, "--json", j, "--svg", s, "--geojson", g,
                                 "--show-graph", "--clearance", "0.2")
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
            check(f"{scen} GeoJSON has path, target, chosen site, contour and clearance",
                  {"path", "target", "chosen_site", "reachable_contour", "clearance"} <= kinds, str(kinds))
            def area(r):
                return 0.5 * sum(r[i][0] * r[i + 1][1] - r[i + 1][0] * r[i][1] for i in range(len(r) - 1))
            rings = [f["geometry"]["coordinates"][0] for f in gj["features"] if f["geometry"]["type"] == "Polygon"]
            rings += [p[0] for f in gj["features"] if f["geometry"]["type"] == "MultiPolygon" for p in f["geometry"]["coordinates"]]
            check(f"{scen} GeoJSON exterior rings are counter-clockwise (RFC 7946)", rings and all(area(r) > 0 for r in rings))
            check("ogrinfo is installed (scripts/install-deps)", shutil.which("ogrinfo") is not None)
            if shutil.which("ogrinfo"):
                r = subprocess.run(["ogrinfo", "-al", "-so", g], capture_output=True, text=True)
                check(f"{scen} ogrinfo reads the local km frame, not WGS 84", "ENGCRS" in r.stdout and "kilometre" in r.stdout
                      and "WGS 84" not in r.stdout, r.stdout[-600:] + r.stderr)
        if shutil.which("ogrinfo"):  # whole measures are still Real fields (OGR types a field from its values)
            g = os.path.join(tmp, "whole.geojson")
            code, out, err = run("--map", os.path.join(src, "data", "paper_scenario.yaml"), "--radius", "11",
                                 "--clearance", "1", "--geojson", g)
            r = subprocess.run(["ogrinfo", "-al", "-so", g], capture_output=True, text=True)
            types = dict(re.findall(r"^(\w+): (\w+)", r.stdout, re.M))
            check("GeoJSON measures are Real fields even when whole (--radius 11 --clearance 1)", code == 0 and
                  all(types.get(k) == "Real" for k in ("radius_km", "clearance_km", "length_km", "path_length_km")),
                  f"{code} {types} {err}")
        # The summary says when the obstacles are grown by a rover clearance, and the verdict says so too.
        code, out, err = run(*FAST, "--clearance", "1")
        check("the summary names the clearance (--clearance 1)", code == 0 and re.search(
              r"^candidates: \d+ feasible / 120 total \(\d+ on an obstacle; obstacles grown by the rover clearance, 1 km\)$",
              out, re.M), out)
        code, out, err = run(*FAST)
        check("no clearance, no word of it", code == 0 and "clearance" not in out, out)
        code, out, err = run(*FAST, "--clearance", "30")
        check("a target within the clearance of a crater: exit 3, the verdict names the clearance", code == 3 and
              "target_inside_obstacle" in err and "grown by the rover clearance (30 km)" in err, f"{code} {err}")
        # JSON to stdout stays parseable: the summary goes to stderr.
        # The map figure: what is drawn is what the legend lists, in an order that keeps it visible.
        m = os.path.join(tmp, "fig.svg")
        code, out, err = run(*FAST, "--svg", m)
        svg = open(m).read()
        legend = re.findall(r'<text x="[\d.]+" y="[\d.]+">([^<]+)</text>', svg.split('<g>\n<rect x="905"')[-1])
        check("the legend lists only what is drawn", "unreachable candidate" not in legend and "graph edges" not in legend
              and "rover clearance" not in legend and "refined site and its path" in legend and "chosen site" in legend, str(legend))
        chosen_fill = re.search(r'fill="(#[0-9a-f]{6})" stroke="black"/>\n<text[^>]*>chosen site', svg)
        blocked_fill = re.search(r'<circle [^>]*fill="(#[0-9a-f]{6})"><title>candidate 50</title>', svg)  # 50 is on a crater
        check("chosen and blocked candidates do not share a colour", chosen_fill and blocked_fill
              and chosen_fill.group(1) != blocked_fill.group(1), f"{chosen_fill and chosen_fill.group(1)} {blocked_fill and blocked_fill.group(1)}")
        check("labels have a halo", 'paint-order="stroke" stroke="white"' in svg)
        check("the contour is drawn above the candidate dots", svg.rfind("<title>candidate ") < svg.find('stroke-dasharray="6,3"'))
        labels = re.findall(r'text-anchor="middle" font-size="11"[^>]*>(\d+)</text>', svg)
        check("candidate indices are labelled every 10, but none under the chosen site's marker (61, beside 60)",
              {"0", "30", "50", "70", "90"} <= set(labels) and "60" not in labels, str(labels))
        code, out, err = run(*FAST, "--json", "-")
        try:
            json.loads(out)
            check("--json - writes only JSON to stdout", code == 0 and "chosen site" in err)
        except ValueError as e:
            check("--json - writes only JSON to stdout", False, str(e))
        code, out, err = run(*FAST, "--svg", "-")
        check("--svg - writes the SVG to stdout", code == 0 and out.startswith("<?xml") and "chosen site" in err, out[:80])
        code, out, err = run(*FAST, "--svg", "-", "--json", "-")
        check("two outputs on stdout is a usage error", code == 1 and "same destination" in err, f"{code} {err}")
        # All or nothing, checked before any work: one unwritable output means none is written, exit 5.
        j = os.path.join(tmp, "partial.json")
        t0 = time.time()
        code, out, err = run("--map", PAPER, "--json", j, "--svg", os.path.join(tmp, "no/such/dir/map.svg"))
        check("unwritable output exits 5 before the solve", code == 5 and time.time() - t0 < 2 and "solved" not in out,
              f"{code} {time.time() - t0:.1f} s {err}")
        check("the message gives the OS's reason", "No such file or directory" in err, err)
        check("no output is written half-way", not os.path.exists(j) and not [f for f in os.listdir(tmp) if f.startswith(".")],
              str(os.listdir(tmp)))
        os.makedirs(os.path.join(tmp, "ro"))
        os.chmod(os.path.join(tmp, "ro"), 0o555)
        code, out, err = run(*FAST, "--json", os.path.join(tmp, "ro/x.json"))
        if os.getuid() != 0:
            check("a read-only directory exits 5 with the reason", code == 5 and "Permission denied" in err, f"{code} {err}")
        code, out, err = run(*FAST, "--json", j, "--geojson", os.path.join(tmp, ".", "partial.json"))
        check("the same path twice is a usage error", code == 1 and "same destination" in err and not os.path.exists(j),
              f"{code} {err}")
        # Write through symlinks: the link stays, its target gets the content.
        real = os.path.join(tmp, "real.json")
        open(real, "w").write("old")
        link = os.path.join(tmp, "link.json")
        os.symlink(real, link)
        code, out, err = run(*FAST, "--json", link)
        check("a symlink is written through", code == 0 and os.path.islink(link) and json.load(open(real))["status"] == "chosen",
              f"{code} {err}")
        dangling = os.path.join(tmp, "dangling.svg")
        os.symlink(os.path.join(tmp, "made_by_link.svg"), dangling)
        code, out, err = run(*FAST, "--svg", dangling)
        check("a dangling symlink creates its target", code == 0 and os.path.islink(dangling)
              and open(os.path.join(tmp, "made_by_link.svg")).read().startswith("<?xml"), f"{code} {err}")
        # FIFOs and /dev/fd/N are written straight, not replaced.
        fifo = os.path.join(tmp, "fifo")
        os.mkfifo(fifo)
        got = {}
        reader = threading.Thread(target=lambda: got.update(text=open(fifo).read()))
        reader.start()
        code, out, err = run(*FAST, "--json", fifo, timeout=60)
        reader.join(timeout=30)
        check("a FIFO is written straight", code == 0 and stat.S_ISFIFO(os.stat(fifo).st_mode)
              and json.loads(got.get("text", "{}")).get("status") == "chosen", f"{code} {err}")
        rfd, wfd = os.pipe()
        got = {}
        def drain():
            with os.fdopen(rfd) as f:
                got["text"] = f.read()
        reader = threading.Thread(target=drain)
        reader.start()
        p = subprocess.Popen([exe, *FAST, "--geojson", f"/dev/fd/{wfd}"], pass_fds=(wfd,), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        os.close(wfd)
        out, err = p.communicate(timeout=60)
        reader.join(timeout=30)
        check("/dev/fd/N (as from >(...)) is written straight", p.returncode == 0 and '"FeatureCollection"' in got.get("text", ""),
              f"{p.returncode} {err}")
        before = os.lstat("/dev/stdout")
        code, out, err = run(*FAST, "--json", "/dev/stdout")
        try:
            doc = json.loads(out)
        except ValueError:
            doc = {}
        after = os.lstat("/dev/stdout")
        check("/dev/stdout gets only the JSON (the summary goes to stderr) and is not replaced",
              code == 0 and doc.get("status") == "chosen" and "chosen site" in err
              and stat.S_IFMT(before.st_mode) == stat.S_IFMT(after.st_mode) and before.st_ino == after.st_ino,
              f"{code} {out[:80]} {err}")
        code, out, err = run(*FAST, "--json", "/dev/stdout", "--svg", "-")
        check("'-' and /dev/stdout are the same destination", code == 1 and "same destination" in err, f"{code} {err}")
        code, out, err = run(*FAST, "--json", "/dev/null", "--svg", "/dev/null")
        check("/dev/null twice is the same destination", code == 1, f"{code} {err}")
        # An output that is an input: a usage error, and the input is left as it was.
        mission = os.path.join(tmp, "mission.yaml")
        shutil.copy(PAPER, mission)
        os.symlink(mission, os.path.join(tmp, "mission_link.yaml"))
        for flag, dest in [("--json", mission), ("--svg", os.path.join(tmp, "mission_link.yaml")),
                           ("--geojson", os.path.join(tmp, ".", "mission.yaml"))]:
            code, out, err = run("--map", mission, "--radius", "11", flag, dest)
            check(f"{flag} onto the scenario (as {os.path.basename(dest)}): usage error, the scenario intact",
                  code == 1 and "is the scenario (--map)" in err and "overwrite an input" in err
                  and open(mission).read() == open(PAPER).read(), f"{code} {err}")
        with open(mission, "a") as appended:
            p = subprocess.run([exe, "--map", mission, "--radius", "11", "--json", "-"], stdout=appended,
                               stderr=subprocess.PIPE, text=True, timeout=60)
        check("--json - with stdout appended to the scenario: usage error, the scenario intact",
              p.returncode == 1 and "(stdout) is the scenario" in p.stderr and open(mission).read() == open(PAPER).read(),
              f"{p.returncode} {p.stderr}")
        # Outcomes are answers: exit 3 writes the JSON and the map with the outcome.
        j, m = os.path.join(tmp, "enclosed.json"), os.path.join(tmp, "enclosed.svg")
        code, out, err = run("--map", os.path.join(src, "data/enclosed_target.yaml"), "--json", j, "--svg", m)
        doc = json.load(open(j)) if os.path.exists(j) else {}
        check("a run without a site writes the JSON and the map", code == 3 and doc.get("status") == "no_site"
              and doc.get("outcome") == "target_enclosed" and doc.get("chosen") is None and os.path.exists(m), f"{code} {doc}")
        validate_schema(doc, schema)
        check("the no-site JSON matches the schema", True)
        check_svg("no-site SVG", m, tmp)

elif group == "trajectory":
    with tempfile.TemporaryDirectory() as tmp:
        # A lander that is moving, but only vertically (5 m/s down): the pipeline takes the footprint path, which is
        # then the planar circle from one solve, so that this runs in seconds also under the sanitizers. The bundled
        # data/moving_lander.yaml (30 m/s, 5 bearing solves, 7-15 s) is run by hand; the footprint's bearings
        # are tested in tests/test_bearing_reach.cpp.
        text = open(os.path.join(src, "data/moving_lander.yaml")).read().replace("velocity: [-24.0, 18.0, 0.0]",
                                                                               "velocity: [0.0, 0.0, -5.0]")
        j, s, tc, ts = (os.path.join(tmp, n) for n in ("moving.json", "moving.svg", "moving.csv", "moving_traj.svg"))
        # Mesh tolerance 1e-4: the footprint's planar solve in seconds under ASan, and its checks still hold. The
        # divert is that solve lifted onto the site's bearing (no horizontal velocity: every bearing is planar).
        code, out, err = run("--map", "-", "--json", j, "--svg", s, "--trajectory-csv", tc, "--trajectory-svg", ts,
                             "--mesh-tolerance", "1e-4", stdin=text)
        # It is not at rest: the summary, the JSON's reason and the map's caption say why the footprint is a
        # circle (until 25 December they said "at_rest" and "footprint at 0.0 m/s").
        check("a vertically moving lander chooses a site on its footprint", code == 0
              and "footprint:    circle of 1" in out and "(no horizontal velocity, 5.0 m/s down: the planar reach;" in out
              and "at_rest" not in out and "chosen site" in out, f"{code} {out} {err}")
        doc = json.load(open(j)) if os.path.exists(j) else {}
        validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
        check("the moving lander's JSON matches the schema", True)
        fp = doc.get("footprint") or {}
        check("the JSON reports the footprint", doc["radius"]["source"] == "footprint" and doc["radius"]["km"] is None
              and fp.get("status") == "circle" and fp["ahead_km"] == fp["behind_km"] and 10 < fp["ahead_km"] < 12
              and fp["speed_m_s"] == 0.0 and fp["vertical_velocity_m_s"] == -5.0
              and fp["reason"].startswith("no horizontal velocity, 5.0 m/s down: the footprint is the planar reach's circle; ")
              and fp["solves"] == [] and doc["input"]["lander"]["velocity"] == [0.0, 0.0, -5.0], str(fp)[:400])
        c = doc["chosen"]
        check("the chosen site lies on the footprint", abs(math.hypot(*c["position"]) - fp["ahead_km"]) < 1e-9,
              str(c["position"]))
        dv = doc.get("divert") or {}
        check("the divert trajectory lands at the chosen site", dv.get("status") == "converged"
              and dv["miss_km"] < 1e-3 and dv["ground_track"][0] == [0.0, 0.0]
              and math.dist(dv["ground_track"][-1], c["position"]) < 1e-3 and abs(dv["bearing_deg"] - c["bearing_deg"]) < 1e-9,
              str({k: v for k, v in dv.items() if k != "ground_track"})[:500])
        check("the divert is the footprint's planar solve, not solved again", dv.get("from_footprint") is True
              and "the footprint's planar solve, no solve of its own" in out, str(dv.get("from_footprint")) + out)
        check("the divert's forward simulation lands within 1 m and 0.1 m/s", dv.get("simulation")
              and abs(dv["simulation"]["h_final_m"]) < 1 and dv["simulation"]["x_miss_m"] < 1
              and dv["simulation"]["v_final_m_s"] < 0.1, str(dv.get("simulation")))
        rows = list(csv.DictReader(open(tc))) if os.path.exists(tc) else []
        check("--trajectory-csv writes the divert's 11 states and controls, beta = 0 at rest", len(rows) == len(dv["ground_track"])
              and {"along_m", "cross_m", "alpha_deg", "beta_deg", "q_beta_deg_s", "t_beta_n", "x_km", "y_km"} <= set(rows[0])
              and max(abs(float(r["beta_deg"])) for r in rows) < 1e-9 and abs(float(rows[-1]["h_m"])) < 1e-6,
              rows[:1])
        check("the summary states the divert", "divert:       along 1" in out, out)
        check_svg("moving lander SVG", s, tmp)
        check("the SVG draws the divert ground track", "divert ground track" in open(s).read())
        check_svg("the divert's trajectory panels", ts, tmp)
        check("the divert's panels have the cross-track channel", "cross-track" in open(ts).read()
              and "divert along" in open(ts).read())
        svg = open(s).read()
        check("the SVG caption names the footprint and why it is a circle",
              "footprint: circle of 1" in svg and "(no horizontal velocity, 5.0 m/s down)" in svg
              and "at 0.0 m/s" not in svg, re.findall(r"footprint[^<]*", svg)[:2])
        # Out of time: an unconverged footprint (or none) never exits 0. (The planar solve takes 0.3-0.6 s on
        # two cores; at 0.4 s it finished in one of three runs on 25 December.)
        code, out, err = run("--map", "-", "--time-limit", "0.1", stdin=text)
        check("a moving lander out of time exits 4", code == 4 and ("warning:" in err or "reach_failed" in err), f"{code} {err}")
        scen = os.path.join(tmp, "no_radius.yaml")
        # The default vehicle (absolute attitude fuel): a reach of about 10.92 km.
        text = open(PAPER).read().replace("vehicle:\n  attitude_fuel: signed\n  g: 1.625\n", "")
        open(scen, "w").write(text)
        c, t, j = (os.path.join(tmp, n) for n in ("traj.csv", "traj.svg", "out.json"))
        code, out, err = run("--map", scen, "--trajectory-csv", c, "--trajectory-svg", t, "--json", j)
        check("solves the reach when the radius is absent", code == 0 and re.search(r"solved reach: [\d.]+ km \(converged", out)
              and "radius used:  10.92" in out and "control smoothing" not in out, out + err)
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
        tsvg = open(t).read()
        check("trajectory SVG: θ and q on separate axes, limits dashed, subscripts",
              "pitch θ [deg]" in tsvg and "pitch rate q [deg/s]" in tsvg and tsvg.count('stroke-dasharray="5,3"') >= 9
              and 'baseline-shift="sub"' in tsvg, "")
        # A given radius beyond the solved reach is refused (exit 7), with both numbers.
        code, out, err = run("--map", scen, "--radius", "11.01", "--trajectory-csv", c, "--json", j)
        doc = json.load(open(j))
        check("a radius beyond the solved reach exits 7", code == 7 and doc["status"] == "radius_beyond_reach"
              and doc["radius"]["given_km"] == 11.01 and abs(doc["radius"]["solved_km"] - 10.9205) < 1.1e-3
              and "exceeds the solved reach" in err, f"{code} {err}")
        code, out, err = run("--map", scen, "--radius", "9", "--trajectory-svg", t, "--json", j)
        doc = json.load(open(j))
        check("a smaller given radius: the solved reach is used, both shown", code == 0 and doc["radius"]["source"] == "solved"
              and doc["radius"]["given_km"] == 9 and abs(doc["radius"]["km"] - 10.9205) < 1.1e-3
              and "given radius: 9.0000 km" in out, f"{code} {out}")
        # Unconverged: a warning, exit 4, the answer still written.
        code, out, err = run("--map", scen, "--time-limit", "0.1", "--json", j)
        doc = json.load(open(j)) if os.path.exists(j) else {}
        check("--time-limit 0.1 exits 4 with a warning", code == 4 and ("warning" in err or "reach_failed" in err)
              and doc.get("status") in ("chosen_unconverged", "reach_failed"), f"{code} {err}")
        bad = os.path.join(tmp, "no_fuel.yaml")
        open(bad, "w").write(text + "vehicle:\n  m_min: 390\n")
        code, out, err = run("--map", bad, "--json", j, "--svg", os.path.join(tmp, "no_fuel.svg"))
        doc = json.load(open(j))
        check("too little fuel exits 8 (cannot land, not a solver's failure) with the reason",
              code == 8 and "fuel exhausted" in err, f"{code} {err}")
        check("cannot land writes the JSON and the map", doc["status"] == "reach_failed" and "fuel exhausted" in doc["reason"]
              and os.path.exists(os.path.join(tmp, "no_fuel.svg")), str(doc.get("status")))
        validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
        check("the cannot-land JSON matches the schema (no candidates placed)", doc["candidates_total"] == 0)
        # The same for a moving lander, horizontally and only vertically: its footprint cannot land. (These had
        # exited 70, an internal error, with --json, --svg or --geojson.)
        for vel in ("[-24.0, 18.0, 0.0]", "[0.0, 0.0, -5.0]"):
            moving = (open(os.path.join(src, "data/moving_lander.yaml")).read()
                      .replace("velocity: [-24.0, 18.0, 0.0]", "velocity: " + vel) + "vehicle:\n  m_min: 398\n")
            g = os.path.join(tmp, "no_fuel.geojson")
            for f in (j, g):
                if os.path.exists(f):
                    os.remove(f)
            code, out, err = run("--map", "-", "--json", j, "--svg", os.path.join(tmp, "no_fuel_moving.svg"), "--geojson", g,
                                 "--trajectory-csv", os.path.join(tmp, "no_fuel_moving.csv"), stdin=moving)
            check(f"... and says why it writes no trajectory ({vel})", "--trajectory-csv not written: the plan has no divert "
                  "trajectory (reach_failed)" in err and not os.path.exists(os.path.join(tmp, "no_fuel_moving.csv")), err)
            doc = json.load(open(j)) if os.path.exists(j) else {}
            check(f"a moving lander ({vel}) without the fuel exits 8 with the footprint's reason", code == 8
                  and "the footprint ended cannot_land" in err and "internal error" not in err, f"{code} {err}")
            if doc:
                validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
            check(f"... and writes the JSON ({vel}: footprint cannot_land, no reach), the map and the GeoJSON",
                  doc.get("status") == "reach_failed" and doc["footprint"]["status"] == "cannot_land"
                  and doc["trajectory"] is None and os.path.exists(g) and json.load(open(g))["properties"]["status"]
                  == "reach_failed", str(doc.get("status")))
            check_svg(f"the moving cannot-land map ({vel})", os.path.join(tmp, "no_fuel_moving.svg"), tmp)
        # A moving lander's time limit ends its footprint with its own status, exit 4, the JSON written: every
        # solve of the batch that ran out is listed, and without a contour there is no interpolation error.
        # (The first batch takes about 1 s on two cores since 25 December: at 1 s it sometimes finished.)
        code, out, err = run("--map", os.path.join(src, "data/moving_lander.yaml"), "--time-limit", "0.3", "--json", j)
        doc = json.load(open(j)) if os.path.exists(j) else {}
        fp = doc.get("footprint") or {}
        check("a moving lander's time limit exits 4: footprint time_limit", code == 4 and fp.get("status") == "time_limit"
              and "the footprint ended time_limit" in err and "footprint:    none (time_limit; 30.0 m/s toward 143.1 deg; 3 bearing solves" in out,
              f"{code} {fp.get('status')} {out} {err}")
        if doc:
            validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
        check("... lists every solve it ran, with no interpolation error", fp.get("max_interpolation_error", 0) is None
              and len(fp.get("solves", [])) == fp.get("bearing_solves") == 3
              and sum(s["iterations"] for s in fp.get("solves", [])) == fp.get("iterations")
              and any(s["status"] == "time_limit" and s["r_km"] is None for s in fp.get("solves", [])), str(fp))
        # A terminal gets a progress line on stderr; a pipe stays quiet.
        import pty
        master, slave = pty.openpty()
        p = subprocess.Popen([exe, "--map", scen], stdout=subprocess.PIPE, stderr=slave, text=True)
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
        p.wait(timeout=60)
        os.close(master)
        tty_err = b"".join(chunks).decode(errors="replace")
        check("a terminal gets progress lines on stderr", p.returncode == 0 and "reach: mesh" in tty_err, tty_err[-300:])
        code, out, err = run("--map", scen)
        check("without a terminal, no progress", code == 0 and err == "", err)
        # Interrupting a solve: exit 130 / 143 within a second, nothing written. The vehicle is the
        # grid's slowest (m_min 150 kg from 15 km: tens of seconds), so the signal always lands
        # during the solve however fast the engine gets.
        slow = os.path.join(tmp, "slow_reach.yaml")
        open(slow, "w").write(open(PAPER).read().replace(
            "vehicle:\n  attitude_fuel: signed\n  g: 1.625\n", "vehicle:\n  m_min: 150\n  h0: 15000\n"))
        # That vehicle's first solve is hard: its re-solves carry control smoothing, and the summary and the
        # JSON say so; the default vehicle's do not (its run above).
        sj = os.path.join(tmp, "slow.json")
        code, out, err = run("--map", slow, "--json", sj)
        hist = json.load(open(sj))["trajectory"]["mesh_history"] if code == 0 else []
        check("a hard first solve: the summary and the JSON name the control smoothing",
              code == 0 and "with control smoothing 1e-05 on the re-solves" in out and len(hist) > 1
              and hist[0]["control_smoothing"] == 0 and all(h["control_smoothing"] == 1e-5 for h in hist[1:]),
              f"{code} {out} {err}")
        for sig, want in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
            out_j = os.path.join(tmp, f"sig{want}.json")
            p = subprocess.Popen([exe, "--map", slow, "--json", out_j], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(1.5)
            t0 = time.time()
            p.send_signal(sig)
            out, err = p.communicate(timeout=30)
            dt = time.time() - t0
            check(f"{signal.Signals(sig).name} during the solve exits {want} within 1 s, writing nothing",
                  p.returncode == want and dt < 1.0 and not os.path.exists(out_j), f"{p.returncode} {dt:.2f} s {err}")

elif group == "moving":
    # A lander too fast to come back to its ground point's line (80 m/s): its footprint is recentred on the velocity's
    # line (docs/moving-lander.md, "A footprint about another centre"). A loose footprint tolerance, a mesh tolerance
    # of 1e-3 and 24 candidates keep it to seconds, also under the sanitizers.
    with tempfile.TemporaryDirectory() as tmp:
        text = (open(os.path.join(src, "data/moving_lander.yaml")).read()
                .replace("velocity: [-24.0, 18.0, 0.0]", "velocity: [-64.0, 48.0, 0.0]")
                .replace("footprint_tolerance: 1.0e-3", "footprint_tolerance: 0.05").replace("candidates: 120", "candidates: 24"))
        check("the recentred scenario differs from the bundled one", "[-64.0, 48.0, 0.0]" in text and "0.05" in text
              and "candidates: 24" in text)
        j, s, g = (os.path.join(tmp, n) for n in ("fast.json", "fast.svg", "fast.geojson"))
        code, out, err = run("--map", "-", "--mesh-tolerance", "1e-3", "--json", j, "--svg", s, "--geojson", g, stdin=text)
        check("a lander whose ground point is outside its footprint still chooses a site", code == 0
              and "the ground point outside" in out and "chosen site" in out, f"{code} {out} {err}")
        check("it warns on stderr where the footprint's centre is",
              re.search(r"warning: the ground point lies outside the footprint: its bearings and the candidates are about "
                        r"the point \(-13\.\d+, 10\.\d+\) km, 17\.\d+ km from the ground point along the velocity", err), err)
        doc = json.load(open(j)) if os.path.exists(j) else {}
        validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
        check("the recentred JSON matches the schema", True)
        fp, dv, c = doc["footprint"], doc["divert"], doc["chosen"]
        ctr = fp["center"]
        vel = math.atan2(48.0, -64.0)
        check("the centre lies ahead on the velocity's line", fp["recentred"] is True and math.hypot(*ctr) > 10
              and abs(math.atan2(ctr[1], ctr[0]) - vel) < 1e-9, str(ctr))
        check("ahead and behind the centre are equal (it is midway)", abs(fp["ahead_km"] - fp["behind_km"]) < 1e-9 * fp["ahead_km"],
              f"{fp['ahead_km']} {fp['behind_km']}")
        bearings = ([fp["velocity_bearing_deg"], c["bearing_deg"], doc["refined"]["bearing_deg"], dv["bearing_deg"]]
                    + [b[k] for b in fp["solves"] for k in ("bearing_deg", "mirrored_deg")] + [e["bearing_deg"] for e in doc["candidates"]])
        check("every bearing in the JSON is in [0, 360), the velocity's too (143.13 deg here)", all(0 <= b < 360 for b in bearings)
              and abs(fp["velocity_bearing_deg"] - math.degrees(math.atan2(48.0, -64.0))) < 1e-12, str(bearings))
        check("candidate k's bearing is exactly 360 k / K", all(e["bearing_deg"] == 360 * e["index"] / 24 for e in doc["candidates"]),
              str([e["bearing_deg"] for e in doc["candidates"]]))
        axis = [b for b in fp["solves"] if b["bearing_deg"] == b["mirrored_deg"]]
        check("ahead and behind are the first sweep's solves, reused", len(axis) == 2
              and all(b["reused"] and b["iterations"] == 0 for b in axis)
              and not any(b["reused"] for b in fp["solves"] if b not in axis), str(axis))
        check("the bearing solves of both sweeps are counted", fp["bearing_solves"] == len(fp["solves"]) - 2 + 3
              and fp["iterations"] > sum(b["iterations"] for b in fp["solves"])
              and f"{fp['bearing_solves']} bearing solves" in out, f"{fp['bearing_solves']} {len(fp['solves'])} {out}")
        finals = [b["check_error"] * b["r_km"] * 1000 for b in fp["solves"] if b["check_error"] is not None
                  and b["check_error"] <= fp["max_interpolation_error"]]
        check("the interpolation error in metres is the largest final check's miss, err r, and the summary shows it",
              fp["max_interpolation_error_m"] > 0 and any(abs(m - fp["max_interpolation_error_m"]) <= 1e-9 * m for m in finals)
              and f"interpolation error {fp['max_interpolation_error']:.2g} ({fp['max_interpolation_error_m']:.2g} m)" in out,
              f"{fp['max_interpolation_error_m']} {finals} {out}")
        bearing = math.degrees(math.atan2(c["position"][1] - ctr[1], c["position"][0] - ctr[0])) % 360
        check("the candidates' bearings are about the centre", abs(bearing - c["bearing_deg"] % 360) < 1e-9,
              f"{bearing} {c['bearing_deg']}")
        # It lands at the site to within what the footprint's bearings are solved to: their refinement
        # settles at a tenth of the footprint's tolerance (FootprintOptions::bearing_switch_settle), here
        # 5e-3 of r; it misses by 2.3 m.
        settle_km = 0.1 * 0.05 * dv["r_km"]
        check("the divert flies the ray from the centre, from above the ground point", dv["origin"] == ctr
              and math.dist(dv["ground_track"][0], [0.0, 0.0]) < 1e-12 and dv["status"] == "converged"
              and dv["miss_km"] < settle_km and math.dist(dv["ground_track"][-1], c["position"]) < settle_km,
              str({k: v for k, v in dv.items() if k != "ground_track"})[:500])
        check_svg("recentred footprint SVG", s, tmp)
        svg = open(s).read()
        check("the SVG marks the footprint's centre and names it in the caption", ">footprint centre</text>" in svg
              and f"about ({ctr[0]:.2f}, {ctr[1]:.2f}), the ground point outside" in svg, svg[-600:])
        feats = json.load(open(g))["features"] if os.path.exists(g) else []
        centre = [f for f in feats if f["properties"]["kind"] == "footprint_center"]
        poly = [f for f in feats if f["properties"]["kind"] == "reachable_footprint"]
        check("the GeoJSON has the footprint's centre and says the polygon is recentred", len(centre) == 1 and len(poly) == 1
              and math.dist(centre[0]["geometry"]["coordinates"], ctr) < 1e-8 and poly[0]["properties"]["recentred"] is True,
              str(centre) + str([p["properties"] for p in poly]))

elif group == "terrain":
    # Lunar coordinates, a catalog and a DEM (docs/terrain.md); built only with the terrain component.
    SOUTH = os.path.join(src, "data/south_pole_terrain.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        gpkg, js, gj = (os.path.join(tmp, n) for n in ("sp.gpkg", "sp.json", "sp.geojson"))
        code, out, err = run("--map", SOUTH, "--gpkg", gpkg, "--json", js, "--geojson", gj)
        check("south_pole_terrain.yaml exit 0", code == 0, f"{code} {err}")
        check("the summary counts the catalog's rows", re.search(r"terrain: catalog \S+synthetic_craters.csv: 400 rows, "
              r"11 craters kept \(343 below the minimum diameter, 46 too far\)", out), out)
        check("the summary identifies the DEM's CRS", "IAU_2015:30135" in out and "1000x1000, 20 m/px" in out, out)
        r = subprocess.run(["ogrinfo", "-so", gpkg, "sites"], capture_output=True, text=True)
        check("ogrinfo reads the GeoPackage with the Moon CRS", r.returncode == 0 and "Moon (2015) - Sphere" in r.stdout
              and "1737400" in r.stdout, r.stdout + r.stderr)
        r = subprocess.run(["ogrinfo", "-q", gpkg], capture_output=True, text=True)
        layers = re.findall(r"^\d+: (\w+)", r.stdout, re.M)
        check("the GeoPackage has its layers", sorted(layers) == ["candidates", "clearance", "contour", "obstacles", "path",
                                                              "sites"], r.stdout)
        r = subprocess.run(["ogrinfo", "-q", gpkg, "obstacles", "-where", "origin = 'dem'"], capture_output=True, text=True)
        check("DEM obstacles are marked by origin", r.stdout.count("OGRFeature") > 10, r.stdout[:400])
        doc = json.load(open(js))
        validate_schema(doc, json.load(open(os.path.join(src, "docs/output.schema.json"))))
        g = doc["geographic"]
        check("the JSON gives the lander at the frame centre in lat/lon", abs(g["lander"]["lat"] + 88.5) < 1e-9
              and abs(g["lander"]["lon"] - 45.0) < 1e-9, g["lander"])
        check("the JSON gives the target's lat/lon back", abs(g["target"]["lat"] + 88.1) < 1e-9
              and abs(g["target"]["lon"] - 25.0) < 1e-9, g["target"])
        check("the JSON gives the path's vertices in lat/lon", g["chosen"] and len(g["chosen"]["path_vertices"]) >= 2, g)
        r = subprocess.run(["ogrinfo", "-so", gj, "-al"], capture_output=True, text=True)
        check("the GeoJSON carries the frame's Moon CRS", "Moon (2015) - Sphere" in r.stdout, r.stdout[:500] + r.stderr)
        p = subprocess.run([exe, "--map", SOUTH, "--gpkg", "-", "--quiet"], capture_output=True, timeout=300)
        check("--gpkg - writes the GeoPackage to stdout", p.returncode == 0 and p.stdout.startswith(b"SQLite format 3\0"),
              f"{p.returncode} {p.stderr[:300]}")
        # Errors: the data files' own lines, the scenario's keys, and usage.
        code, out, err = run(*FAST, "--gpkg", gpkg + "2")
        check("--gpkg without a frame is a usage error", code == 1 and "'frame'" in err and not os.path.exists(gpkg + "2"),
              f"{code} {err}")
        cat = os.path.join(tmp, "bad.csv")
        with open(cat, "w") as f:
            f.write("CRATER_ID,LAT_CIRC_IMG,LON_CIRC_IMG,DIAM_CIRC_IMG\nA,1,2,3\nB,1,east,3\n")
        base = "frame: {lat: -88.5, lon: 45}\nlander: {position: [0, 0]}\ntarget: [5, 5]\nreachable: {radius: 2, candidates: 8}\n"
        sc = os.path.join(tmp, "bad_catalog.yaml")
        with open(sc, "w") as f:
            f.write(base + "terrain:\n  craters:\n    - {file: bad.csv, format: robbins, within_km: 50}\n")
        code, out, err = run("--map", sc)
        check("a malformed catalog row: exit 2, CATALOG:LINE:COLUMN and the column", code == 2 and
              err.startswith(cat + ":3:5: 'LON_CIRC_IMG': must be a number, got 'east'"), f"{code} {err}")
        with open(sc, "w") as f:
            f.write(base + "terrain:\n  dem: {file: none.tif, max_slope_deg: 10, max_roughness_m: 1, baseline_m: 20}\n")
        code, out, err = run("--map", sc)
        check("a DEM that cannot be read: exit 2, the scenario's line and key", code == 2 and
              err.startswith(sc + ":6:8: 'terrain.dem.file': the DEM") and "none.tif" in err, f"{code} {err}")
        dem = os.path.join(src, "data/terrain/south_pole_dem.tif")
        line = "  dem: {file: %s, max_slope_deg: 10, max_roughness_m: 1, baseline_m: 1e12}\n" % dem
        with open(sc, "w") as f:
            f.write(base + "terrain:\n" + line)
        code, out, err = run("--map", sc)
        check("a baseline wider than the DEM: exit 2 at the baseline's line and column, with the DEM's extent",
              code == 2 and err.startswith(f"{sc}:6:{line.index('1e12') + 1}: 'terrain.dem.baseline_m': 1e+12 m is "
                                           "wider than the DEM") and "1000 x 1000 cells of 20 m: 20000 m across" in err,
              f"{code} {err}")
        # Ctrl-C while a long DEM classification runs (a 2 km baseline on 20 m cells: a 101-cell window,
        # half a minute): exit 130 within a second, nothing written (it was the signal's default action).
        slow = os.path.join(tmp, "slow_dem.yaml")
        with open(slow, "w") as f:
            f.write(open(SOUTH).read().replace("baseline_m: 60", "baseline_m: 2000")
                    .replace("file: terrain/", "file: " + os.path.join(src, "data/terrain") + "/"))
        out_j = os.path.join(tmp, "slow_dem.json")
        p = subprocess.Popen([exe, "--map", slow, "--json", out_j], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
        time.sleep(2.0)
        t0 = time.time()
        p.send_signal(signal.SIGINT)
        o, e = p.communicate(timeout=60)
        dt = time.time() - t0
        check("SIGINT while the DEM is classified exits 130 within 1 s, says so and writes nothing",
              p.returncode == 130 and dt < 1.0 and "interrupted (SIGINT) while reading the terrain: nothing written" in e
              and not os.path.exists(out_j), f"{p.returncode} {dt:.2f} s {e}")
        # An output onto the scenario's catalog or DEM: a usage error, the data file intact.
        data = os.path.join(tmp, "data_copy")
        shutil.copytree(os.path.join(src, "data/terrain"), data)
        own = os.path.join(tmp, "own_terrain.yaml")
        with open(own, "w") as f:
            f.write(open(SOUTH).read().replace("file: terrain/", "file: data_copy/"))
        for flag, name, what in [("--gpkg", "south_pole_dem.tif", "is the scenario's DEM (terrain.dem)"),
                                 ("--geojson", "synthetic_craters.csv", "is a crater catalog of the scenario (terrain.craters[0])")]:
            dest = os.path.join(data, name)
            code, out, err = run("--map", own, "--radius", "11", flag, dest)
            check(f"{flag} onto the scenario's {name}: usage error, the file intact", code == 1 and what in err
                  and open(dest, "rb").read() == open(os.path.join(src, "data/terrain", name), "rb").read(), f"{code} {err}")
        code, out, err = run("--map", "-", stdin=base.replace("lat: -88.5", "lat: -98.5"))
        check("a frame off the Moon: exit 2 at its line", code == 2 and err.startswith("<stdin>:1:") and "frame.lat" in err,
              f"{code} {err}")

elif group == "campaign":
    # Dispersion campaigns on the command line (docs/campaigns.md); the lines themselves are
    # checked against Python's in tests/python/test_campaign.py.
    FIELD = os.path.join(src, "data/campaign_crater_field.yaml")
    SPEC = os.path.join(src, "data/dispersions.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "c.jsonl")
        # A coarse mesh tolerance: these check the command line, not the reach (seconds also under ASan).
        code, o, err = run("--map", FIELD, "--dispersions", SPEC, "--cases", "3-4", "--jsonl", out, "--mesh-tolerance", "1e-3")
        lines = open(out).read().splitlines() if os.path.exists(out) else []
        check("a 2-case shard: exit 0, two lines", code == 0 and len(lines) == 2, f"{code} {err}")
        recs = [json.loads(l) for l in lines]
        check("lines are in case order with seeds and draws", [r["case"] for r in recs] == [3, 4]
              and all(r["seed"].isdigit() and "m0" in r["inputs"] for r in recs), lines[:1])
        check("the summary counts outcomes and cases per second", "cases 3-4 of 200" in o and "cases/s" in o, o)
        one = os.path.join(tmp, "one.jsonl")
        code, o, err = run("--map", FIELD, "--dispersions", SPEC, "--cases", "3-4", "--jsonl", one, "--mesh-tolerance",
                           "1e-3", "--threads", "1")
        check("cases on one thread and on two (--threads 2): the same file, byte for byte",
              code == 0 and open(one).read() == open(out).read() and run("--map", FIELD, "--dispersions", SPEC,
              "--cases", "3-4", "--jsonl", "-", "--quiet", "--mesh-tolerance", "1e-3", "--threads", "2")[1]
              == open(out).read(), f"{code} {err}")
        # Cases side by side run their KKT solves on one thread each: with the solver's second
        # chain left on (it spins between tasks), two cases at once took six times the CPU of the
        # same cases on one thread, three times the wall-clock time. CPU time, not wall-clock: a
        # ratio of the same work, robust to a loaded machine.
        shard = ("--map", FIELD, "--dispersions", SPEC, "--cases", "3-6", "--jsonl", "-", "--quiet",
                 "--mesh-tolerance", "1e-3")
        c1, cpu1 = cpu_seconds(*shard, "--threads", "1")
        c2, cpu2 = cpu_seconds(*shard, "--threads", "2")
        check("four cases on two threads use no more than 1.6x the CPU time of one thread",
              c1 == 0 and c2 == 0 and cpu2 < 1.6 * cpu1, f"{c1} {c2}: {cpu1:.2f} s vs {cpu2:.2f} s")
        code, o, err = run("--map", FIELD, "--dispersions", SPEC, "--cases", "4", "--jsonl", "-", "--quiet",
                           "--mesh-tolerance", "1e-3")
        check("--cases 4 alone to stdout: the same line", code == 0 and o == lines[1] + "\n", f"{code} {err}")
        short = os.path.join(tmp, "short.yaml")
        with open(short, "w") as f:
            f.write("seed: 1\ncases: 2\nvariables:\n  m_min: {uniform: {low: 399.0, high: 399.9}}\n")
        code, o, err = run("--map", FIELD, "--dispersions", short, "--jsonl", os.path.join(tmp, "s.jsonl"))
        check("the summary breaks reach_failed down by cause", code == 0 and
              "outcomes: reach_failed 2 (cannot_land 2)" in o, f"{code} {o} {err}")
        bad = os.path.join(tmp, "bad.yaml")
        with open(bad, "w") as f:
            f.write("seed: 1\ncases: 10\nvariables:\n  isp: {uniform: {low: 210, high: 190}}\n")
        code, o, err = run("--map", FIELD, "--dispersions", bad, "--jsonl", out)
        check("a bad spec: exit 2, SPEC:LINE:COLUMN and the key", code == 2 and
              err.startswith(bad + ":4:") and "'variables.isp.uniform.high'" in err, f"{code} {err}")
        for args, words in [(["--cases", "7-3"], "--cases"), (["--cases", "0-200"], "--cases"),
                            (["--cases", "x"], "--cases"), (["--json", os.path.join(tmp, "j.json")], "--json"),
                            (["--radius", "5"], "--radius")]:
            code, o, err = run("--map", FIELD, "--dispersions", SPEC, "--jsonl", os.path.join(tmp, "u.jsonl"), *args)
            check(f"campaign with {' '.join(args)}: usage error", code == 1 and words in err
                  and not os.path.exists(os.path.join(tmp, "u.jsonl")), f"{code} {err}")
        code, o, err = run("--map", FIELD, "--dispersions", SPEC)
        check("--dispersions without --jsonl: usage error", code == 1, f"{code} {err}")
        spec_copy = os.path.join(tmp, "spec.yaml")
        shutil.copy(SPEC, spec_copy)
        code, o, err = run("--map", FIELD, "--dispersions", spec_copy, "--jsonl", spec_copy)
        check("--jsonl onto the dispersion spec: usage error, the spec intact", code == 1
              and "is the dispersion spec (--dispersions)" in err and open(spec_copy).read() == open(SPEC).read(),
              f"{code} {err}")
        code, o, err = run("--map", os.path.join(src, "data/dense_craters.yaml"), "--dispersions", SPEC, "--jsonl", out + "2")
        check("a mission with a given radius: exit 2, says why", code == 2 and "reachable.radius" in err
              and not os.path.exists(out + "2"), f"{code} {err}")
        p = subprocess.Popen([exe, "--map", FIELD, "--dispersions", SPEC, "--cases", "0-50", "--jsonl", out + "3"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(2.0)
        t0 = time.time()
        p.send_signal(signal.SIGINT)
        o, err = p.communicate(timeout=30)
        check("SIGINT during a campaign: exit 130 within a second, nothing written",
              p.returncode == 130 and time.time() - t0 < 1.0 and not os.path.exists(out + "3"), f"{p.returncode} {err}")

print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
