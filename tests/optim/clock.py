"""A clock for time-limit tests: the limits are hit by state, not by sleeping (the suite also runs on a loaded machine)."""


class Ticking:
    """A monotonic clock one second further at each reading: a limit of 1.5 s lets two readings pass."""

    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        self.t += 1.0
        return self.t
