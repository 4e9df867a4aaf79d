"""The axles' total roll stiffness sum K_i [N m/rad] (``models.roll``): with ``min`` = ``max`` it holds
the total while ``roll_stiffness`` variables move it between axles (anti-roll bars trading stiffness).
Needs the static roll model."""
import casadi as ca

from models.roll import stiffness_of

UNIT = "N m/rad"
NEEDS_SPEED = False
NEEDS_ROLL = True  # only on a vehicle with the static roll model


def value(p, speed=None, vehicle=None):
    return ca.sum1(stiffness_of(vehicle.roll_setup(), p.roll_stiffness))
