"""Cornering stiffness C_i of one axle [N/rad]."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from optim.variables._axle import axle_index

if TYPE_CHECKING:

    from models.vehicle import Vehicle

UNIT = "N/rad"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER: str | None = "cornering_stiffness"


def baseline(vehicle: Vehicle, axle: str | None) -> float:
    return vehicle.axles[axle_index(vehicle, axle)].cornering_stiffness


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None) -> None:
    cols["cornering_stiffness"][axle_index(vehicle, axle)] = value
