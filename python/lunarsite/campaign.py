"""Dispersion campaigns on Dask (docs/campaigns.md).

A campaign is a mission (a scenario) and a dispersion spec (YAML: distributions of m0, m_min,
isp, thrust_scale, h0 and the lander's velocity, and a master seed). Case k's draws depend only
on (the master seed, k), so every case can be re-run alone and gives the same JSON line, here,
in ``site_decider --dispersions``, on any worker.

>>> from lunarsite import campaign
>>> c = campaign.run("data/campaign_crater_field.yaml", "data/dispersions.yaml", range(20))  # local Dask cluster
>>> c.site_probability()        # {candidate index: share of the cases that chose it}

``client=None`` starts a local ``dask.distributed`` cluster with one worker *process* per core,
each case on one thread, and closes it afterwards; a ``Client``
connected to any scheduler (e.g. dask-jobqueue's SLURMCluster) runs the cases there instead.
``run_serial`` runs them in this process. Both give the same lines.
"""
from __future__ import annotations

import json
import os
import stat
import tempfile
import time
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _dumps, _lunarsite, _options, _source

Spec = Union[str, "os.PathLike[str]", Dict[str, Any]]
Cases = Union[None, str, range, Sequence[int]]


def _spec_source(spec: Spec) -> Tuple[str, str]:
    """(text, name) of a dispersion spec given as a path or a dict."""
    if isinstance(spec, dict):
        return _dumps(spec, indent=1), "<dict>"
    path = os.fspath(spec)
    with open(path, encoding="utf-8") as f:
        return f.read(), path


def _case_list(cases: Cases, total: int) -> List[int]:
    if cases is None:
        return list(range(total))
    if isinstance(cases, str):  # "A-B" or "A", as --cases
        a, _, b = cases.partition("-")
        lo, hi = int(a), int(b or a)
        cases = range(lo, hi + 1)
    out = [int(k) for k in cases]
    bad = [k for k in out if not 0 <= k < total]
    if bad:
        raise ValueError(f"cases {bad[:5]} are outside the campaign's 0-{total - 1}")
    return out


def _one_case(source: str, is_path: bool, name: str, spec_text: str, spec_name: str, index: int,
              options: Dict[str, Any]) -> Tuple[int, str, str]:
    """One case in a worker: (index, status, JSON line)."""
    status, line = _lunarsite.run_case(source, is_path, name, spec_text, spec_name, index, options)
    return index, status, line


