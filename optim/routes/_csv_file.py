"""Route source: a CSV file of positions, with optional speed or time.

Columns (header names): ``x, y`` [m] or ``lat, lon`` [deg] (projected to a
local azimuthal equidistant plane with pyproj), optionally ``speed_kmh`` or
``time`` [s]. Curvature from ``optim.routes._geometry``; a speed from time is
the derivative of a smoothing spline of distance against time.
"""
from __future__ import annotations

import re
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
from scipy.interpolate import make_smoothing_spline

from optim.routes._geometry import chord_length, curvature_stations
from optim.routes._path import Path, RouteError
from optim.routes._spec import MAX_CROSSFALL, MAX_GRADE, MAX_STATIONS

if TYPE_CHECKING:
    from optim.routes._spec import CsvSpec, ProfileSpec

MIN_POINTS = 5  # the smoothing spline's minimum
MAX_POINTS = 1_000_000
MAX_BYTES = 64_000_000  # a million rows of a few numbers each
USED = ("x", "y", "lat", "lon", "speed_kmh", "time")
MIN_TIME_STEP = 1e-3  # s between rows: a GPS log records at most a few hundred points a second
MAX_TIME = 1e7  # s (116 days): the span of one route's time column
MAX_MEAN_SPEED = 100.0  # m/s (360 km/h): faster than that, the times do not belong to a road vehicle's route


def read_columns(file: FilePath) -> dict[str, np.ndarray]:
    """The CSV's columns as floats; every problem a RouteError naming the file (never echoing its content)."""
    if not file.is_file():
        raise RouteError("csv.file", f"no such file {file.name} in {file.parent} (a relative path is taken from the study file's folder)")
    raw = read_bytes(file, MAX_BYTES, "csv.file")
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise RouteError("csv.file", f"{file.name}: line {line}: not UTF-8 (byte 0x{raw[exc.start]:02x}); save it as UTF-8") from None
    try:
        table = pacsv.read_csv(pa.BufferReader(raw))
    except (pa.ArrowInvalid, OSError, UnicodeDecodeError) as exc:
        raise RouteError("csv.file", f"{file.name}: not a readable CSV ({_reason(exc)})") from None
    if table.num_rows > MAX_POINTS:
        raise RouteError("csv.file", f"{file.name}: {table.num_rows} rows, more than {MAX_POINTS}")
    names = [n.strip() for n in table.column_names]
    for name in names:
        if names.count(name) > 1:
            raise RouteError("csv.file", f"{file.name}: column '{name}' appears {names.count(name)} times in the header")
    cols = {}
    for name, column in zip(names, table.columns):
        if not (pa.types.is_integer(column.type) or pa.types.is_floating(column.type) or pa.types.is_null(column.type)):
            if name in USED:
                raise RouteError("csv.file", f"{file.name}: column '{name}' is not numeric (read as {column.type})")
            continue  # a column the route does not use may hold anything
        cols[name] = np.asarray(column.to_numpy(zero_copy_only=False), float)
    return cols


def _reason(exc: Exception) -> str:
    """pyarrow's reason without the file's content (its parse errors quote the offending line)."""
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    m = re.match(r"(CSV parse error: Expected \d+ columns, got \d+)", text)
    if m:
        return m.group(1)
    return text.split(":", 1)[0][:80]


