"""Fixed path radius at each speed: the steering input is solved so that omega = V/R.

The fair comparison of designs: each one drives the same circle."""
from __future__ import annotations

from typing import TYPE_CHECKING

from models._types import Expr, Scalar
from models.single_track import steady_state_path

if TYPE_CHECKING:
    from models.vehicle import VehicleParams

PARAMETER = "radius"
UNIT = "m"
FIELD = "radius"
STUDY_KEY = "radius"
STUDY_SCALE = 1.0
STATIONS = False
COMPARISON = "the same circle at each speed"


def steady_state(p: VehicleParams, speed: Scalar, radius: Scalar) -> tuple[Scalar, Expr, Expr]:
    return steady_state_path(p, speed, radius)


def describe(value: Scalar) -> str:
    return f"path radius {float(value):g} m"
