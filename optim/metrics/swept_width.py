"""Swept width [m] of the 90 deg low-speed turn whose front outer body corner follows a 12.5 m radius
(``models.turning.swept_path``, the performance-based standards' low-speed swept path). Needs the
vehicle's body and a lock (``GEOMETRY``)."""
from models import turning

UNIT = "m"
NEEDS_SPEED = False
GEOMETRY = True


def value(p, speed=None, geometry=None):
    return turning.swept_path(p, geometry)["swept_width"]
