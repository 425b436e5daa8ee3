#!/usr/bin/env bash
# Reach benchmark: lunarsite (bench_reach) and the CasADi peer (shared/anchors/casadi_ref.py)
# on the same machine in the same script. Prints ratios, never bare times alone.
#  1. Uniform meshes N = 25..400. The two transcriptions differ (lunarsite ties midpoint
#     controls to the interval ends, CasADi leaves them free), so x_max differs: the table
#     says by how much, and these ratios are per-mesh costs, not like with like.
#  2. Like with like, time to accuracy: the wall time each needs to get within 1e-4 of the
#     converged optimum (errata: 10.9205 km). lunarsite: the first refinement round within
#     1e-4. CasADi: the first uniform N in 25..400 (or 1600 with FULL=1) within 1e-4; when
#     none is, its N = 400 time is a lower bound (time grows with N).
#  3. Issue 11's targets as ratios, all from this run: the refined solve (on one thread, and
#     with the KKT solver's second chain on a second core) against the MUMPS
#     path (structured KKT solver off; on the same transcription, and on the issue's, the full
#     one without the quadrature reduction of the warm rounds), N = 100 against CasADi, time to 1e-4 against CasADi,
#     the two reference answers (default vehicle, the paper's setting), and with GRID=1 the
#     vehicle grid (bench_grid: converged, median and worst time over nominal), on one KKT thread
#     and on two (~5 minutes for both).
# usage: bench/run-reach.sh [BUILD_DIR]   (default build/release)
#        FULL=1 bench/run-reach.sh        also runs CasADi at N = 1600 (minutes)
#        GRID=1 bench/run-reach.sh        also runs the vehicle grid
#        ROUNDS=K bench/run-reach.sh      K alternating rounds of the compared runs (default 3)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
anchors=${LUNARSITE_ANCHORS:-$root/../shared/anchors}
py=$("$root/bench/peers-venv.sh")
Ns="25 50 100 200 400"
[ "${FULL:-0}" = 1 ] && Ns="$Ns 1600"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Both sides of every ratio are measured in alternation, round by round (ROUNDS, default 3), each
# run the fastest of two solves in its process (the first carries the process's start-up), and
# each side's time is its fastest over the rounds: this machine's speed moves by up to a factor
# of two within minutes, and runs of one side minutes before the other's measured the machine
# as much as the solvers. CasADi's N = 1600 (minutes) runs once.
rounds=${ROUNDS:-3}
for round in $(seq "$rounds"); do
  for N in $Ns; do
    if [ "$N" != 1600 ]; then "$build/bench/bench_reach" --repeat 2 "$N" >>"$tmp/l$N"; fi
    if [ "$N" != 1600 ] || [ "$round" = 1 ]; then
      "$py" "$anchors/casadi_ref.py" --N "$N" --variant abs --g 1.62 --isp 200 --repeat $([ "$N" = 1600 ] && echo 1 || echo 2) >>"$tmp/c$N"
    fi
  done
  "$build/bench/bench_reach" --repeat 2 refined >>"$tmp/refined"
  "$build/bench/bench_reach" --repeat 2 --kkt-threads 2 refined >>"$tmp/refined_t2"
  "$build/bench/bench_reach" --repeat 2 --kkt mumps refined >>"$tmp/refined_mumps"
  "$build/bench/bench_reach" --repeat 2 --kkt mumps --quadratures off refined >>"$tmp/refined_mumps_full"
done
"$build/bench/bench_reach" --repeat 1 --variant signed --g 1.625 refined >"$tmp/paper"
# The grid on one KKT thread, then on two (the CLI's setting on a 2-core machine: each solve,
# the default vehicle's beside it too, puts the KKT solver's second chain on the second core).
if [ "${GRID:-0}" = 1 ]; then
  "$build/bench/bench_grid" >"$tmp/grid"
  "$build/bench/bench_grid" --kkt-threads 2 >"$tmp/grid_t2"
fi
"$py" - "$tmp" $Ns <<'PY'
import json, os, sys
d, Ns = sys.argv[1], sys.argv[2:]
ref, acc = 10.9205, 1e-4  # converged optimum (errata), accuracy for time to accuracy
def load(f):  # the fastest of a file's runs (one JSON line per round)
    runs = [json.loads(l) for l in open(os.path.join(d, f)) if l.startswith("{")]
    return min(runs, key=lambda j: j["t_wall_min_s"])
print("1. uniform meshes (different transcriptions: x_max differs, ratios are per-mesh costs)")
print("N     lunarsite_s  iter  x_km       casadi_s  iter  x_km       x_diff   ratio(casadi/lunarsite)")
for N in Ns:
    c = load("c" + N)
    if not os.path.exists(os.path.join(d, "l" + N)):
        print(f"{N:<5} {'-':>11}  {'-':>4}  {'-':>9}  {c['t_wall_min_s']:8.3f}  {c['iter']:>4}  {c['x_tf_km']:.6f}")
        continue
    l = load("l" + N)
    print(f"{N:<5} {l['t_wall_min_s']:11.4f}  {l['iter']:>4}  {l['x_tf_km']:.6f}  {c['t_wall_min_s']:8.4f}  {c['iter']:>4}  "
          f"{c['x_tf_km']:.6f}  {abs(l['x_tf_km'] - c['x_tf_km']) / c['x_tf_km']:.1e}  {c['t_wall_min_s'] / l['t_wall_min_s']:.2f}")
