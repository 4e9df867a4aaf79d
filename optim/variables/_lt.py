"""Lt [m]: spread of the last two axles (the rear tandem), Lt = 2 Delta.

Both axles move symmetrically about the tandem's centre, which stays put:
x = c_t +/- Lt/2.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

if TYPE_CHECKING:

    from models.vehicle import Vehicle

UNIT = "m"
GEOMETRIC = True
NEEDS_AXLE = False
POSITIVE = True
MIN_AXLES = 3
AXLE_PARAMETER: str | None = None


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    return vehicle.axles[-2].x - vehicle.axles[-1].x


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None = None) -> None:
    centre = (cols["x"][-2] + cols["x"][-1]) / 2
    n = len(vehicle.axles)
    cols["x"][n - 2] = centre + value / 2
    cols["x"][n - 1] = centre - value / 2
