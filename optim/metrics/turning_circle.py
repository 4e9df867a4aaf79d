"""Wall-to-wall turning-circle radius [m] at full lock, walking pace (``models.turning.turning_circle``).

The outer radius of the circle the body sweeps: Directive 96/53/EC asks at most 12.5 m
(``max: 12.5`` in a study's constraints). Needs the vehicle's body and a lock (``GEOMETRY``).
"""
from models import turning

UNIT = "m"
NEEDS_SPEED = False
GEOMETRY = True


def value(p, speed=None, geometry=None):
    return turning.turning_circle(p, geometry)["wall_to_wall_radius"]