r = load("refined")
print(f"\nrefined lunarsite: {r['x_tf_km']:.6f} km (rel. error {abs(r['x_tf_km'] - ref) / ref:.1e}), {r['N']} intervals, "
      f"{r['iter']} iterations, {r['t_wall_min_s']:.3f} s, {r['status']}")
print("\n2. time to accuracy (within 1e-4 of 10.9205 km)")
lt = next(((s, n, x) for n, s, x in r["rounds"] if abs(x - ref) / ref <= acc), None)
if lt is None:
    print("lunarsite: no refinement round within 1e-4")
    sys.exit(0)
print(f"lunarsite: {lt[0]:.3f} s (round with {lt[1]} intervals, {lt[2]:.6f} km)")
hit = next((N for N in Ns if abs(load("c" + N)["x_tf_km"] - ref) / ref <= acc), None)
if hit:
    c = load("c" + hit)
    print(f"CasADi:    {c['t_wall_min_s']:.3f} s (uniform N = {hit}, {c['x_tf_km']:.6f} km)")
    tta, tta_op = c['t_wall_min_s'] / lt[0], "="
    print(f"time to accuracy, CasADi / lunarsite = {tta:.1f}")
else:
    c = load("c" + Ns[-1])
    print(f"CasADi:    more than {c['t_wall_min_s']:.3f} s (uniform N <= {Ns[-1]} is not within 1e-4; "
          f"N = {Ns[-1]} gives {c['x_tf_km']:.6f} km; FULL=1 runs N = 1600)")
    tta, tta_op = c['t_wall_min_s'] / lt[0], ">"
    print(f"time to accuracy, CasADi / lunarsite > {tta:.1f}")

print("\n3. issue 11's targets (ratios in this run)")
def row(name, value, target, ok, verdict=None):
    print(f"  {name:<52} {value:<28} target {target:<14} {verdict or ('met' if ok else 'NOT MET')}")
def info(name, value):  # a stricter comparison than the issue's, beside it: no target of its own
    print(f"  {name:<52} {value:<28} (stricter than the issue's line above; not a target)")
m, mf, r2 = load("refined_mumps"), load("refined_mumps_full"), load("refined_t2")
rr, rf = m["t_wall_min_s"] / r["t_wall_min_s"], mf["t_wall_min_s"] / r["t_wall_min_s"]
r2r, r2f = m["t_wall_min_s"] / r2["t_wall_min_s"], mf["t_wall_min_s"] / r2["t_wall_min_s"]
same = r2["iter"] == r["iter"] and r2["x_tf_km"] == r["x_tf_km"]
row("refined, the issue's MUMPS path (full transcription)", f"{rf:.2f} ({mf['t_wall_min_s']:.3f} / {r['t_wall_min_s']:.3f} s)", ">= 5", rf >= 5)
info("  against MUMPS on the same transcription", f"{rr:.2f} ({m['t_wall_min_s']:.3f} / {r['t_wall_min_s']:.3f} s)")
row("  the same on 2 threads (--kkt-threads 2)", f"{r2f:.2f} ({r2['t_wall_min_s']:.3f} s)", ">= 5", r2f >= 5)
info("  2 threads, against MUMPS on the same transcription", f"{r2r:.2f}")
row("  2 threads: the same iterations and x_max", f"{r2['iter']} / {r2['x_tf_km']:.7f} km", "= 1 thread's", same)
if "100" in Ns:
    c100, l100 = load("c100"), load("l100")
    q = c100["t_wall_min_s"] / l100["t_wall_min_s"]
    row("uniform N = 100, CasADi / lunarsite", f"{q:.2f} ({c100['t_wall_min_s']:.3f} / {l100['t_wall_min_s']:.3f} s)", ">= 3", q >= 3)
# Without FULL=1 a ratio under the target is CasADi's N <= 400 lower bound, which proves nothing.
row("time to 1e-4, CasADi / lunarsite", f"{tta_op} {tta:.0f}", ">= 300", tta >= 300,
    "not measured (a lower bound: FULL=1 runs CasADi's N = 1600)" if tta_op == ">" and tta < 300 else None)
for name, f, want in (("default vehicle x_max (km)", "refined", 10.9205), ("the paper's setting x_max (km)", "paper", 11.014)):
    x = load(f)["x_tf_km"]
    row(name, f"{x:.6f} (rel. {abs(x - want) / want:.1e} from {want})", "<= 1e-4 rel.", abs(x - want) / want <= 1e-4)
for f, label in (("grid", "grid"), ("grid_t2", "  grid, 2 threads")):
    if not os.path.exists(os.path.join(d, f)):
        continue
    lines = [json.loads(l) for l in open(os.path.join(d, f)) if l.startswith("{")]
    s = next(l for l in lines if l.get("summary"))
    can = s["vehicles"] - s["cannot_land"]
    row(f"{label}: converged of those that can land", f"{s['converged']} of {can}", "all", s["converged"] == can)
    row(f"{label}: median / worst time over nominal", f"{s['median_ratio']:.2f} / {s['worst_ratio']:.1f} ({s.get('worst_vehicle', '?')})",
        "worst <= 10", s["worst_ratio"] <= 10)
PY
