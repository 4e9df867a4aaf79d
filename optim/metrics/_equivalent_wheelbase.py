"""Equivalent wheelbase L_eq [m] of the N-axle vehicle (``models.handling.equivalent_wheelbase``)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from models import handling

if TYPE_CHECKING:

    from models.vehicle import VehicleParams

UNIT = "m"
NEEDS_SPEED = False


def value(p: VehicleParams, speed: float | None = None) -> ca.SX:
    return handling.equivalent_wheelbase(p)
