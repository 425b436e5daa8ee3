#!/usr/bin/env python3
"""Campaign throughput (docs/campaigns.md): the same cases serially in this process, then on a
local Dask cluster of one worker process per core, in the same script; prints cases per second
for both and their ratio (target: at least 1.8x on 2 cores), and checks the lines are equal.

usage: $(scripts/python-env) bench/run-campaign.py [CASES] [MISSION] [SPEC]
"""
import os
import sys
import time

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
n = int(sys.argv[1]) if len(sys.argv) > 1 else 60
mission = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "data/campaign_crater_field.yaml")
spec = sys.argv[3] if len(sys.argv) > 3 else os.path.join(root, "data/dispersions.yaml")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy and the solver load: one core per case

from dask.distributed import Client, LocalCluster  # noqa: E402

from lunarsite import campaign  # noqa: E402


def main():  # Dask's worker processes are spawned: they import this file, which must not run it
    serial = campaign.run_serial(mission, spec, range(n), threads=1)
    print(f"serial: {n} cases in {serial.seconds:.1f} s: {serial.cases_per_second:.3f} cases/s; {serial.outcomes()}")
    with LocalCluster(n_workers=os.cpu_count(), threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.run(lambda: __import__("lunarsite.campaign"))  # the workers are up and have loaded lunarsite
        dask = campaign.run(mission, spec, range(n), client=client)
    print(f"dask, {dask.workers} worker processes: {n} cases in {dask.seconds:.1f} s: {dask.cases_per_second:.3f} cases/s")
    print(f"throughput ratio dask/serial: {dask.cases_per_second / serial.cases_per_second:.2f} "
          f"(target >= 1.8 with 2 workers); lines identical: {dask.lines == serial.lines}")
    return 0 if dask.lines == serial.lines else 1


if __name__ == "__main__":
    sys.exit(main())
