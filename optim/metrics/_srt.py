"""Static rollover threshold [g] (``models.roll``): the lateral acceleration at which the last inner
wheel lifts, or the roll diverges. Needs the static roll model (``vehicle.load_transfer: roll``).

In an optimisation it is the staged formula with every lift order written out
(``models.roll.srt_expression``), a casadi expression of the designed axle loads, the mass and the
axles' roll stiffness (``roll_stiffness`` design variables)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca

from models.roll import srt_expression
from models.vehicle import GRAVITY
from optim.metrics._roll import roll_of

if TYPE_CHECKING:
    from models.vehicle import Vehicle, VehicleParams

UNIT = "g"
NEEDS_SPEED = False
NEEDS_ROLL = True  # only on a vehicle with the static roll model


def value(p: VehicleParams, speed: float | None = None, vehicle: Vehicle | None = None) -> ca.SX:
    roll = roll_of(vehicle)
    return srt_expression(p.load, p.mass, roll, getattr(p, "roll_stiffness", None)) / GRAVITY
