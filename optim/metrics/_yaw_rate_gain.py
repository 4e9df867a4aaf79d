"""Steady-state yaw-rate gain [1/s] at one speed (``models.handling.yaw_rate_gain``)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from models import handling

if TYPE_CHECKING:

    from models.vehicle import VehicleParams

UNIT = "1/s"
NEEDS_SPEED = True


def value(p: VehicleParams, speed: float | None = None) -> ca.SX:
    return handling.yaw_rate_gain(p, speed)
