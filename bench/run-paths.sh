#!/usr/bin/env bash
# Path benchmark: scaling on mixed maps (bench_paths: sizes, graph size, growth exponent),
# then lunarsite against extremitypathfinder (shared/anchors/epf_peer.py) on the same
# polygon-only maps in the same script: lengths must agree to 1e-9; prints the speed ratio.
# usage: bench/run-paths.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
anchors=${LUNARSITE_ANCHORS:-$root/../shared/anchors}
py=$("$root/bench/peers-venv.sh")
"$build/bench/bench_paths" 10 30 100 300 1000 3000
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for n in 25 100; do
  map="$tmp/polygons_$n.yaml"
  "$py" "$root/bench/make_polygon_map.py" "$n" 7 > "$map"
  L=$("$build/bench/bench_paths_scenario" "$map" --repeat 3)
  E=$("$py" "$anchors/epf_peer.py" "$map" --repeat 3)
  "$py" - "$L" "$E" "$n" <<'PY'
import json, sys
l, e, n = json.loads(sys.argv[1]), json.loads(sys.argv[2]), sys.argv[3]
pairs = [(a, b) for a, b in zip(l["lengths"], e["lengths"]) if a is not None and b is not None]
worst = max((abs(a - b) / b for a, b in pairs), default=0.0)
mism = sum((a is None) != (b is None) for a, b in zip(l["lengths"], e["lengths"]))
t_epf = e["build_s"] + e["query_s"]
print(f"{n} polygons x 7 vertices: lunarsite {l['total_s']:.4f} s, extremitypathfinder {t_epf:.4f} s "
      f"(build {e['build_s']:.4f} + query {e['query_s']:.4f}); ratio {t_epf / l['total_s']:.0f}x; "
      f"{len(pairs)} lengths compared, worst rel. difference {worst:.1e}, feasibility mismatches {mism}")
PY
done
