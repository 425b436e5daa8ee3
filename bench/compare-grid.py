#!/usr/bin/env python3
"""Side by side: two or more runs of bench_grid (their stdout, one JSON line per vehicle).

Iterations and answers do not depend on the machine, so two grids may run at once when only they
are compared (times are then not comparable with a run alone). Prints, per vehicle and run,
iterations, seconds, x_max and status, then each run's total iterations, total seconds and summary
line (converged, median and worst ratio).

usage: bench/compare-grid.py BASE.json OTHER.json [MORE.json ...]
"""
import json
import sys


def load(path):
    vehicles, summary = {}, {}
    with open(path) as f:
        for line in f:
            if not line.startswith("{"):
                continue
            j = json.loads(line)
            if j.get("summary"):
                summary = j
            elif "vehicle" in j:
                vehicles[j["vehicle"]] = j
    return vehicles, summary


def main(paths):
    if len(paths) < 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    runs = [load(p) for p in paths]
    names = list(runs[0][0])
    for vehicles, _ in runs[1:]:
        names += [n for n in vehicles if n not in names]
    totals = [[0, 0.0] for _ in runs]
    for n in names:
        cells = []
        for i, (vehicles, _) in enumerate(runs):
            j = vehicles.get(n)
            if j is None:
                cells.append(f"{'-':>28}")
                continue
            totals[i][0] += j.get("iterations", 0)
            totals[i][1] += j.get("seconds", 0.0)
            cells.append(f"{j.get('iterations', 0):5d} {j.get('seconds', 0.0):6.2f} "
                         f"{j.get('x_max_km', 0.0):10.6f} {j.get('status', '')[:4]}")
        print(f"{n:22s} " + " | ".join(cells))
    for p, (it, s), (_, summary) in zip(paths, totals, runs):
        print(f"{p}: {it} iterations, {s:.1f} s; converged {summary.get('converged')}, "
              f"median {summary.get('median_ratio')}x, worst {summary.get('worst_ratio')}x"
              + (f" ({summary['worst_vehicle']})" if summary.get("worst_vehicle") else ""))


if __name__ == "__main__":
    main(sys.argv[1:])
