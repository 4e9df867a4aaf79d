"""Fixed steering input (the seed's step-steer comparison), steady state."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

from models._types import Expr, Scalar
from models.single_track import steady_state_step

if TYPE_CHECKING:
    from models.vehicle import VehicleParams

PARAMETER = "steer_input"
UNIT = "rad"
FIELD = "steer"
STUDY_KEY = "steer_deg"
STUDY_SCALE = math.pi / 180
STATIONS = False
COMPARISON = "the same steering input"


def steady_state(p: VehicleParams, speed: Scalar, delta: Scalar) -> tuple[Scalar, Expr, Expr]:
    beta, yaw_rate = steady_state_step(p, speed, delta)
    return delta, beta, yaw_rate


def describe(value: Scalar) -> str:
    return f"steering input {math.degrees(float(value)):g} deg"
