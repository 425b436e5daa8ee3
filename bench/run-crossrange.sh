#!/usr/bin/env bash
# The 3-D reach at a crossrange bearing against an independent reference (issue: moving lander):
# lunarsite's converged solve_bearing_reach (bench_bearing) and bench/casadi_3d_ref.py (CasADi, the
# spec's 3-D model written separately, uniform Hermite-Simpson meshes) in the same script. The
# lander moves east at 30 m/s, 20 km up; the bearing is north (90 deg: the velocity is all
# cross-track, 30 m/s to the right). CasADi's discretisation error at N is about |r(N) - r(2N)|;
# lunarsite must agree within it at the finest N. Then the settling runs (docs/moving-lander.md):
# lunarsite's solution and mesh (bench_bearing --csv --mesh) checked as a point of CasADi's NLP on
# that mesh, CasADi's optimum started there and from its own guess, and uniform N = 400 started
# from lunarsite's solution (minutes: the uniform warm start takes ~700 iterations).
# usage: bench/run-crossrange.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
py=$("$root/bench/peers-venv.sh")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
L=$("$build/bench/bench_bearing" --velocity 30 0 0 --bearing 90 --csv "$tmp/nodes.csv" --mesh "$tmp/mesh.txt")
"$build/bench/bench_bearing" --velocity 30 0 0 --bearing 90 --csv "$tmp/dense.csv" --samples 4000 >/dev/null
echo "lunarsite: $L"
prev=""
for N in 100 200 400; do
  C=$("$py" "$root/bench/casadi_3d_ref.py" --along 0 --cross -30 --N "$N")
  "$py" - "$L" "$C" "$prev" <<'PY'
import json, sys
l, c = json.loads(sys.argv[1]), json.loads(sys.argv[2])
p = json.loads(sys.argv[3]) if sys.argv[3] else None
est = abs(c["r_km"] - p["r_km"]) if p else float("nan")
print(f"CasADi N={c['N']}: r = {c['r_km']:.6f} km ({c['status']}, {c['iter']} iterations, {c['seconds']:.1f} s); "
      f"lunarsite {l['r_km']:.6f} km: difference {abs(c['r_km'] - l['r_km']):.2e} km "
      f"({abs(c['r_km'] - l['r_km']) / l['r_km']:.1e} relative); CasADi's change from the previous N {est:.2e} km")
PY
  prev=$C
done
echo "settling runs (CasADi started from lunarsite's solution, and on lunarsite's mesh):"
for run in "mesh cold:--mesh $tmp/mesh.txt" "mesh from lunarsite:--mesh $tmp/mesh.txt --guess $tmp/nodes.csv" \
           "uniform N=400 from lunarsite:--N 400 --guess $tmp/dense.csv"; do
  # shellcheck disable=SC2086
  C=$("$py" "$root/bench/casadi_3d_ref.py" --along 0 --cross -30 ${run#*:})
  "$py" - "$L" "$C" "${run%%:*}" <<'PY'
import json, sys
l, c, name = json.loads(sys.argv[1]), json.loads(sys.argv[2]), sys.argv[3]
start = (f"; lunarsite's point in CasADi's NLP: defect {c['start_defect']:.1e}, cone {c['start_cone_violation']:.1e}, "
         f"bounds {c['start_bound_violation']:.1e}") if "start_defect" in c else ""
print(f"  {name}: r = {c['r_km']:.6f} km ({c['status']}, {c['iter']} iterations, {c['seconds']:.1f} s), "
      f"{(c['r_km'] - l['r_km']) / l['r_km']:+.1e} from lunarsite{start}")
PY
done
