"""Routes a vehicle drives: from segments, a CSV of positions or an OpenStreetMap extract.

``build(spec, profile, base_dir)`` turns one ``route:`` entry into a ``Route``:
stations with arc length, step, curvature, speed and longitudinal acceleration
(speeds from the data, else from ``optim.routes.profile``). Each source is one
module with ``load(spec, base_dir) -> Path``; I/O lives here, never in ``models``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from optim.routes.path import Path, RouteError
from optim.routes.profile import speed_profile, station_acceleration

__all__ = ["Path", "Route", "RouteError", "build"]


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

    @property
    def distance(self) -> float:
        return float(self.ds.sum())

    @property
    def n(self) -> int:
        return len(self.s)


def build(spec, profile, base_dir) -> Route:
    """One route entry (``optim.routes.spec.RouteSpec``) -> Route. Raises RouteError."""
    # imported here for start-up time: the sources import scipy.signal, scipy.interpolate and pyarrow.csv,
    # several times what this package costs (python -X importtime); only a study with routes pays for them
    from optim.routes import csv_file, osm, segments

    kind = next(k for k in ("segments", "csv", "osm") if getattr(spec, k) is not None)
    source = {"segments": segments, "csv": csv_file, "osm": osm}[kind]
    path = source.load(getattr(spec, kind), spec.step, profile, base_dir)
    if path.speed is not None and spec.speeds == "data":
        speed = path.speed
        accel = path.info.get("acceleration")
        if accel is None:
            accel = station_acceleration(path.s, speed**2)
    else:
        stops = set(path.stops)
        if profile.stop_at_ends:
            stops |= {0, len(path.s) - 1}
        limit = path.limit if path.speed is None else path.speed
        speed, accel = speed_profile(path.s, path.curvature, limit, profile.lateral_acceleration,
                                     profile.acceleration, profile.braking, sorted(stops))
    info = {k: v for k, v in path.info.items() if k != "acceleration"}
    return Route(spec.name, spec.share, kind, path.s, path.ds, path.curvature, speed, accel,
                 path.limit if path.limit is not None else path.speed, path.x, path.y, info)
