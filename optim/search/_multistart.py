"""IPOPT from many starts: in this process for one worker, else in worker processes.

One worker solves every start in the calling process, on the problem it already
built, with one nlpsol for all starts (``optim.solvers._ipopt`` keeps it): a
spawned process would cost more (1.5 s of start-up and imports) than the
solves (tens of ms). With more workers: IPOPT (casadi ``nlpsol``) is not
thread-safe, and a ``Problem`` holds casadi SX, so each worker process gets
the validated ``Study`` by pickle, builds the problem once (pool initializer)
and solves the starts it is given; only numbers and the study cross the
process boundary. Starts are spread over the bounds by ``scipy.stats.qmc``
(scrambled Sobol or Latin hypercube).
"""
from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from optim.core._optimize import solve_local
from optim.core._sobol import scale, sobol
from optim.problem import build_problem
from optim.runtime._procs import die_with_parent, spawn_without_main
from optim.search._evaluate import Evaluator

if TYPE_CHECKING:
    from optim.problem import Problem
    from optim.study import Study


@dataclass(frozen=True)
class StartWorker:
    """The one state of a multistart worker process: the study's problem and its evaluator, built once by
    the pool's initializer (``_init``) and used by every start the worker is given. Nothing else in this
    module outlives a call."""

    problem: Problem
    evaluator: Evaluator


_WORKER: StartWorker | None = None  # this worker process's (set by _init; None in the calling process)


def spread(lower: np.ndarray, upper: np.ndarray, n: int, method: str = "sobol", seed: int | None = None) -> np.ndarray:
    """n starts (rows) in the box [lower, upper], spread by a low-discrepancy design."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    if n <= 0:
        return np.zeros((0, lower.size))
    if method == "sobol":  # scipy.stats.qmc.Sobol's points, without importing scipy.stats (optim.core._sobol)
        return scale(sobol(lower.size, n, seed), lower, upper)
    from scipy.stats import qmc  # here: scipy.stats costs 0.5-1.5 s to import

    return qmc.scale(qmc.LatinHypercube(lower.size, seed=seed).random(n), lower, upper)


def _init(study: Study) -> None:
    global _WORKER
    die_with_parent()
    problem = build_problem(study)
    _WORKER = StartWorker(problem, Evaluator(problem))


def _solve(x0: list[float], problem: Problem | None = None, evaluator: Evaluator | None = None) -> dict:
    if problem is None or evaluator is None:  # in a worker process: its own
        problem, evaluator = cast("StartWorker", _WORKER).problem, cast("StartWorker", _WORKER).evaluator

    result = solve_local(problem, np.asarray(x0, float)).to_dict()
    check = evaluator(result["x"]) if np.all(np.isfinite(result["x"])) else None
    result["feasible"] = bool(check is not None and check.feasible)
    result["max_violation"] = float(max(check.violations, default=0.0)) if check is not None and check.reason is None else None
    return result


def solve_starts(study: Study, starts: np.ndarray, workers: int = 1, problem: Problem | None = None) -> list[dict]:
    """IPOPT from each start (rows of ``starts``) in ``workers`` processes; results in order.

    With one worker (or one start) and the study's ``problem`` given, the starts are
    solved in this process. Each result is ``OptimizeResult.to_dict()`` plus
    ``feasible`` and ``max_violation`` (optuna convention, <= 0 feasible).
    """
    rows = [list(map(float, s)) for s in np.atleast_2d(starts)] if len(starts) else []
    if not rows:
        return []
    if problem is not None and (workers <= 1 or len(rows) == 1):
        evaluator = Evaluator(problem)
        return [_solve(x0, problem, evaluator) for x0 in rows]
    ctx = mp.get_context("spawn")  # a fresh interpreter: no casadi or IPOPT state inherited
    with spawn_without_main(), ProcessPoolExecutor(max_workers=max(1, min(workers, len(rows))), mp_context=ctx,
                                                   initializer=_init, initargs=(study,)) as pool:
        return list(pool.map(_solve, rows))  # the pool's processes start here, the calling script not re-run
