"""Understeer gradient K [rad s^2/m] (``models.handling.understeer_gradient``): > 0 understeers."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from models import handling

if TYPE_CHECKING:

    from models.vehicle import VehicleParams

UNIT = "rad s^2/m"
NEEDS_SPEED = False


def value(p: VehicleParams, speed: float | None = None) -> ca.SX | ca.DM:
    return handling.understeer_gradient(p)
