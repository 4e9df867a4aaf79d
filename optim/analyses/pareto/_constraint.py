"""Many constraint values given to optuna as one, with the same meaning to its samplers.

optuna reads a trial's constraints in two ways only: the trial is feasible when every value is at most
zero, and an infeasible trial's violation is ``sum(v for v in values if v > 0)`` (NSGA-II's constrained
domination and its penalty, TPE's infeasible score). One value that is that sum when some value is
positive, and the largest value (at most zero) otherwise, gives both the same answer, float for float.
Setting one system attribute per trial instead of one per constraint row (38 for the main study, each
a copy of the trial in optuna's in-memory storage, and a scan of them on every read) took about 40 % of
the Pareto stage's CPU.
"""
from __future__ import annotations

from collections.abc import Iterable


def one_value(values: Iterable[float]) -> float:
    """optuna's constraint value equivalent to ``values`` (each <= 0 feasible); ``values`` not empty."""
    values = [float(v) for v in values]
    positive = [v for v in values if v > 0]
    return sum(positive) if positive else max(values)
