"""One design -> what a trial records: objective, constraint violations, or why it has no answer.

Built from ``optim.problem.build_problem`` (no second physics): one casadi
Function ``d -> (objective, handling constraints g, stability margin at each speed)``.

Constraint violations follow optuna's convention (<= 0 feasible):
``v_j = max(lower_j - g_j, g_j - upper_j) / max(|bound|)`` for each element
of each non-epigraph constraint of ``problem.constraints`` (handling limits,
stability floor, steer authority, axle loads).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

FEASIBLE_TOL = 1e-7  # relative violation still counted feasible (IPOPT holds constraints to ~1e-9)


@dataclass
class TrialValue:
    value: float  # objective [N m] (nan when there is no answer)
    violations: list  # optuna constraint values, <= 0 feasible
    reason: str | None = None  # why the design has no answer (no steady state, non-finite)

    @property
    def feasible(self) -> bool:
        return self.reason is None and all(v <= FEASIBLE_TOL for v in self.violations)


class Evaluator:
    """Evaluates designs of one problem; ``map`` over many at once (casadi Function.map)."""

    def __init__(self, problem):
        cons = [c for c in problem.constraints if c.kind != "epigraph"]
        g = ca.vertcat(*[c.expr for c in cons]) if cons else ca.SX(0, 1)
        margin = problem.outputs["stability_margin"]
        self.function = ca.Function("trial", [problem.d], [problem.objective_expr, g, ca.vec(margin)])
        self.labels = [f"{c.label}[{j}]" if c.expr.numel() > 1 else c.label for c in cons for j in range(c.expr.numel())]
        self.lower = np.concatenate([np.full(c.expr.numel(), c.lower, float) for c in cons]) if cons else np.zeros(0)
        self.upper = np.concatenate([np.full(c.expr.numel(), c.upper, float) for c in cons]) if cons else np.zeros(0)
        bounds = np.where(np.isfinite(self.lower), np.abs(self.lower), 0.0)
        bounds = np.maximum(bounds, np.where(np.isfinite(self.upper), np.abs(self.upper), 0.0))
        self.scale = np.where(bounds > 0, bounds, 1.0)
        self.speeds = np.asarray(problem.maneuver.speeds, float)

    def violations(self, g: np.ndarray) -> np.ndarray:
        """Columns of g (n_constraints x N) -> violations (same shape), <= 0 feasible."""
        with np.errstate(invalid="ignore"):
            lo = np.where(np.isfinite(self.lower), self.lower, -np.inf)[:, None] - g
            hi = g - np.where(np.isfinite(self.upper), self.upper, np.inf)[:, None]
            return np.fmax(lo, hi) / self.scale[:, None]

    def __call__(self, x) -> TrialValue:
        f, g, margin = (np.array(v, float).ravel() for v in self.function(np.asarray(x, float)))
        reason = self.reason(float(f[0]), g, margin)
        v = self.violations(g[:, None]).ravel()
        return TrialValue(float(f[0]) if reason is None else float("nan"), v.tolist(), reason)

    def reason(self, f, g, margin) -> str | None:
        bad = np.nonzero(~(margin > 0))[0]
        if bad.size:
            kmh = ", ".join(f"{v * 3.6:g}" for v in self.speeds[bad])
            return f"no steady state at {kmh} km/h (stability margin <= 0: at or above the critical speed)"
        if not (np.isfinite(f) and np.all(np.isfinite(g))):
            return "non-finite objective or constraint values"
        return None

    def map(self, X: np.ndarray):
        """Designs as rows of X (N x n_vars) -> (objective, max violation, has steady state), each length N."""
        n = X.shape[0]
        f, g, margin = (np.array(v, float) for v in self.function.map(n)(X.T))
        f = f.ravel()
        viol = self.violations(g).max(axis=0) if g.size else np.zeros(n)
        steady = np.all(margin > 0, axis=0) & np.isfinite(f)
        return f, viol, steady
