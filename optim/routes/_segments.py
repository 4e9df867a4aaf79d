"""Route source: constant-curvature segments in the study, each driven at its own steady speed."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from models.route import stations_from_segments
from optim.routes._path import Path, RouteError
from optim.routes._spec import MAX_STATIONS

if TYPE_CHECKING:
    from pathlib import Path as FilePath

    from optim.routes._spec import ProfileSpec, SegmentSpec


def load(segments: list[SegmentSpec], step: float, profile: ProfileSpec, base_dir: FilePath | str) -> Path:
    for i, seg in enumerate(segments):
        if seg.speed_kmh is None:
            raise RouteError(f"segments.{i}.speed_kmh", "a segment needs its speed (segments are driven at steady speed)")
    lengths = [seg.length for seg in segments]
    if sum(lengths) / step > MAX_STATIONS:
        raise RouteError("step", f"{sum(lengths):.0f} m at step {step} m is more than {MAX_STATIONS} stations")
    # a segment has a radius unless straight (SegmentSpec); every speed is given (checked above)
    curv = [0.0 if seg.radius is None else 1.0 / seg.radius for seg in segments]
    speeds = [seg.speed_kmh / 3.6 for seg in segments if seg.speed_kmh is not None]
    s, ds, k, v = stations_from_segments(lengths, curv, speeds, step)
    ends = np.searchsorted(s, np.cumsum(lengths)) - 1  # last station of each segment
    stops = tuple(int(ends[i]) for i, seg in enumerate(segments) if seg.stop)
    # steady speed on each segment: no longitudinal work from the jumps between them
    # a plan view for the map: the heading integrates the curvature
    heading = np.cumsum(k * ds) - 0.5 * k * ds
    x, y = np.cumsum(np.cos(heading) * ds), np.cumsum(np.sin(heading) * ds)
    which = np.minimum(np.searchsorted(np.cumsum(lengths), s), len(lengths) - 1)  # each station's segment
    cross = np.array([seg.crossfall for seg in segments])[which]
    grade = np.array([seg.grade for seg in segments])[which]
    return Path(s=s, ds=ds, curvature=k, speed=v, limit=v, stops=stops, x=x, y=y,
                info={"acceleration": np.zeros_like(s), "segments": len(lengths)}, crossfall=cross, grade=grade)
