"""The reduced sweep on saturating tyres: a vectorised fast Newton pass, the robust re-solve of what it misses.

A saturating tyre's steady state is Newton-solved in the graph (``models.nonlinear``). The study's own
graph takes the robust schedule (19 steps along a homotopy); the first pass here takes the ``fast`` one
(``models.nonlinear.solve_fast``: from the linear steady state with each axle's small-slip stiffness at
its loads, one Newton step on the tyres' series polynomials, then 2 Chebyshev steps on the formula,
fewer graded by the speed's lateral acceleration), under a third of the operations, compiled by
``optim.sweep._vector`` so that eight designs (four on AVX2) are solved at once. Each design-value is
checked at every speed: the residual of the equilibrium at the final state (max |r| relative to M g) at
most ``TOLERANCE`` and the existence margin (det J / det J_linear) positive, so the state is on the
branch that grows from the linear one. NaN fails both
checks. A design that fails anywhere is evaluated again whole by the study's robust graph (the fused
reducer's compiled function) and counted (``Reduction.resolved``); no unchecked fast state is used.
The reduction of the outputs is the fused one (``optim.sweep._fused``).

Where the fast pass converged, its states are the robust ones to the residual (1e-12 of the weight:
about 1e-13 rad): the sweep's answers are those of the robust graph (tested equal on a sweep: counts,
best designs and histograms exactly, values to 1e-10 relative).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from optim.sweep import _worker as worker
from optim.sweep._fused import REDUCED_OUTPUTS, FusedReducer
from optim.sweep._vector import BatchFunction

if TYPE_CHECKING:
    from optim.sweep._model import SweepModel

TOLERANCE = 1e-12  # max |r| / (M g) at the fast pass's final state for it to be used


def fast_reduced_function(model: SweepModel) -> ca.Function:
    """``(d, value) -> (y, ok)``: the fast schedule's outputs in the layout of ``fused.reduced_function``,
    and ok = 1 where every speed's steady state passed the checks (see module)."""
    f = ca.Function.deserialize(model.fast_function)
    d, value = ca.SX.sym("d", f.nnz_in(0)), ca.SX.sym("value")
    y = f(d, value)
    parts = []
    for name in REDUCED_OUTPUTS:
        s, rows, cols = model.layout[name]
        parts.append(y[s:s + rows * cols])
    ok = ca.SX(1)
    for k in range(len(model.speeds)):
        r = y[model.layout["residual"][0] + k]
        e = y[model.layout["existence_margin"][0] + k]
        ok = ca.logic_and(ok, ca.logic_and(r <= TOLERANCE, e > 0))  # NaN compares false: not ok
    return ca.Function("sweep_fast", [d, value], [ca.cse(ca.vertcat(*parts)), ok], ["d", "value"], ["y", "ok"])


class FastPass:
    """The fast schedule over blocks of designs; ``evaluate(D)`` -> (Y: n x n_values x ny, ok: n). ``function``:
    another ``(d, value) -> (y, ok)`` in the layout of ``fused.reduced_function`` (default ``fast_reduced_function``;
    ``optim.sweep._reduce.vector_pass``: linear tyres' own graph, ok everywhere)."""

    def __init__(self, model: SweepModel, vector: bool | None = None, function: ca.Function | None = None) -> None:
        self.batch = BatchFunction(function if function is not None else fast_reduced_function(model), vector=vector)
        self.values = [float(v) for v in model.values]
        self.ny = self.batch.nnz_out[0]

    def evaluate(self, D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = len(D)
        Y = np.empty((n, len(self.values), self.ny))
        ok = np.empty((n, len(self.values)))
        for v, value in enumerate(self.values):
            self.batch(D, value, out=[Y[:, v, :], ok[:, v:v + 1]])
        return Y, ok.min(axis=1) > 0


def fast_pass(model: SweepModel) -> FastPass | None:
    """The model's ``FastPass`` (saturating tyres, compiled route), or None."""
    if not model.fast_function or model.resolved_backend() != "c":
        return None
    key = (model.fast_function, tuple(model.values))
    return worker.state().passes.get(key, lambda: FastPass(model))  # compiled or loaded once per process


def reduce_block(fused: FusedReducer, fast: FastPass, D: np.ndarray, start: int) -> int:
    """Evaluate designs D by the fast pass, re-solve the designs it missed by the robust graph, and add
    all to ``fused`` (an ``optim.sweep._fused.FusedReducer``); returns how many designs were re-solved."""
    Y, ok = fast.evaluate(D)
    bad = np.flatnonzero(~ok)
    if bad.size:
        Y[bad] = fused.evaluate(D[bad])
    fused.add_outputs(Y, D, start)
    return int(bad.size)
