"""Front share of the roll stiffness [-] (``models.roll``): the share of the axles' total roll
stiffness that the axles ahead of the CG carry (the roll stiffness distribution).

The total stays as it is and each group keeps its own axles' ratios, so one number moves roll
stiffness between the steered axles and the rear group, as anti-roll bars do: a tandem's axles,
a steered pair's, move together. Bounds lie strictly inside (0, 1). Needs the static roll model
and axles on both sides of the CG.
"""
from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import casadi as ca

from optim.variables._groups import rear_group

if TYPE_CHECKING:
    from models.vehicle import Vehicle

UNIT = "-"
GEOMETRIC = False
NEEDS_AXLE = False
POSITIVE = True
UPPER_LIMIT = 1.0  # a share: below 1 (the rear group keeps some roll stiffness)
MIN_AXLES = 2
AXLE_PARAMETER: str | None = None
NEEDS_ROLL = True
NUMERIC_VEHICLE = True  # the numeric vehicle takes it by ``apply_vehicle`` (the NLP's column by ``apply``)


def groups(vehicle: Vehicle) -> tuple[list[int], list[int]]:
    """(front, rear) axle indices: ahead of the CG and behind it (``rear_group``)."""
    rear = rear_group(vehicle)
    return [i for i in range(vehicle.n_axles) if i not in rear], rear


def baseline(vehicle: Vehicle, axle: str | None = None) -> float:
    roll = vehicle.roll_setup()
    if roll is None:
        return 0.0
    front, _ = groups(vehicle)
    return sum(roll.roll_stiffness[i] for i in front) / sum(roll.roll_stiffness)


def _shared(K: ca.SX, value: ca.SX | float, front: list[int], rear: list[int]) -> ca.SX:
    """K with ``value`` of its total on ``front`` and the rest on ``rear``, each group's ratios kept."""
    total = sum(K[i] for i in range(len(front) + len(rear)))
    k_front, k_rear = sum(K[i] for i in front), sum(K[i] for i in rear)
    return [value * total * K[i] / k_front if i in front else (1 - value) * total * K[i] / k_rear
            for i in range(len(front) + len(rear))]


def apply(cols: dict[str, ca.SX], value: ca.SX | float, vehicle: Vehicle, axle: str | None = None) -> None:
    K = cols["roll_stiffness"]
    cols["roll_stiffness"] = ca.vertcat(*_shared([K[i] for i in range(K.shape[0])], value, *groups(vehicle)))


def apply_vehicle(vehicle: Vehicle, value: float, axle: str | None = None) -> Vehicle:

    K = _shared([a.roll_stiffness for a in vehicle.axles], float(value), *groups(vehicle))
    return replace(vehicle, axles=tuple(replace(a, roll_stiffness=float(k)) for a, k in zip(vehicle.axles, K)))