@dataclass
class Campaign:
    """The cases' JSON lines in case order, with the aggregations analysts ask for first."""

    lines: List[str]
    seconds: float = 0.0
    workers: int = 1
    records: List[Dict[str, Any]] = field(init=False)

    def __post_init__(self) -> None:
        self.records = [json.loads(l) for l in self.lines]

    @property
    def cases_per_second(self) -> float:
        return len(self.lines) / self.seconds if self.seconds > 0 else float("nan")

    def to_jsonl(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the lines as ``site_decider --jsonl`` does: a regular file through a temporary file
        beside it, renamed over it once complete (an interrupted write leaves the old file; a
        symlink stays a link and its target gets the lines; an existing file keeps its mode), a FIFO
        or a device straight through."""
        path = os.fspath(path)
        text = "".join(self.lines)
        real = os.path.realpath(path)
        if os.path.exists(real) and not os.path.isfile(real):  # a FIFO, /dev/stdout, ...
            with open(real, "w", encoding="utf-8") as f:
                f.write(text)
            return
        folder, name = os.path.split(real)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + name + ".")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            if os.path.exists(real):
                os.chmod(tmp, stat.S_IMODE(os.stat(real).st_mode))
            else:
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, real)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise

    def site_probability(self) -> Dict[int, float]:
        """The share of all cases that chose each candidate (cases without a site choose none)."""
        n = len(self.records)
        counts: Dict[int, int] = {}
        for r in self.records:
            if r["chosen"] is not None:
                counts[r["chosen"]["index"]] = counts.get(r["chosen"]["index"], 0) + 1
        return {k: v / n for k, v in sorted(counts.items())}

    def _values(self, what: str) -> np.ndarray:
        out = []
        for r in self.records:
            if what == "reach_km":
                v = r["reach_km"]
            else:
                v = r["reach"][what] if r["reach"] else None
            if v is not None:
                out.append(v)
        return np.array(out, dtype=float)

    def percentiles(self, q: Iterable[float] = (5, 50, 95)) -> Dict[str, Dict[float, float]]:
        """Percentiles of the reach (km: the circle's radius, or a footprint's farthest landing) and the
        fuel margin (kg) over the cases that have them."""
        q = list(q)
        res: Dict[str, Dict[float, float]] = {}
        for what in ("reach_km", "fuel_margin_kg"):
            v = self._values(what)
            res[what] = {p: float(np.percentile(v, p)) if len(v) else float("nan") for p in q}
        return res

    def cannot_land(self) -> List[int]:
        """The cases whose vehicle cannot land softly (reach or footprint status cannot_land)."""
        out = []
        for r in self.records:
            st = [r["reach"]["status"] if r["reach"] else None, r["footprint"]["status"] if r["footprint"] else None]
            if "cannot_land" in st:
                out.append(r["case"])
        return out

    def outcomes(self) -> Dict[str, int]:
        res: Dict[str, int] = {}
        for r in self.records:
            res[r["status"]] = res.get(r["status"], 0) + 1
        return dict(sorted(res.items()))

    def site_map(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """A map of chosen-site frequencies (PNG or SVG by the file's extension): each candidate that
        was chosen is a disc at its mean position whose area is its share of the cases, over every
        case's chosen site (grey) and the 5th, 50th and 95th percentile reach about the lander
        (dashed; a moving lander's footprint is not a circle: its cases' sites show its shape)."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        sites: Dict[int, List[Tuple[float, float]]] = {}
        for r in self.records:
            if r["chosen"] is not None:
                sites.setdefault(r["chosen"]["index"], []).append(tuple(r["chosen"]["position"]))
        prob = self.site_probability()
        fig, ax = plt.subplots(figsize=(6.4, 6.0))
        pct = self.percentiles((5, 50, 95))["reach_km"]
        t = np.linspace(0, 2 * np.pi, 361)
        for q, style in ((5, ":"), (50, "--"), (95, ":")):
            if not np.isnan(pct[q]):
                ax.plot(pct[q] * np.cos(t), pct[q] * np.sin(t), style, color="#1f77b4", lw=0.8,
                        label=f"reach, {q}th percentile ({pct[q]:.2f} km)")
        for pts in sites.values():
            xy = np.array(pts)
            ax.plot(xy[:, 0], xy[:, 1], ".", color="0.6", ms=3)
        for k, p in prob.items():
            x, y = np.mean(np.array(sites[k]), axis=0)
            ax.scatter([x], [y], s=600 * p, alpha=0.55, color="#d6006f", edgecolors="none")
            ax.annotate(f"{k}: {100 * p:.0f}%", (x, y), textcoords="offset points", xytext=(7, 7), fontsize=8)
        ax.plot([0], [0], "o", color="#1f3d7a", label="lander's ground point")
        ax.set_aspect("equal")
        ax.set_xlabel("x [km] (east)")
        ax.set_ylabel("y [km] (north)")
        ax.set_title(f"chosen sites over {len(self.records)} cases (disc area: share of cases)")
        ax.legend(loc="best", fontsize=7)
        fig.savefig(path, bbox_inches="tight")
        plt.close(fig)

    def histograms(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Histograms of the reach radius and the fuel margin (PNG or SVG)."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
        for ax, what, label in zip(axes, ("reach_km", "fuel_margin_kg"), ("reach [km]", "fuel margin [kg]")):
            v = self._values(what)
            ax.hist(v, bins=max(5, min(40, len(v) // 3 or 1)), color="#2b7bba")
            ax.set_xlabel(label)
            ax.set_ylabel("cases")
        fig.suptitle(f"{len(self.records)} cases: {', '.join(f'{k} {v}' for k, v in self.outcomes().items())}",
                     fontsize=9)
        fig.savefig(path, bbox_inches="tight")
        plt.close(fig)


def spec_info(dispersions: Spec) -> Dict[str, Any]:
    """The spec's master seed, size and dispersed variables (raises ScenarioError if malformed)."""
    return _lunarsite.spec_info(*_spec_source(dispersions))


def draws(dispersions: Spec, cases: Cases = None) -> List[Dict[str, float]]:
    """Each case's draws alone, without planning: {variable: value} per case, in case order."""
    text, name = _spec_source(dispersions)
    return [_lunarsite.draws(text, name, k) for k in _case_list(cases, _lunarsite.spec_info(text, name)["cases"])]


def run_serial(mission: Any, dispersions: Spec, cases: Cases = None, **options: Any) -> Campaign:
    """Runs the cases one after another in this process."""
    source, is_path, name = _source(mission)
    spec_text, spec_name = _spec_source(dispersions)
    todo = _case_list(cases, _lunarsite.spec_info(spec_text, spec_name)["cases"])
    t0 = time.perf_counter()
    opts = _options(**options)
    lines = [_one_case(source, is_path, name, spec_text, spec_name, k, opts)[2] for k in todo]
    return Campaign(lines, time.perf_counter() - t0, 1)


def run(mission: Any, dispersions: Spec, cases: Cases = None, client: Any = None, **options: Any) -> Campaign:
    """Runs the cases on Dask: a local cluster of one worker process per core (``client=None``) or
    the cluster of the given ``dask.distributed.Client``. Results are in case order and identical
    to :func:`run_serial`'s. ``options`` are :func:`lunarsite.plan`'s (e.g. ``time_limit``)."""
    from dask.distributed import Client, LocalCluster

    source, is_path, name = _source(mission)
    if is_path:
        source = os.path.abspath(source)  # workers may run elsewhere on a shared file system
    spec_text, spec_name = _spec_source(dispersions)
    todo = _case_list(cases, _lunarsite.spec_info(spec_text, spec_name)["cases"])
    opts = _options(**options)
    opts.setdefault("threads", 1)  # one core per worker process; the answer is the same for any
    own = client is None
    cluster = None
    if own:
        # One BLAS thread per process: the workers already fill the cores.
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        workers = len(client.scheduler_info().get("workers", {})) or 1
        t0 = time.perf_counter()
        futures = [client.submit(_one_case, source, is_path, name, spec_text, spec_name, k, opts, pure=False)
                   for k in todo]
        done = client.gather(futures)
        seconds = time.perf_counter() - t0
    finally:
        if own:
            client.close()
            cluster.close()
    by_case = {k: line for k, _, line in done}
    return Campaign([by_case[k] for k in todo], seconds, workers)
