"""A route: stations along a path, each a steady state on its local curvature at its local speed.

The parameter is the curvature [1/m] at each speed: the steady state of ``models.route`` in
curvature form (yaw rate V kappa), defined also at walking pace and on straights. The stations
come from the study's ``route`` block (``STATIONS``), not from ``maneuver.speeds_kmh``; for linear
tyres a whole route is replaced, exactly, by its equivalent stations
(``models.route.equivalent_stations``), so every stage sees a handful of speeds.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from models._types import Expr, Scalar
from models.single_track import curvature_steady_state

if TYPE_CHECKING:
    from models.vehicle import VehicleParams

PARAMETER = "curvature"
UNIT = "1/m"
FIELD = "curvature"
STUDY_KEY = "route"  # the study's route block gives the stations
STUDY_SCALE = 1.0
COMPARISON = "the same route (each station's curvature at its speed)"
STATIONS = True


def steady_state(p: VehicleParams, speed: Scalar, curvature: Scalar) -> tuple[Scalar, Expr, Expr]:
    delta, beta, _ = curvature_steady_state(p, curvature, speed)
    return delta, beta, speed * curvature


def describe(value: Scalar | Sequence[Scalar]) -> str:
    values = value if isinstance(value, (tuple, list)) else (value,)
    if len(values) > 8:  # every distinct station of the routes (exact kinematics): their range
        return (f"route; {len(values)} stations' curvature from {min(map(float, values)):.4g} "
                f"to {max(map(float, values)):.4g} 1/m")
    return "route; equivalent stations' curvature " + ", ".join(f"{float(v):.4g}" for v in values) + " 1/m"
