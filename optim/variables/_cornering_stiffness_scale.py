"""Scale [-] on every axle's cornering stiffness (1 = as given)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "-"
GEOMETRIC = False
NEEDS_AXLE = False
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    return 1.0


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None = None) -> None:
    cols["cornering_stiffness"] = cols["cornering_stiffness"] * value
