"""The Python package against the CLI: the same JSON bytes, the same errors, the same numbers."""
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lunarsite


def cli_json(site_decider, *args):
    p = subprocess.run([site_decider, *args, "--reproducible", "--json", "-", "--quiet"], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode in (0, 3), p.stderr
    return p.stdout


@pytest.mark.parametrize("name,args,kw", [
    ("paper_scenario.yaml", ["--radius", "11.01"], {"radius_km": 11.01}),
    ("overlapping_rocks.yaml", [], {}),
    ("enclosed_target.yaml", [], {}),
    ("dense_craters.yaml", ["--candidates", "36", "--clearance", "0.1"], {"candidates": 36, "clearance_km": 0.1}),
])
def test_json_is_the_clis_byte_for_byte(root, site_decider, name, args, kw):
    path = str(root / "data" / name)
    want = cli_json(site_decider, "--map", path, *args)
    got = lunarsite.plan(path, **kw).to_json(timings=False)
    assert got == want


def test_solved_reach_json_and_trajectory_match_the_cli(root, site_decider, tmp_path):
    path = str(root / "data/paper_scenario.yaml")
    csv = tmp_path / "t.csv"
    p = subprocess.run([site_decider, "--map", path, "--reproducible", "--json", "-", "--quiet",
                        "--trajectory-csv", str(csv)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    r = lunarsite.plan(path, solve_reach=True)
    assert r.to_json(timings=False) == p.stdout
    assert r.chosen.index == 61 and abs(r.radius_km - 11.014) < 1e-3 and r.radius_source == "solved"
    t = r.trajectory
    cols = open(csv).readline().strip().split(",")
    assert list(t) == cols
    table = np.genfromtxt(csv, delimiter=",", skip_header=1)
    for k, c in enumerate(cols):
        assert np.array_equal(t[c], table[:, k]), c
    assert abs(t["x_m"][-1] - r.report["trajectory"]["x_max_m"]) < 1e-3 * 11014


def test_result_fields(root):
    r = lunarsite.plan(str(root / "data/paper_scenario.yaml"), radius_km=11.01)
    assert r.status == "chosen" and r.chosen.index == 61
    assert r.chosen.position == pytest.approx([-10.9949, -0.5762], abs=1e-4)
    assert len(r.candidates) == 120 and r.candidates.status[61] == "reachable"
    assert r.candidates.path_length_km[61] == pytest.approx(r.chosen.path.length_km, rel=1e-15)
    assert np.all(np.isnan(r.candidates.path_length_km[r.candidates.status != "reachable"]))
    # The path as arrays: it starts at the site and ends at the target, and its polyline is
    # no longer than the exact length (chords of arcs).
    x, y = r.path.x, r.path.y
    assert (x[0], y[0]) == pytest.approx(tuple(r.chosen.position), abs=1e-9)
    assert (x[-1], y[-1]) == pytest.approx(tuple(r.report["input"]["target"]), abs=1e-9)
    poly = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    assert poly <= r.path.length_km + 1e-9 and poly > r.path.length_km * (1 - 1e-3)
    assert r.trajectory is None and r.footprint is None and r.geographic is None
    assert r.refined.path.length_km <= r.chosen.path.length_km
    assert "<svg" in r.map_svg() and json.loads(r.to_geojson())["type"] == "FeatureCollection"


def test_dict_scenarios_plan_like_files(root):
    d = {"lander": {"position": [0.0, 0.0]}, "target": [-68.0, 50.0], "reachable": {"radius": 11.01, "candidates": 120},
         "obstacles": [{"circle": {"center": [-30.0, 20.0], "radius": 8.0}}]}
    r = lunarsite.plan(d)
    assert r.status == "chosen" and r.report["input"]["file"] == "<dict>"
    assert r.report["input"]["obstacles"][0]["circle"]["radius"] == 8.0


def test_a_moving_lander_that_cannot_land_is_a_result_not_an_error(root, site_decider):
    # Without the fuel (m_min 398 of 400 kg) the footprint ends cannot_land before any solve: the plan is
    # reach_failed, with the footprint and no reach, the same JSON as the CLI's (which exits 8: cannot land).
    d = {"lander": {"position": [0.0, 0.0], "velocity": [-24.0, 18.0, 0.0]}, "target": [-68.0, 50.0],
         "reachable": {"candidates": 24}, "vehicle": {"m_min": 398.0}}
    r = lunarsite.plan(d)
    assert r.status == "reach_failed" and r.footprint["status"] == "cannot_land" and r.report["radius"]["km"] is None
    assert "fuel exhausted" in r.report["reason"] and r.trajectory is None
    p = subprocess.run([site_decider, "--map", "-", "--reproducible", "--json", "-", "--quiet"], input=json.dumps(d),
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 8, p.stderr
    cli, lib = json.loads(p.stdout), json.loads(r.to_json(timings=False))
    assert cli["input"]["file"] == "<stdin>" and lib["input"]["file"] == "<dict>"
    assert {k: v for k, v in cli.items() if k != "input"} == {k: v for k, v in lib.items() if k != "input"}


def test_errors_are_typed_with_the_fields(root):
    with pytest.raises(lunarsite.ScenarioError) as e:
        lunarsite.plan(str(root / "tests/cli/broken/circle_radius_negative.yaml"))
    first = open(root / "tests/cli/broken/circle_radius_negative.yaml").readline()
    assert f"line={e.value.line} " in first and e.value.key in first and e.value.file.endswith("circle_radius_negative.yaml")
    assert isinstance(e.value, lunarsite.Error)
    with pytest.raises(lunarsite.ScenarioError) as e:
        lunarsite.plan({"lander": {"position": [0, 0]}, "target": [1, 1], "reachable": {"candidates": "many"}})
    # A dict has no lines: the key names the place (the line and column of the text the package wrote did not).
    assert e.value.file == "<dict>" and e.value.key == "reachable.candidates"
    assert e.value.line == 0 and e.value.column == 0
    assert str(e.value).startswith("<dict>: 'reachable.candidates': must be a number"), str(e.value)
    with pytest.raises(lunarsite.ScenarioError) as e:
        lunarsite.plan(str(root / "no/such/file.yaml"))
    assert "No such file" in str(e.value) and e.value.line == 0
    with pytest.raises(lunarsite.InvalidParameter) as e:
        lunarsite.plan(str(root / "data/paper_scenario.yaml"), radius_km=11.0, clearance_km=-1.0)
    assert "clearance" in e.value.field
    with pytest.raises(lunarsite.ScenarioError) as e:
        lunarsite.solve_reach({"m_min": 500})
    assert e.value.key == "vehicle.m_min" and e.value.file == "<vehicle>" and e.value.line == 0
    assert str(e.value).startswith("<vehicle>: 'vehicle.m_min': "), str(e.value)
    with pytest.raises(TypeError):
        lunarsite.plan(42)


def test_keyword_options_are_checked_with_their_names(root):
    # Each was accepted silently (candidates=0 took the scenario's, time_limit=-1 went unnoticed with a
    # given radius) or failed with pybind11's "Unable to cast ... to C++ type '?'".
    paper = str(root / "data/paper_scenario.yaml")
    for kw, field in [({"candidates": 0}, "candidates"), ({"candidates": 100001}, "candidates"),
                      ({"threads": -1}, "threads"), ({"threads": 10**20}, "threads"), ({"threads": 257}, "threads"),
                      ({"time_limit": -1.0}, "time_limit"), ({"time_limit": float("nan")}, "time_limit"),
                      ({"mesh_tolerance": 0.0}, "mesh_tolerance")]:
        with pytest.raises(lunarsite.InvalidParameter) as e:
            lunarsite.plan(paper, radius_km=11.01, **kw)
        assert e.value.field == field, (kw, str(e.value))
    for kw, name in [({"candidates": 2.5}, "candidates"), ({"radius_km": "11"}, "radius_km"),
                     ({"threads": True}, "threads"), ({"solve_reach": 1}, "solve_reach")]:
        with pytest.raises(TypeError) as e:
            lunarsite.plan(paper, **({"radius_km": 11.01} | kw))
        assert f"'{name}'" in str(e.value) and "Unable to cast" not in str(e.value), str(e.value)
    r = lunarsite.plan(paper, radius_km=11.01, candidates=12, threads=0, time_limit=5.0)
    assert r.status == "chosen" and len(r.candidates.status) == 12


def test_numpy_numbers_are_the_numbers_they_hold(root):
    # np.int64 candidates and np.float32 radii were TypeErrors ("must be an int, not int64"), and a
    # dict holding numpy values failed in json ("Object of type int64 is not JSON serializable").
    paper = str(root / "data/paper_scenario.yaml")
    plain = lunarsite.plan(paper, radius_km=11.0, candidates=12)
    for kw in [{"radius_km": np.float32(11.0), "candidates": np.int64(12)},
               {"radius_km": np.array(11.0), "candidates": np.int32(12), "threads": np.uint8(1)}]:
        r = lunarsite.plan(paper, **kw)
        assert r.to_json(timings=False) == plain.to_json(timings=False), kw
    with pytest.raises(TypeError) as e:
        lunarsite.plan(paper, radius_km=11.0, candidates=np.bool_(True))
    assert "'candidates' must be an int, not bool" in str(e.value)
    d = {"lander": {"position": np.zeros(2)}, "target": np.array([-68.0, -2.0]),
         "reachable": {"radius": np.float64(11.0), "candidates": np.int64(12)},
         "obstacles": [{"circle": {"center": np.array([-5, 0], dtype=np.int16), "radius": np.float32(1.5)}}]}
    lists = {"lander": {"position": [0.0, 0.0]}, "target": [-68.0, -2.0], "reachable": {"radius": 11.0, "candidates": 12},
             "obstacles": [{"circle": {"center": [-5, 0], "radius": 1.5}}]}
    assert (lunarsite.plan(d).to_json(timings=False).replace("<dict>", "")
            == lunarsite.plan(lists).to_json(timings=False).replace("<dict>", ""))
    with pytest.raises(TypeError) as e:
        lunarsite.plan({"lander": {"position": {0.0, 1.0}}})
    assert "holds a set" in str(e.value)
    assert lunarsite.solve_reach({"m0": np.float32(400.0)}, mesh_tolerance=np.float32(1e-3)).status == "converged"


def test_solve_reach_and_replan():
    r = lunarsite.solve_reach({"attitude_fuel": "signed", "g": 1.625})
    assert r.status == "converged" and abs(r.radius_km - 11.014) < 1e-3
    heavier = lunarsite.solve_reach({"attitude_fuel": "signed", "g": 1.625, "m0": 405}, previous=r)
    cold = lunarsite.solve_reach({"attitude_fuel": "signed", "g": 1.625, "m0": 405})
    assert heavier.status == "converged" and heavier.x_max_m == pytest.approx(cold.x_max_m, rel=1e-5)
    assert heavier.trajectory["t_s"][-1] == pytest.approx(heavier.tf_s)


def test_the_gil_is_released_during_a_solve():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    t0 = time.perf_counter()
    lunarsite.solve_reach({})
    t1 = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if t0 < x < t1]
    assert len(during) >= 0.25 * (t1 - t0) / 0.01, (len(during), t1 - t0)  # the other thread ran throughout


def _interrupted_plan(scenario, after):
    """Plans `scenario` in a child interpreter, with a thread ticking 20 times beside it, and sends it
    SIGINT `after` seconds in: (exit code, stdout, stderr, seconds from the signal to the exit). On
    KeyboardInterrupt the child prints 'interrupted' and the ticks so far, and exits 9."""
    code = ("import lunarsite, sys, threading, time\n"
            "ticks = []\n"
            "threading.Thread(target=lambda: [ticks.append(time.sleep(0.05)) for _ in range(20)], daemon=True).start()\n"
            "try:\n lunarsite.plan(sys.argv[1])\nexcept KeyboardInterrupt:\n print('interrupted', len(ticks)); sys.exit(9)\n")
    p = subprocess.Popen([sys.executable, "-c", code, str(scenario)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    time.sleep(after)
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    return p.returncode, out, err, time.time() - t0


def test_ctrl_c_cancels_a_solve(root, tmp_path):
    # The grid's slowest vehicle (m_min 150 kg from 15 km: seconds even with control smoothing), so that the
    # signal lands during the solve however fast the engine gets; the paper's reach now ends within 1.5 s.
    slow = tmp_path / "slow_reach.yaml"
    text = (root / "data/paper_scenario.yaml").read_text()
    assert "vehicle:\n  attitude_fuel: signed\n  g: 1.625\n" in text
    slow.write_text(text.replace("vehicle:\n  attitude_fuel: signed\n  g: 1.625\n",
                                 "vehicle:\n  m_min: 150\n  h0: 15000\n"))
    code, out, err, seconds = _interrupted_plan(slow, after=1.5)
    assert code == 9 and "interrupted" in out, (code, out, err)
    assert seconds < 2.0


@pytest.mark.skipif(not lunarsite.has_terrain, reason="no terrain component")
def test_ctrl_c_stops_a_long_dem_classification(root, tmp_path):
    # A 2 km baseline on the bundled DEM's 20 m cells: a 101-cell window, about 30 s of classification,
    # which held the GIL and ignored Ctrl-C until it ended.
    text = (root / "data/south_pole_terrain.yaml").read_text()
    assert "baseline_m: 60" in text
    slow = tmp_path / "slow_dem.yaml"
    slow.write_text(text.replace("baseline_m: 60", "baseline_m: 2000").replace("file: terrain/",
                                                                               f"file: {root}/data/terrain/"))
    code, out, err, seconds = _interrupted_plan(slow, after=2.0)
    assert code == 9 and "interrupted" in out, (code, out, err)
    assert seconds < 1.0
    assert out.split()[-1] == "20", out  # the other thread ran during the classification: the GIL was released
