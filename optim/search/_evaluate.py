"""One design -> what a trial records: objective, constraint violations, or why it has no answer.

Everything comes from the study's problem graph (``optim.problem``): its
``check_function`` ``d -> (objective, constraint values g, stability margin at
each speed)``, its relative ``violations`` (optuna's convention, <= 0 within
the bound) and its one feasibility test ``Problem.feasible``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from optim.problem import FEASIBILITY_TOL

if TYPE_CHECKING:
    from optim.problem import Problem

__all__ = ["FEASIBILITY_TOL", "Evaluator", "TrialValue"]


@dataclass
class TrialValue:
    value: float  # objective [N m] (nan when there is no answer)
    violations: list  # optuna constraint values, <= 0 within the bounds
    reason: str | None = None  # why the design has no answer (no steady state, non-finite)
    feasible: bool = False  # Problem.feasible


class Evaluator:
    """Evaluates designs of one problem; ``map`` over many at once (casadi Function.map)."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.function = problem.check_function()
        self.labels = problem.g_labels
        self.speeds = np.asarray(problem.maneuver.speeds, float)

    def violations(self, g: np.ndarray) -> np.ndarray:
        """Columns of g (n_constraints x N) -> violations (same shape), <= 0 within the bounds."""
        return self.problem.violations(g)

    def __call__(self, x: list[float]) -> TrialValue:
        f, g, margin = (np.array(v, float).ravel() for v in self.function(np.asarray(x, float)))
        reason = self.reason(float(f[0]), g, margin)
        v = self.violations(g[:, None]).ravel()
        feasible = reason is None and bool(self.problem.feasible(g, margin))
        return TrialValue(float(f[0]) if reason is None else float("nan"), v.tolist(), reason, feasible)

    def reason(self, f: float, g: np.ndarray, margin: np.ndarray) -> str | None:
        bad = np.nonzero(~(margin > 0))[0]
        if bad.size:
            kmh = ", ".join(f"{v * 3.6:g}" for v in self.speeds[bad])
            return f"no steady state at {kmh} km/h (stability margin <= 0: at or above the critical speed)"
        if not (np.isfinite(f) and np.all(np.isfinite(g))):
            return "non-finite objective or constraint values"
        return None

    def map(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Designs as rows of X (N x n_vars) -> (objective, max violation, has steady state, feasible), each length N."""
        n = X.shape[0]
        f, g, margin = (np.array(v, float) for v in self.function.map(n)(X.T))
        f = f.ravel()
        viol = self.violations(g).max(axis=0) if g.size else np.zeros(n)
        steady = np.all(margin > 0, axis=0) & np.isfinite(f)
        return f, viol, steady, steady & self.problem.feasible(g, margin)
