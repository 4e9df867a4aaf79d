"""Roll stiffness K_i of one axle [N m/rad] (its springs and anti-roll bar; ``models.roll``).

A change of the vehicle the study's roll model is built on, not a column of the NLP: it is a
``variants`` modification (each variant is evaluated, and optimised, on its own roll model) and is
refused as a ``design`` variable. Needs the static roll model.
"""
from dataclasses import replace

UNIT = "N m/rad"
GEOMETRIC = False
NEEDS_AXLE = True
POSITIVE = True
MIN_AXLES = 2
AXLE_PARAMETER = None
NEEDS_ROLL = True
VEHICLE_ONLY = True  # applied to the numeric vehicle (``apply_vehicle``), not to the NLP's columns


def baseline(vehicle, axle):
    return vehicle.axles[vehicle.index(axle)].roll_stiffness or 0.0


def apply(cols, value, vehicle, axle):
    """Nothing in the NLP's columns: see ``apply_vehicle``."""


def apply_vehicle(vehicle, value, axle):
    i = vehicle.index(axle)
    axles = list(vehicle.axles)
    axles[i] = replace(axles[i], roll_stiffness=float(value))
    return replace(vehicle, axles=tuple(axles))
