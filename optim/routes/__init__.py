"""Routes a vehicle drives: from segments, a CSV of positions or an OpenStreetMap extract.

``build(spec, profile, base_dir)`` turns one ``route:`` entry into a ``Route``:
stations with arc length, step, curvature, speed and longitudinal acceleration
(speeds from the data, else from ``optim.routes._profile``). Each source is one
module with ``load(spec, base_dir) -> Path``; I/O lives here, never in ``models``.

The package is the route feature: the ``route:`` block (``spec``), its checks (``checks``), the duty
cycle (``loadcases``, ``duty``, ``lock``, ``newton``), the designs' evaluation (``stations``,
``evaluate``, ``bound``), the typed results (``sections``), the stage (``stage``; ``optim.stages._route``
registers it) and its outputs (``report``, ``plots``, ``parquet``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from optim.routes._path import Path, RouteError
from optim.routes._profile import speed_profile, station_acceleration

if TYPE_CHECKING:
    from pathlib import Path as FilePath

    from numpy.typing import ArrayLike

    from optim.routes._spec import ProfileSpec, RouteSpec

__all__ = ["Path", "Route", "RouteError", "build", "distinct_rows"]


@dataclass(frozen=True)
class Route:
    name: str
    share: float
    source: str
    s: np.ndarray  # m, station midpoints
    ds: np.ndarray  # m
    curvature: np.ndarray  # 1/m
    speed: np.ndarray  # m/s
    acceleration: np.ndarray  # m/s^2
    limit: np.ndarray | None = None
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    crossfall: np.ndarray = None  # type: ignore[assignment]  # per station, signed fraction (None: zeros, __post_init__)
    grade: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        for key in ("crossfall", "grade"):
            if getattr(self, key) is None:
                object.__setattr__(self, key, np.zeros_like(self.s))

    @property
    def distance(self) -> float:
        return float(self.ds.sum())

    @property
    def n(self) -> int:
        return len(self.s)


def distinct_rows(columns: list[np.ndarray], weights: ArrayLike) -> tuple[list[np.ndarray], np.ndarray]:
    """The stations given by ``columns`` (one array per input: curvature, speed, ...) as their distinct rows,
    each with the summed ``weights`` (steps [m], or counts) of the stations it stands for. Exact for any
    route total: stations with the same inputs have the same steady state, and totals are sums over stations."""
    table, where = np.unique(np.column_stack(columns), axis=0, return_inverse=True)
    return list(table.T), np.bincount(where.ravel(), weights=np.asarray(weights, float), minlength=len(table))


def speed_changes(given: ArrayLike, capped: ArrayLike) -> dict:
    """How much the profile's limits lowered the data's speeds: share of the stations, largest and mean [km/h]."""
    drop = (np.asarray(given) - np.asarray(capped)) * 3.6
    changed = drop > 1e-6
    return {"stations_changed_share": float(changed.mean()), "largest_reduction_kmh": float(drop.max(initial=0.0)),
            "mean_reduction_kmh": float(drop.mean())}


def beyond_limits(s: np.ndarray, curvature: np.ndarray, speed: np.ndarray, accel: np.ndarray,
                  profile: ProfileSpec) -> dict | None:
    """Where speeds used as given exceed the profile's limits (None: nowhere): the largest of each and the share."""
    lat = speed**2 * np.abs(curvature)
    over = {"lateral_acceleration": (lat, profile.lateral_acceleration), "acceleration": (accel, profile.acceleration),
            "braking": (-accel, profile.braking)}
    out = {}
    for key, (value, limit) in over.items():
        bad = value > limit * (1 + 1e-9)
        if bad.any():
            out[key] = {"largest": float(value.max()), "limit": float(limit), "stations_share": float(bad.mean()),
                        "first_station_m": float(s[np.argmax(bad)])}
    return out or None


def build(spec: RouteSpec, profile: ProfileSpec, base_dir: FilePath | str) -> Route:
    """One route entry (``optim.routes._spec.RouteSpec``) -> Route. Raises RouteError."""
    # imported here for start-up time: the sources import scipy.signal, scipy.interpolate and pyarrow.csv,
    # several times what this package costs (python -X importtime); only a study with routes pays for them
    from optim.routes import _csv_file as csv_file
    from optim.routes import _osm as osm
    from optim.routes import _segments as segments

    kind = next(k for k in ("segments", "csv", "osm") if getattr(spec, k) is not None)
    source = {"segments": segments, "csv": csv_file, "osm": osm}[kind]
    path = source.load(getattr(spec, kind), spec.step, profile, base_dir)
    length = float(np.sum(path.ds))
    if spec.step > length * (1 + 1e-9):
        raise RouteError("step", f"{spec.step:g} m between stations is longer than the route ({length:.4g} m): give a step "
                         "of at most the route's length")
    mode = spec.speeds or ("capped" if kind == "csv" else "data")
    extra: dict[str, dict | None] = {}
    if path.speed is not None and mode == "capped":
        speed, accel = speed_profile(path.s, path.curvature, path.speed, profile.lateral_acceleration,
                                     profile.acceleration, profile.braking, ())
        extra["speed_capping"] = speed_changes(path.speed, speed)
    elif path.speed is not None and mode == "data":
        speed = path.speed
        accel = path.info.get("acceleration")
        if accel is None:
            accel = station_acceleration(path.s, speed**2)
        if kind == "csv":
            extra["speed_warning"] = beyond_limits(path.s, path.curvature, speed, accel, profile)
    else:
        stops = set(path.stops)
        if profile.stop_at_ends:
            stops |= {0, len(path.s) - 1}
        limit = path.limit if path.speed is None else path.speed
        speed, accel = speed_profile(path.s, path.curvature, limit, profile.lateral_acceleration,
                                     profile.acceleration, profile.braking, sorted(stops))
    info = {**{k: v for k, v in path.info.items() if k != "acceleration"}, **{k: v for k, v in extra.items() if v}}
    return Route(spec.name, spec.share, kind, path.s, path.ds, path.curvature, speed, accel,
                 path.limit if path.limit is not None else path.speed, path.x, path.y, info, path.crossfall, path.grade)
