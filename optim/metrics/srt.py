"""Static rollover threshold [g] (``models.roll``): the lateral acceleration at which the last inner
wheel lifts, or the roll diverges. Needs the static roll model (``vehicle.load_transfer: roll``).

In an optimisation it is the staged formula with the lift order of the study's vehicle, so its
derivatives are exact while a design keeps that order; the reported ``rollover`` of each design is
the staged solution itself."""
from models.roll import rollover, srt_expression
from models.vehicle import GRAVITY

UNIT = "g"
NEEDS_SPEED = False
NEEDS_ROLL = True  # only on a vehicle with the static roll model


def value(p, speed=None, vehicle=None):
    roll = vehicle.roll_setup()
    order = rollover([a.load for a in vehicle.axles], vehicle.mass, roll).lift_order
    return srt_expression(p.load, p.mass, roll, order) / GRAVITY
