"""Fixed steering input (the seed's step-steer comparison), steady state."""
from models.single_track import steady_state_step

PARAMETER = "steer"  # rad


def steady_state(p, speed, delta):
    beta, yaw_rate = steady_state_step(p, speed, delta)
    return delta, beta, yaw_rate