def read_bytes(file: FilePath, limit: int, key: str) -> bytes:
    """An input file's bytes, at most ``limit`` (checked before and while reading)."""
    try:
        size = file.stat().st_size
        if size > limit:
            raise RouteError(key, f"{file.name}: {size} bytes, more than the limit of {limit}")
        with open(file, "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise RouteError(key, f"{file.name}: cannot read it ({exc.strerror})") from None
    if len(raw) > limit:
        raise RouteError(key, f"{file.name}: more than the limit of {limit} bytes")
    return raw


def _check(cols: dict[str, np.ndarray], name: str, file: FilePath) -> None:
    for key, values in cols.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise RouteError("csv.file", f"{file.name}: row {bad[0] + 2}: {key} is not a finite number")


def positions(cols: dict[str, np.ndarray], file: FilePath) -> tuple[np.ndarray, np.ndarray]:
    if {"x", "y"} <= cols.keys():
        return cols["x"], cols["y"]
    if {"lat", "lon"} <= cols.keys():
        from pyproj import Proj  # start-up time: pyproj loads only when used (python -X importtime)

        lat, lon = cols["lat"], cols["lon"]
        if len(lat) < MIN_POINTS:  # before the range check, which has no maximum of no points
            raise RouteError("csv.file", f"{file.name}: {len(lat)} points, at least {MIN_POINTS} needed")
        if np.abs(lat).max() > 90 or np.abs(lon).max() > 180:
            raise RouteError("csv.file", f"{file.name}: lat/lon out of range (degrees expected)")
        # a route may cross longitude 180: each longitude is taken nearest its predecessor (a step of -179.9 deg
        # is +0.1), so the projection's centre lies on the route, not half a world away
        lon = lon[0] + np.concatenate([[0.0], np.cumsum((np.diff(lon) + 180.0) % 360.0 - 180.0)])
        if np.ptp(lat) > 10 or np.ptp(lon) > 10:
            raise RouteError("csv.file", f"{file.name}: the points span {np.ptp(lat):.3g} deg of latitude and {np.ptp(lon):.3g} "
                             "deg of longitude, more than 10 deg: not one road route (the local projection does not hold)")
        lon0 = float((np.mean(lon) + 180.0) % 360.0 - 180.0)
        proj = Proj(proj="aeqd", lat_0=float(np.mean(lat)), lon_0=lon0, datum="WGS84")
        return proj(lon - np.mean(lon) + lon0, lat)
    raise RouteError("csv.file", f"{file.name}: needs columns x, y [m] or lat, lon [deg] (has {', '.join(cols)})")


def load(spec: CsvSpec, step: float, profile: ProfileSpec, base_dir: FilePath | str) -> Path:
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
        steps = np.diff(t)
        if np.abs(t).max() > MAX_TIME or t[-1] - t[0] > MAX_TIME:
            raise RouteError("csv.file", f"{file.name}: time reaches {np.abs(t).max():.3g} s, spans {t[-1] - t[0]:.3g} s: "
                             f"more than {MAX_TIME:g} s")
        short = np.flatnonzero(steps < MIN_TIME_STEP)
        if short.size:
            raise RouteError("csv.file", f"{file.name}: row {short[0] + 3}: {steps[short[0]]:.3g} s after the row before, "
                             f"less than {MIN_TIME_STEP:g} s (time in seconds expected)")
    u_pts = chord_length(x, y)
    if u_pts[-1] / step > MAX_STATIONS:
        raise RouteError("step", f"{u_pts[-1]:.0f} m at step {step} m is more than {MAX_STATIONS} stations")
    if "time" in cols and u_pts[-1] / (cols["time"][-1] - cols["time"][0]) > MAX_MEAN_SPEED:
        raise RouteError("csv.file", f"{file.name}: {u_pts[-1]:.4g} m in {cols['time'][-1] - cols['time'][0]:.4g} s is a mean "
                         f"speed above {MAX_MEAN_SPEED * 3.6:g} km/h: not a road vehicle's times (seconds expected)")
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
    slopes = {}
    for key, top in (("crossfall", MAX_CROSSFALL), ("grade", MAX_GRADE)):
        if key in cols:
            bad = np.flatnonzero(np.abs(cols[key]) > top)
            if bad.size:
                raise RouteError("csv.file", f"{file.name}: row {bad[0] + 2}: {key} {cols[key][bad[0]]:g} is beyond +-{top:g} "
                                 "(a signed fraction)")
            slopes[key] = np.interp(u, u_pts, cols[key])
    return Path(s=s, ds=ds, curvature=k, speed=speed, limit=limit, x=xs, y=ys, info={"points": len(x)}, **slopes)
