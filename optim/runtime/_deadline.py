"""Time limits of the long stages (``sweep.timeout_s``, ``sensitivity.timeout_s``, ``bound.timeout_s``).

A stage checks its ``Deadline`` between units of work (a chunk of designs, a block of Sobol
samples) and starts no new unit once it has passed; what is done stands, and the stage's section
says how far it got (``Stopped``). The clock is a parameter so that tests can move time on
without waiting.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from optim.results import Section


def now() -> float:
    """The stages' clock (``time.monotonic``): looked up at each use, so a test may replace it."""
    return time.monotonic()


class Deadline:
    """``timeout_s`` seconds from now on ``clock`` (default ``now``; None: no limit)."""

    def __init__(self, timeout_s: float | None, clock: Callable[[], float] | None = None) -> None:
        clock = clock or now
        self.timeout_s, self.clock = timeout_s, clock
        self.end = clock() + timeout_s if timeout_s is not None else None

    def passed(self) -> bool:
        return self.end is not None and self.clock() >= self.end

    def remaining(self) -> float | None:
        """Seconds left (at least 0), or None without a limit."""
        return None if self.end is None else max(0.0, self.end - self.clock())


@dataclass(frozen=True)
class Stopped(Section):
    """A stage that stopped at its time limit: ``done`` of ``total`` ``unit`` (rows, points, samples, ...)."""

    timeout_s: float  # the limit that was reached [s]
    done: int
    total: int
    unit: str

    def sentence(self, got: str, then: str = "") -> str:
        """The report's line: the stage stopped at its limit and how far it got (``got``: "the section covers")."""
        share = f" ({100.0 * self.done / self.total:.3g} %)" if self.total else ""
        return (f"**Stopped at its time limit** (`timeout_s: {self.timeout_s:g}`): {got} {self.done} of "
                f"{self.total} {self.unit}{share}.{' ' + then if then else ''}")
