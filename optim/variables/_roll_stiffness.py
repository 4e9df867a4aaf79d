"""Roll stiffness K_i of one axle [N m/rad] (its springs and anti-roll bar; ``models.roll``).

A design column of the roll model (``VehicleParams.roll_stiffness``): the NLP's load transfer,
rollover margin and ``srt`` metric follow it with exact derivatives. A ``variants`` modification
too. Needs the static roll model; ``roll_stiffness_total`` bounds the sum (docs/roll.md).
"""
from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import casadi as ca

from models.roll import upright_stiffness
from optim.variables._axle import axle_index
from optim.variables._roll_stiffness_front_share import groups

if TYPE_CHECKING:

    from models.vehicle import Vehicle
    from optim.schema import VariableSpec

UNIT = "N m/rad"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None
NEEDS_ROLL = True
NUMERIC_VEHICLE = True  # the numeric vehicle takes it by ``apply_vehicle`` (the NLP's column by ``apply``)


def baseline(vehicle: Vehicle, axle: str | None) -> float:
    return vehicle.axles[axle_index(vehicle, axle)].roll_stiffness or 0.0


def apply(cols: dict[str, ca.SX], value: ca.SX, vehicle: Vehicle, axle: str | None) -> None:
    cols["roll_stiffness"][axle_index(vehicle, axle)] = value


def apply_vehicle(vehicle: Vehicle, value: float, axle: str | None) -> Vehicle:
    i = axle_index(vehicle, axle)
    axles = list(vehicle.axles)
    axles[i] = replace(axles[i], roll_stiffness=float(value))
    return replace(vehicle, axles=tuple(axles))


def design_problems(variables: list[VariableSpec], vehicle: Vehicle) -> list[tuple[int, str]]:
    """What the roll-stiffness variables' bounds allow that the roll model cannot take: [(variable index,
    message)]. A front share stays inside (0, 1), with axles on both sides of the CG; the least total
    roll stiffness the bounds allow must hold the sprung mass upright (more than m_s g h')."""

    roll = vehicle.roll_setup() if vehicle is not None else None
    if roll is None:
        return []
    out = []
    least = {i: k for i, k in enumerate(roll.roll_stiffness)}
    for j, var in enumerate(variables):
        lo, hi = var.bounds
        if var.name == "roll_stiffness_front_share":
            if not all(groups(vehicle)):
                out.append((j, "a front share needs axles both ahead of and behind the CG"))
            elif not 0 < lo <= hi < 1:
                out.append((j, f"a front share lies strictly inside (0, 1) (got [{lo:g}, {hi:g}])"))
        elif var.name == "roll_stiffness" and var.axle in vehicle.axle_names and lo > 0:
            least[vehicle.index(var.axle)] = lo
    need = upright_stiffness([a.load for a in vehicle.axles], vehicle.mass, roll)
    rolls = [j for j, var in enumerate(variables) if var.name == "roll_stiffness"]
    if rolls and not out and not sum(least.values()) > need:
        out.append((rolls[0], f"the lower bounds allow a total roll stiffness of {sum(least.values()):.4g} N m/rad, which cannot "
                              f"hold the sprung mass upright (needs more than m_s g h' = {need:.4g} N m/rad)"))
    return out
