#!/usr/bin/env bash
# Reach benchmark: lunarsite (bench_reach) and the CasADi peer (shared/anchors/casadi_ref.py)
# on the same machine in the same script, uniform meshes N = 25..400, then the refined
# solve against CasADi's time to the same accuracy. Prints ratios, never bare times alone.
# usage: bench/run-reach.sh [BUILD_DIR]   (default build/release)
#        FULL=1 bench/run-reach.sh        also runs CasADi at N = 1600 (minutes) for time-to-accuracy
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
anchors=${LUNARSITE_ANCHORS:-$root/../shared/anchors}
py=$("$root/bench/peers-venv.sh")
echo "N  lunarsite_s  lunarsite_iter  lunarsite_km  casadi_s  casadi_iter  casadi_km  ratio(casadi/lunarsite)"
for N in 25 50 100 200 400; do
  L=$("$build/bench/bench_reach" --repeat 3 "$N")
  C=$("$py" "$anchors/casadi_ref.py" --N "$N" --variant abs --g 1.62 --isp 200 --repeat 3)
  "$py" - "$L" "$C" <<'PY'
import json, sys
l, c = json.loads(sys.argv[1]), json.loads(sys.argv[2])
print(f"{l['N']:<4} {l['t_wall_min_s']:.4f}  {l['iter']:>5}  {l['x_tf_km']:.5f}  {c['t_wall_min_s']:.4f}  {c['iter']:>5}  {c['x_tf_km']:.5f}  {c['t_wall_min_s']/l['t_wall_min_s']:.2f}")
PY
done
R=$("$build/bench/bench_reach" --repeat 1 refined)
echo "refined: $R"
C1600=null
if [ "${FULL:-0}" = 1 ]; then
  C1600=$("$py" "$anchors/casadi_ref.py" --N 1600 --variant abs --g 1.62 --isp 200 --repeat 1)
fi
"$py" - "$R" "$C1600" <<'PY'
import json, sys
r, c = json.loads(sys.argv[1]), json.loads(sys.argv[2])
ref = 10.9205  # converged optimum (errata)
print(f"refined lunarsite: {r['x_tf_km']:.6f} km, rel. error {abs(r['x_tf_km']-ref)/ref:.1e}, {r['t_wall_min_s']:.3f} s, {r['iter']} iterations")
if c:
    print(f"CasADi uniform N = 1600: {c['x_tf_km']:.6f} km, rel. error {abs(c['x_tf_km']-ref)/ref:.1e}, {c['t_wall_min_s']:.1f} s")
    print(f"time to 1e-4 of the optimum: CasADi / lunarsite = {c['t_wall_min_s'] / r['t_wall_min_s']:.1f}")
else:
    print("CasADi needs N = 1600 on a uniform mesh to reach 1e-4 (errata: more than 50 s); FULL=1 runs it.")
PY
