"""lunarsite: where a low-fuel lunar lander should come down instead (docs/python.md).

>>> import lunarsite
>>> r = lunarsite.plan("data/paper_scenario.yaml")
>>> r.chosen.index, round(r.radius_km, 3)
(61, 11.014)

``plan`` runs the library's whole pipeline (the reach solve or a moving lander's footprint,
candidates, rover paths, the decision) and returns a :class:`PlanResult` whose ``to_json()`` is
the CLI's JSON report. ``solve_reach`` solves the maximum-downrange problem alone, warm-started
from a previous result for re-plans. :mod:`lunarsite.campaign` runs dispersion campaigns on Dask.
The GIL is released during every solve; Ctrl-C cancels it (KeyboardInterrupt).
"""
from __future__ import annotations

import io
import json
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _lunarsite
from .errors import Cancelled, Error, InvalidObstacle, InvalidParameter, LimitExceeded, ScenarioError

__version__: str = _lunarsite.__version__
has_terrain: bool = _lunarsite.has_terrain

__all__ = ["plan", "solve_reach", "PlanResult", "Reach", "Site", "Candidates", "Path", "Error", "ScenarioError",
           "InvalidParameter", "InvalidObstacle", "LimitExceeded", "Cancelled", "__version__", "has_terrain"]

Scenario = Union[str, "os.PathLike[str]", Dict[str, Any]]


def _plain(value: Any) -> Any:
    """A numpy scalar or 0-d array as the Python number it holds (np.int64(12) is an int, np.float32
    a float, np.bool_ a bool), so that options and dicts from numpy code are read as the numbers they are."""
    if isinstance(value, np.generic) or (isinstance(value, np.ndarray) and value.ndim == 0):
        return value.item()
    return value


def _json_default(value: Any) -> Any:
    """json.dumps's hook for a dict scenario, vehicle or spec: numpy scalars and arrays as numbers and lists."""
    if isinstance(value, (np.generic, np.ndarray)):
        return value.tolist()
    raise TypeError(f"a scenario, vehicle or spec dict holds a {type(value).__name__} ({value!r:.60}), which is not a "
                    "number, a string, a bool, None, a list or a dict")


def _dumps(d: Dict[str, Any], **kw: Any) -> str:
    return json.dumps(d, default=_json_default, **kw)


def _source(scenario: Scenario) -> Tuple[str, bool, str]:
    """(source, is_path, name) for the core: a file's path, or a dict as YAML (JSON is YAML)."""
    if isinstance(scenario, dict):
        return _dumps(scenario, indent=1), False, "<dict>"
    if isinstance(scenario, (str, os.PathLike)):
        path = os.fspath(scenario)
        return path, True, path
    raise TypeError(f"a scenario is a path or a dict, not {type(scenario).__name__}")


def _options(**kw: Any) -> Dict[str, Any]:
    return {k: _plain(v) for k, v in kw.items() if v is not None}


def _trajectory(csv_text: Optional[str]) -> Optional[Dict[str, np.ndarray]]:
    """The trajectory CSV (the CLI's --trajectory-csv) as a dict of numpy arrays, one per column."""
    if csv_text is None:
        return None
    table = np.genfromtxt(io.StringIO(csv_text), delimiter=",", names=True, dtype=float)
    table = np.atleast_1d(table)
    return {name: np.asarray(table[name], dtype=float) for name in table.dtype.names}


def _num(v: Any) -> float:
    return math.nan if v is None else float(v)


@dataclass(frozen=True)
class Path:
    """A rover path: its primitives (segments and arcs, as in the JSON) and the sampled polyline."""

    length_km: float
    primitives: List[Dict[str, Any]]
    x: np.ndarray
    y: np.ndarray

    @staticmethod
    def from_json(p: Dict[str, Any], per_arc: int = 48) -> "Path":
        xs: List[float] = []
        ys: List[float] = []
        for q in p["primitives"]:
            if q["type"] == "segment":
                if not xs:
                    xs.append(q["from"][0]), ys.append(q["from"][1])
                xs.append(q["to"][0]), ys.append(q["to"][1])
            else:
                c, r, a0, a1 = q["center"], q["radius_km"], q["start_angle_rad"], q["end_angle_rad"]
                for i in range(0 if not xs else 1, per_arc + 1):
                    t = a0 + (a1 - a0) * i / per_arc
                    xs.append(c[0] + r * math.cos(t)), ys.append(c[1] + r * math.sin(t))
        return Path(_num(p["length_km"]), p["primitives"], np.array(xs), np.array(ys))


@dataclass(frozen=True)
class Site:
    """A chosen or refined site: map position (km), bearing (degrees from east), its path."""

    index: Optional[int]
    bearing_deg: float
    position: np.ndarray
    path: Path


@dataclass(frozen=True)
class Candidates:
    """Every candidate, as arrays: index, bearing_deg, x, y (km), status ('reachable',
    'inside_obstacle', 'unreachable'), path_length_km (NaN unless reachable), obstacle (-1: none)."""

    index: np.ndarray
    bearing_deg: np.ndarray
    x: np.ndarray
    y: np.ndarray
    status: np.ndarray
    path_length_km: np.ndarray
    obstacle: np.ndarray

    def __len__(self) -> int:
        return len(self.index)


