"""Dense grid of the objective over the bounds, for one- and two-variable studies.

Evaluated in one call of the vectorised trial function (casadi Function.map);
grid points that break a constraint or have no steady state are excluded
from its best point.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from optim.search._evaluate import Evaluator
from optim.search._multistart import spread
from optim.search._sections import DenseGrid, DenseSample, SampledBest
from optim.variables import KINDS

if TYPE_CHECKING:
    from optim.problem import Problem

DEFAULT_POINTS = {1: 2001, 2: 201}  # per variable


def _best(labels: list[str], X: np.ndarray, f: np.ndarray, feasible: np.ndarray) -> SampledBest | None:
    """The best feasible point (None: none is feasible)."""
    if not feasible.any():
        return None
    i = int(np.argmin(np.where(feasible, f, np.inf)))
    return SampledBest(dict(zip(labels, map(float, X[i]))), float(f[i]))


def dense_grid(problem: Problem, points: int | None = None, evaluator: Evaluator | None = None) -> DenseGrid | None:
    """None for three or more variables; else axes, values, feasibility and the best feasible point."""
    k = len(problem.variables)
    if k not in DEFAULT_POINTS:
        return None
    n = points or DEFAULT_POINTS[k]
    axes = [np.linspace(lo, hi, n) for lo, hi in zip(problem.lower, problem.upper)]
    mesh = np.meshgrid(*axes, indexing="ij")
    X = np.column_stack([m.ravel() for m in mesh])
    f, _, steady, feasible = (evaluator or Evaluator(problem)).map(X)
    labels = [v.label for v in problem.variables]
    return DenseGrid(variables=labels, units=[KINDS[v.kind].UNIT for v in problem.variables], points_per_variable=n,
                     axes=[a.tolist() for a in axes], step=[float(a[1] - a[0]) for a in axes],
                     objective=np.where(steady, f, np.nan).reshape(mesh[0].shape).tolist(),
                     feasible=feasible.reshape(mesh[0].shape).tolist(), n_feasible=int(feasible.sum()),
                     best=_best(labels, X, f, feasible))


SAMPLE_POINTS = 2**14


def dense_sample(problem: Problem, points: int = SAMPLE_POINTS, seed: int | None = None, evaluator: Evaluator | None = None) -> DenseSample:
    """Scrambled Sobol sample of the box (for three or more variables, where a grid is too big):
    how many points, how many feasible, and the best feasible one."""

    X = spread(problem.lower, problem.upper, points, "sobol", seed)
    f, _, steady, feasible = (evaluator or Evaluator(problem)).map(X)
    labels = [v.label for v in problem.variables]
    return DenseSample(variables=labels, points=int(points), n_feasible=int(feasible.sum()), best=_best(labels, X, f, feasible))
