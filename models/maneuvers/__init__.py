"""Steady-state maneuver kinds. Each module defines ``steady_state(p, speed, value)``
returning ``(delta, beta, yaw_rate)`` for one speed; ``value`` is the kind's
parameter (steering input [rad] for ``step_steer``, radius [m] for ``fixed_path``).
Adding a kind means adding a module here and an entry in ``KINDS``."""
from models.maneuvers import fixed_path, step_steer

KINDS = {"step_steer": step_steer, "fixed_path": fixed_path}
