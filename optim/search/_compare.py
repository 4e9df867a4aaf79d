"""The reported optimum of the search and how every other result compares with it.

The reported optimum is the best feasible IPOPT result of the core's run from the baseline, the
multistart and the polish (the core's, unless another run beats it by more than ``AGREE``). Local
results agree when within ``AGREE`` relative of it; sampled points (optuna trials, grid or sample
points) cannot reach it exactly and disagree only when one is better than it by more than ``AGREE``
(then IPOPT missed a better design), or, for the grid, when its best point lies more than one grid
step from the optimum's design.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from optim.core._optimize import optimum_section, solve_local
from optim.search._sections import Agreement, Best, Candidate, DenseGrid, DenseSample, IpoptRun, Trial

if TYPE_CHECKING:
    from optim.problem import Problem
    from optim.results import Optimum

AGREE = 1e-6  # relative
BASELINE_RUN = "IPOPT from the baseline"


class LocalResult(Protocol):
    """What the comparison reads of an IPOPT run (an ``IpoptRun``, or the core's ``CoreRun``)."""

    @property
    def x(self) -> Sequence[float]: ...
    @property
    def fun(self) -> float: ...
    @property
    def status(self) -> str: ...
    @property
    def success(self) -> bool: ...
    @property
    def feasible(self) -> bool: ...


@dataclass(frozen=True)
class CoreRun:
    """The core's IPOPT run from the baseline, as the comparison reads it."""

    x: list[float]
    fun: float
    status: str
    success: bool
    feasible: bool


def _design(labels: list[str], x: Iterable[float]) -> dict[str, float]:
    return {k: float(v) for k, v in zip(labels, x)}


def _usable(r: LocalResult) -> bool:
    return bool(r.success and r.feasible and np.isfinite(r.fun))


def reported(runs: list[tuple[str, LocalResult]]) -> tuple[str, LocalResult]:
    """The reported optimum among named IPOPT runs, the core's first: the best that converged to a feasible
    point (else the best any reached), the core's unless another beats it beyond ``AGREE``."""
    good = [(name, r) for name, r in runs if _usable(r)]
    if not good:  # nothing converged to a feasible point: report the best any of them reached
        good = [(name, r) for name, r in runs if np.isfinite(r.fun)] or runs[:1]
    best = min(good, key=lambda nr: nr[1].fun)
    if good[0][0] == runs[0][0] and good[0][1].fun <= best[1].fun + AGREE * abs(best[1].fun):
        return good[0]
    return best


def compare(labels: list[str], core: LocalResult, ms_runs: list[IpoptRun], polish_runs: list[IpoptRun],
            best_trial: Trial | None, grid: DenseGrid | None, sample: DenseSample | None = None
            ) -> tuple[Best, list[Candidate], Agreement]:
    """The reported optimum, the candidates side by side, and where they disagree.

    ``polish_runs``: each with the ``trial`` it started from."""
    ipopt: list[tuple[str, LocalResult]] = [(BASELINE_RUN, core)] \
        + [(f"IPOPT multistart {i + 1}", r) for i, r in enumerate(ms_runs)] \
        + [(f"IPOPT polish of trial {r.trial}", r) for r in polish_runs]
    best_name, best = reported(ipopt)
    f_best = float(best.fun)

    def rel(f: float) -> float:
        return (f - f_best) / abs(f_best) if f_best else f - f_best

    rows: list[Candidate] = []
    issues: list[str] = []

    def local_row(source: str, r: LocalResult, note: str = "") -> None:
        d = rel(r.fun) if np.isfinite(r.fun) else float("nan")
        ok = r.success and r.feasible and abs(d) <= AGREE
        status = r.status + ("" if r.feasible else ", infeasible")
        rows.append(Candidate(source, "local", _design(labels, r.x), float(r.fun), d, status, bool(ok), note))
        if not ok:
            issues.append(f"{source} differs from the reported optimum by {d:+.3g} relative ({status})")

    local_row(BASELINE_RUN, core)
    for group, runs in (("IPOPT multistart", ms_runs), ("IPOPT polish", polish_runs)):
        if not runs:
            continue
        fine = [r for r in runs if _usable(r)]
        pick = min(fine or runs, key=lambda r: r.fun if np.isfinite(r.fun) else np.inf)
        reached = sum(abs(rel(r.fun)) <= AGREE for r in fine)
        label = f"{group} (best of {len(runs)})" + (f", from trial {pick.trial}" if pick.trial is not None else "")
        local_row(label, pick, f"{reached} of {len(runs)} runs reach the optimum")

    def sampled_row(source: str, design: dict[str, float], f: float, status: str, note: str) -> None:
        d = rel(f)
        ok = d >= -AGREE
        rows.append(Candidate(source, "sampled", design, float(f), d, status, bool(ok), note))
        if not ok:
            issues.append(f"{source} is better than the reported optimum by {-d:.3g} relative: IPOPT missed a better design")

    if best_trial is not None and best_trial.value is not None:  # a feasible trial has a value
        sampled_row(f"optuna best trial {best_trial.number}", best_trial.params, best_trial.value, "COMPLETE", "sampled")
    if grid is not None and grid.best is not None:
        design = grid.best.design
        steps = [abs(design[k] - best.x[i]) / st for i, (k, st) in enumerate(zip(labels, grid.step))]
        near = max(steps) <= 1.0 + 1e-9
        sampled_row(f"grid best ({grid.points_per_variable} points per variable)", design, grid.best.objective,
                    "feasible grid point",
                    f"{max(steps):.2g} grid steps from the optimum" + ("" if near else " (NOT within one step)"))
        if not near:
            rows[-1] = replace(rows[-1], agrees=False)
            issues.append(f"the grid's best point lies {max(steps):.3g} grid steps from the reported optimum's design")
    if sample is not None and sample.best is not None:
        sampled_row(f"dense Sobol sample best ({sample.points} points)", sample.best.design, sample.best.objective,
                    "feasible sample point", "sampled")
    return (Best(best_name, _design(labels, best.x), f_best, best.status), rows,
            Agreement(AGREE, not issues, issues, abs(rel(core.fun)) <= AGREE))


def adopt_best(problem: Problem, optimum: Optimum, best: Best) -> Optimum | None:
    """The search's reported optimum when another IPOPT run beat the core's ``optimum`` (else None).

    The winner is re-solved in this process from its own design (the same
    optimum, now with a full solver record), so ``optimum`` keeps one layout
    whichever run found it; ``found_by`` names that run.
    """
    if best.source == BASELINE_RUN:
        return None
    labels = [v.label for v in problem.variables]
    res = solve_local(problem, x0=[best.design[k] for k in labels])
    if not (res.success and res.fun < optimum.objective):
        return None
    return optimum_section(problem, res, found_by=best.source)
