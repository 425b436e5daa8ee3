"""The 3-D reach at a crossrange bearing against an independent reference (issue 14, docs/moving-lander.md).

bench/casadi_3d_ref.py writes the spec's 3-D lander again in CasADi, with its own Hermite-Simpson transcription
(midpoint controls free) and Ipopt + MUMPS; it shares no code with lunarsite. Here it is given lunarsite's converged
mesh and solution (bench_bearing --csv --mesh) for a lander 20 km up moving 30 m/s east, along the bearing north
(the velocity all cross-track):
- lunarsite's solution must satisfy the reference's defects, tilt-cone rows and bounds (it is a point of that NLP);
- the reference's optimum from there must be within its transcription's difference of lunarsite's r: its free
  midpoint controls are a superset of lunarsite's tied ones, so it may only gain, and by little on this mesh.
"""
import importlib.util
import json
import os
import subprocess

import pytest

from conftest import ROOT


def _load_reference():
    spec = importlib.util.spec_from_file_location("casadi_3d_ref", ROOT / "bench/casadi_3d_ref.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_crossrange_solution_is_a_point_of_the_independent_nlp_and_near_its_optimum(tmp_path):
    exe = os.environ.get("LUNARSITE_BENCH_BEARING", str(ROOT / "build/release/bench/bench_bearing"))
    if not os.access(exe, os.X_OK):
        pytest.fail(f"bench_bearing not found at {exe}: build the release preset or set LUNARSITE_BENCH_BEARING")
    csv, mesh = tmp_path / "solution.csv", tmp_path / "mesh.txt"
    out = subprocess.run([exe, "--velocity", "30", "0", "0", "--bearing", "90", "--csv", str(csv), "--mesh", str(mesh)],
                         check=True, capture_output=True, text=True).stdout
    lun = json.loads(out)
    assert lun["status"] == "converged"
    import numpy as np

    ref = _load_reference()
    nodes = np.loadtxt(mesh)
    guess = np.loadtxt(csv, delimiter=",")
    assert len(guess) == 2 * len(nodes) - 1  # the nodes and the midpoints
    r = ref.solve(len(nodes) - 1, 0.0, -30.0, 0.0, 8e3, guess, nodes)
    # lunarsite's solution in the reference's NLP: defects (scaled states) and cone rows to its tolerances.
    assert r["start_r_km"] == pytest.approx(lun["r_km"], rel=1e-9)  # bench_bearing prints 10 digits
    assert r["start_defect"] < 1e-7
    assert r["start_cone_violation"] < 1e-7
    assert r["start_bound_violation"] == 0.0
    # The reference's optimum from there: free midpoint controls can only add; measured +8.6e-5.
    assert r["success"], r["status"]
    assert r["r_km"] >= lun["r_km"] * (1 - 1e-6)
    assert r["r_km"] <= lun["r_km"] * (1 + 2e-4)
