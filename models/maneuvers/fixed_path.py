"""Fixed path radius at each speed: the steering input is solved so that omega = V/R.

The fair comparison of designs: each one drives the same circle."""
from models.single_track import steady_state_path

PARAMETER = "radius"  # m


def steady_state(p, speed, radius):
    return steady_state_path(p, speed, radius)
