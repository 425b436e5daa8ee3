#!/usr/bin/env bash
# The 3-D reach at a crossrange bearing against an independent reference (issue: moving lander):
# lunarsite's converged solve_bearing_reach (bench_bearing) and bench/casadi_3d_ref.py (CasADi, the
# spec's 3-D model written separately, uniform Hermite-Simpson meshes) in the same script. The
# lander moves east at 30 m/s, 20 km up; the bearing is north (90 deg: the velocity is all
# cross-track, 30 m/s to the right). CasADi's discretisation error at N is about |r(N) - r(2N)|;
# lunarsite must agree within it at the finest N.
# usage: bench/run-crossrange.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
py=$("$root/bench/peers-venv.sh")
L=$("$build/bench/bench_bearing" --velocity 30 0 0 --bearing 90)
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
