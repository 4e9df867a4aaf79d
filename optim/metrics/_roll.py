"""The static roll model a roll metric reads."""
from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from models.roll import RollSetup
    from models.vehicle import Vehicle


def roll_of(vehicle: Vehicle | None) -> RollSetup:
    """The static roll model of the study's vehicle, which a roll metric (``NEEDS_ROLL``) is given; the
    metrics' rules (``optim.metrics.check``) refuse a roll metric on a vehicle without one."""
    roll = vehicle.roll_setup() if vehicle is not None else None
    if roll is None:
        raise ValueError("a roll metric needs the study's vehicle with the static roll model (vehicle.load_transfer: roll)")
    return roll