class PlanResult:
    """The outcome of :func:`plan`. Every field comes from the JSON report (docs/output.md)."""

    def __init__(self, impl: "_lunarsite.Plan"):
        self._impl = impl
        self.report: Dict[str, Any] = json.loads(impl.to_json(True))
        d = self.report
        self.status: str = d["status"]
        self.reason: str = d["reason"]
        self.warnings: List[str] = d["warnings"]
        self.radius_km: Optional[float] = d["radius"]["km"]
        self.radius_source: str = d["radius"]["source"]
        self.footprint: Optional[Dict[str, Any]] = d["footprint"]
        self.divert: Optional[Dict[str, Any]] = d["divert"]  # a moving lander's trajectory to the site
        self.geographic: Optional[Dict[str, Any]] = d["geographic"]
        c = d["candidates"]
        self.candidates = Candidates(
            index=np.array([e["index"] for e in c], dtype=int),
            bearing_deg=np.array([e["bearing_deg"] for e in c], dtype=float),
            x=np.array([e["position"][0] for e in c], dtype=float),
            y=np.array([e["position"][1] for e in c], dtype=float),
            status=np.array([e["status"] for e in c], dtype=object),
            path_length_km=np.array([_num(e["path_length_km"]) for e in c], dtype=float),
            obstacle=np.array([-1 if e["obstacle"] is None else e["obstacle"] for e in c], dtype=int))
        ch, rf = d["chosen"], d["refined"]
        self.chosen: Optional[Site] = None if ch is None else Site(
            ch["index"], ch["bearing_deg"], np.array(ch["position"], dtype=float), Path.from_json(ch["path"]))
        self.refined: Optional[Site] = None if rf is None else Site(
            None, rf["bearing_deg"], np.array(rf["position"], dtype=float), Path.from_json(rf["path"]))

    @property
    def path(self) -> Optional[Path]:
        """The chosen candidate's rover path (None without a chosen site)."""
        return self.chosen.path if self.chosen else None

    @property
    def trajectory(self) -> Optional[Dict[str, np.ndarray]]:
        """The CLI's --trajectory-csv as arrays, at every node and midpoint: the reach's t_s, x_m,
        h_m, vx_m_s, vh_m_s, m_kg, theta_deg, q_deg_s, td_n, tatt_n, or for a moving lander its divert's
        t_s, x_km, y_km, along_m, cross_m, h_m, ... (docs/output.md); None when neither was solved."""
        return _trajectory(self._impl.trajectory_csv())

    def to_json(self, timings: bool = True) -> str:
        """The CLI's JSON report, byte for byte (``timings=False``: ``site_decider --reproducible``)."""
        return self._impl.to_json(timings)

    def map_svg(self, show_graph: bool = False) -> str:
        return self._impl.map_svg(show_graph)

    def to_geojson(self) -> str:
        return self._impl.to_geojson()

    def to_geopackage(self) -> bytes:
        """The GeoPackage of ``site_decider --gpkg`` (needs the scenario's frame and the terrain component)."""
        return self._impl.to_geopackage()

    def __repr__(self) -> str:
        where = f"candidate {self.chosen.index}" if self.chosen else "no site"
        return f"<PlanResult {self.status}: {where}, radius {self.radius_km} km>"


def plan(scenario: Scenario, *, radius_km: Optional[float] = None, candidates: Optional[int] = None,
         clearance_km: Optional[float] = None, solve_reach: bool = False, time_limit: Optional[float] = None,
         mesh_tolerance: Optional[float] = None, threads: Optional[int] = None) -> PlanResult:
    """Plans a mission: ``scenario`` is a scenario file's path or a dict of the same format
    (docs/scenario-format.md). The keyword options are the CLI's (``--radius``, ``--candidates``,
    ``--clearance``, ``--time-limit``, ``--mesh-tolerance``, ``--threads``; ``solve_reach=True``
    solves the reach even with a given radius, for the trajectory). Raises :class:`ScenarioError`
    for a bad scenario; outcomes (no site, a failed reach) are statuses, not exceptions."""
    source, is_path, name = _source(scenario)
    opts = _options(radius_km=radius_km, candidates=candidates, clearance_km=clearance_km, solve_reach=solve_reach,
                    time_limit=time_limit, mesh_tolerance=mesh_tolerance, threads=threads)
    return PlanResult(_lunarsite.plan(source, is_path, name, opts))


class Reach:
    """The maximum-downrange solve of :func:`solve_reach`."""

    def __init__(self, impl: "_lunarsite.Reach"):
        self._impl = impl
        self.status: str = impl.status
        self.reason: str = impl.reason
        ok = self.status in ("converged", "mesh_budget_exhausted")
        self.x_max_m: Optional[float] = impl.x_max_m if ok else None
        self.tf_s: Optional[float] = impl.tf_s if ok else None
        self.fuel_used_kg: Optional[float] = impl.fuel_used_kg if ok else None
        self.iterations: int = impl.iterations
        self.intervals: int = impl.intervals
        self.error_estimate: float = impl.error_estimate

    @property
    def radius_km(self) -> Optional[float]:
        return None if self.x_max_m is None else self.x_max_m / 1000.0

    @property
    def trajectory(self) -> Optional[Dict[str, np.ndarray]]:
        return _trajectory(self._impl.trajectory_csv())

    def __repr__(self) -> str:
        return f"<Reach {self.status}: x_max {self.x_max_m} m, {self.iterations} iterations>"


def solve_reach(vehicle_dict: Optional[Dict[str, Any]] = None, previous: Optional[Reach] = None, *,
                time_limit: Optional[float] = None, mesh_tolerance: Optional[float] = None) -> Reach:
    """Solves the reach for a vehicle given as the scenario's ``vehicle`` section (same keys, units
    and checks: ``{"m0": 400, "g": 1.625, "attitude_fuel": "signed"}``). With ``previous`` (an earlier
    :class:`Reach`) it re-plans from that solution: trajectory, mesh and multipliers."""
    text = _dumps(vehicle_dict or {})
    return Reach(_lunarsite.solve_reach(text, previous._impl if previous is not None else None,
                                        _options(time_limit=time_limit, mesh_tolerance=mesh_tolerance)))
