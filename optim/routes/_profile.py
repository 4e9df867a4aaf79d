"""Speed profile of a route without measured speeds, as lap-time simulators build it.

1. the road's limit at each station (OSM ``maxspeed``, a per-class default, or
   the segment's speed);
2. capped by a lateral-acceleration comfort limit: V <= sqrt(a_lat / |kappa|);
3. a forward pass limits acceleration (v^2 grows by at most 2 a_acc ds) and a
   backward pass braking (2 a_brake ds), from standstill at the stops.

Each pass is a running minimum: v_f(s_k)^2 = min_j<=k (cap_j^2 + 2 a (s_k - s_j)),
which ``numpy.minimum.accumulate`` gives for all stations at once.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterable

    from numpy.typing import ArrayLike


def _forward(cap2: np.ndarray, s: np.ndarray, accel: float) -> np.ndarray:
    return np.minimum.accumulate(cap2 - 2.0 * accel * s) + 2.0 * accel * s


def speed_profile(s: ArrayLike, curvature: ArrayLike, limit: ArrayLike, lateral_acceleration: float, acceleration: float,
                  braking: float, stops: Iterable[int] = ()) -> tuple[np.ndarray, np.ndarray]:
    """(speed [m/s], longitudinal acceleration [m/s^2]) at stations s [m].

    ``limit`` [m/s] per station; ``stops``: station indices where the vehicle
    stands still (e.g. the start, the end, junctions).
    """
    s = np.asarray(s, float)
    cap = np.minimum(np.asarray(limit, float), np.sqrt(lateral_acceleration / np.maximum(np.abs(curvature), 1e-12)))
    cap2 = cap**2
    cap2[list(stops)] = 0.0
    v2 = np.minimum(_forward(cap2, s, acceleration), _forward(cap2[::-1], s[-1] - s[::-1], braking)[::-1])
    v2 = np.maximum(v2, 0.0)
    return np.sqrt(v2), station_acceleration(s, v2)


def station_acceleration(s: np.ndarray, v2: np.ndarray) -> np.ndarray:
    """dV/dt = d(V^2/2)/ds at the stations (central differences, one-sided at the ends)."""
    if len(s) < 2:
        return np.zeros(len(s))
    return 0.5 * np.gradient(v2, s)
