"""Route source: a CSV file of positions, with optional speed or time.

Columns (header names): ``x, y`` [m] or ``lat, lon`` [deg] (projected to a
local azimuthal equidistant plane with pyproj), optionally ``speed_kmh`` or
``time`` [s]. Curvature from ``optim.routes.geometry``; a speed from time is
the derivative of a smoothing spline of distance against time.
"""
from __future__ import annotations

from pathlib import Path as FilePath

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
from scipy.interpolate import make_smoothing_spline

from optim.routes.geometry import chord_length, curvature_stations
from optim.routes.path import Path, RouteError
from optim.routes.spec import MAX_STATIONS

MIN_POINTS = 5  # the smoothing spline's minimum
MAX_POINTS = 1_000_000


def read_columns(file: FilePath) -> dict:
    if not file.is_file():
        raise RouteError("csv.file", f"no such file {file.name}")
    try:
        table = pacsv.read_csv(file)
    except (pa.ArrowInvalid, OSError) as exc:
        raise RouteError("csv.file", f"{file.name}: not a readable CSV ({str(exc).splitlines()[0]})") from None
    if table.num_rows > MAX_POINTS:
        raise RouteError("csv.file", f"{file.name}: {table.num_rows} rows, more than {MAX_POINTS}")
    cols = {}
    for name in table.column_names:
        try:
            cols[name.strip()] = np.asarray(table.column(name).to_numpy(zero_copy_only=False), float)
        except (ValueError, TypeError, pa.ArrowInvalid):
            raise RouteError("csv.file", f"{file.name}: column '{name}' is not numeric") from None
    return cols


def _check(cols, name, file):
    for key, values in cols.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise RouteError("csv.file", f"{file.name}: row {bad[0] + 2}: {key} is not a finite number")


def positions(cols, file):
    if {"x", "y"} <= cols.keys():
        return cols["x"], cols["y"]
    if {"lat", "lon"} <= cols.keys():
        from pyproj import Proj  # start-up time: pyproj loads only when used (python -X importtime)

        lat, lon = cols["lat"], cols["lon"]
        if np.abs(lat).max() > 90 or np.abs(lon).max() > 180:
            raise RouteError("csv.file", f"{file.name}: lat/lon out of range (degrees expected)")
        proj = Proj(proj="aeqd", lat_0=float(np.mean(lat)), lon_0=float(np.mean(lon)), datum="WGS84")
        return proj(lon, lat)
    raise RouteError("csv.file", f"{file.name}: needs columns x, y [m] or lat, lon [deg] (has {', '.join(cols)})")


def load(spec, step, profile, base_dir) -> Path:
    file = FilePath(base_dir) / spec.file
    cols = read_columns(file)
    _check(cols, spec.file, file)
    x, y = (np.asarray(c, float) for c in positions(cols, file))
    if len(x) < MIN_POINTS:
        raise RouteError("csv.file", f"{file.name}: {len(x)} points, at least {MIN_POINTS} needed")
    gaps = np.hypot(np.diff(x), np.diff(y))
    rep = np.flatnonzero(gaps <= 1e-9 * max(1.0, float(np.abs(np.concatenate([x, y])).max())))
    if rep.size:
        raise RouteError("csv.file", f"{file.name}: row {rep[0] + 3} repeats the point of row {rep[0] + 2}")
    if "time" in cols:
        t = cols["time"]
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            raise RouteError("csv.file", f"{file.name}: row {bad[0] + 3}: time {t[bad[0] + 1]:g} s is not after {t[bad[0]]:g} s (time must increase)")
    u_pts = chord_length(x, y)
    if u_pts[-1] / step > MAX_STATIONS:
        raise RouteError("step", f"{u_pts[-1]:.0f} m at step {step} m is more than {MAX_STATIONS} stations")
    s, ds, k, xs, ys, u = curvature_stations(x, y, step, spec.smoothing_window)
    speed = None
    if "speed_kmh" in cols:
        v = cols["speed_kmh"] / 3.6
        if v.min() < 0:
            raise RouteError("csv.file", f"{file.name}: row {int(np.argmin(v)) + 2}: negative speed_kmh")
        speed = np.interp(u, u_pts, v)
    elif "time" in cols:
        t = cols["time"]
        dist = make_smoothing_spline(t, u_pts)
        speed = np.maximum(np.interp(u, u_pts, dist.derivative()(t)), 0.0)
    limit = None if speed is not None else np.full(len(s), profile.default_speed_kmh.get("csv", 50.0) / 3.6)
    return Path(s=s, ds=ds, curvature=k, speed=speed, limit=limit, x=xs, y=ys, info={"points": len(x)})
