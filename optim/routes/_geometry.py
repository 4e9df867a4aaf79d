"""Curvature of a path given as positions, robust to noise and to closely spaced points.

Method (``curvature_stations``):

1. parametrise the points by cumulative chord length and fit a cubic
   smoothing spline to x(s) and y(s) (``scipy.interpolate.make_smoothing_spline``,
   its smoothing chosen by generalised cross-validation), which removes the
   position noise without a noise level from the user;
2. resample the smoothed curve at uniform steps of its own arc length;
3. take the heading theta(s) = atan2(y', x') (unwrapped) and its derivative
   kappa = d theta / ds with a Savitzky-Golay filter (local quadratic over a
   ``window`` [m]): a circle has a linear heading and a clothoid a quadratic
   one, so both are reproduced without bias away from the ends, while the
   second differences of noisy positions never enter.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import make_smoothing_spline

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

OVERSAMPLE = 20  # quadrature points per input point for the smoothed curve's arc length


def chord_length(x: ArrayLike, y: ArrayLike) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])


def curvature_stations(x: ArrayLike, y: ArrayLike, step: float,
                       window: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stations along the smoothed path of points (x, y) [m].

    Returns (s, ds, curvature, xs, ys, u): station midpoints s [m] along the
    smoothed curve, steps ds [m], signed curvature [1/m] (positive to the
    left), the stations' positions and their chord-length parameter u (to map
    per-point data such as speed or time onto the stations).
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    u_pts = chord_length(x, y)
    fx, fy = make_smoothing_spline(u_pts, x), make_smoothing_spline(u_pts, y)
    dfx, dfy = fx.derivative(), fy.derivative()
    uu = np.linspace(0.0, u_pts[-1], OVERSAMPLE * len(u_pts))
    speed = np.hypot(dfx(uu), dfy(uu))
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(uu))])
    n = max(1, int(np.ceil(arc[-1] / step)))
    h = arc[-1] / n
    s = (np.arange(n) + 0.5) * h
    u = np.interp(s, arc, uu)
    heading = np.unwrap(np.arctan2(dfy(u), dfx(u)))
    w = min(int(round(window / h)) | 1, n if n % 2 else n - 1)
    if w >= 3:
        # start-up time: scipy.signal (and the scipy.stats it imports) costs 0.63 s of CPU to import after
        # scipy.interpolate (python -X importtime), paid by every process that imports the routes otherwise
        from scipy.signal import savgol_filter

        kappa = savgol_filter(heading, w, 2, deriv=1, delta=h, mode="interp")
    elif n >= 2:
        kappa = np.gradient(heading, h)
    else:
        kappa = np.zeros(1)
    return s, np.full(n, h), kappa, fx(u), fy(u), u
