"""The search's evidence, all from the same casadi problem (``optim.problem.build_problem``):

1. optuna trials over the design variables (``optim.search._trials``, ``optim.search._worker``), stored
   as they finish (journal file or ``--storage URL``), resumable, in ``--workers`` processes;
2. IPOPT from ``multistart`` starts spread over the bounds and from the ``polish`` best optuna
   trials, in worker processes (``optim.search._multistart``);
3. for one or two variables, a dense grid of the objective, else a dense Sobol sample
   (``optim.search._grid``);

and how they compare with the reported optimum (``optim.search._compare``).
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING, cast

import numpy as np

from optim.search import _grid as grid_mod
from optim.search import _multistart as multistart
from optim.search._compare import CoreRun, compare
from optim.search._evaluate import Evaluator
from optim.search._sections import IpoptRun, SearchSection, Trial
from optim.search._trials import collect

if TYPE_CHECKING:
    from optim.problem import Problem
    from optim.results import Optimum
    from optim.search._trials import Started
    from optim.study import Study


def _value(trial: Trial) -> float:
    return cast(float, trial.value)  # a feasible trial is COMPLETE: it has one


def polish_from(history: list[Trial], labels: list[str], n: int) -> list[Trial]:
    """The ``n`` best feasible trials at distinct designs (rounded to 12 digits), best first (none for ``n`` 0)."""
    feasible = sorted((r for r in history if r.feasible), key=_value)
    picked: list[Trial] = []
    seen: set[tuple[float, ...]] = set()
    for r in feasible:
        if len(picked) >= n:
            break
        key = tuple(round(r.params[k], 12) for k in labels)
        if key not in seen:
            seen.add(key)
            picked.append(r)
    return picked


def core_run(problem: Problem, optimum: Optimum) -> CoreRun:
    """The core's IPOPT run from the baseline, its feasibility evaluated as the search's own runs are."""
    x = [optimum.design[v.label] for v in problem.variables]
    return CoreRun(x, optimum.objective, optimum.solver.status, optimum.solver.success, Evaluator(problem)(x).feasible)


def search(study: Study, problem: Problem, started: Started, optimum: Optimum, grid_points: int | None, storage: str) -> SearchSection:
    """Run IPOPT from the spread starts, draw the grid (or sample), finish the trials, run IPOPT from the best
    trials, and compare them all with the core's ``optimum``. ``storage``: where the trials live, as shown."""
    s = started.settings
    labels = [v.label for v in problem.variables]
    starts = multistart.spread(problem.lower, problem.upper, s.multistart, s.spread, s.seed)
    # the spread starts and the grid need no trial: in this process (one worker) they are solved before the
    # trials are collected, while the forked trials finish beside; worker processes take them with the polish
    t1 = time.perf_counter()
    early = multistart.solve_starts(study, starts, 1, problem) if s.workers <= 1 else None
    ipopt_time = time.perf_counter() - t1
    grid = grid_mod.dense_grid(problem, grid_points)
    sample = grid_mod.dense_sample(problem, seed=s.seed) if grid is None else None
    history, counts, search_time = collect(started, problem)
    feasible = [r for r in history if r.feasible]
    best_trial = min(feasible, key=_value) if feasible else None
    polish = polish_from(history, labels, s.polish)
    x_polish = np.array([[r.params[k] for k in labels] for r in polish]).reshape(-1, len(labels))
    t1 = time.perf_counter()
    if early is None:
        runs = multistart.solve_starts(study, np.vstack([starts, x_polish]) if len(x_polish) else starts,
                                       s.workers, problem)
    else:
        runs = early + multistart.solve_starts(study, x_polish, 1, problem)
    ipopt_time += time.perf_counter() - t1
    ms_runs = [IpoptRun.from_dict(r) for r in runs[:len(starts)]]
    polish_runs = [IpoptRun.from_dict({**r, "trial": trial.number}) for r, trial in zip(runs[len(starts):], polish)]
    best, candidates, agreement = compare(labels, core_run(problem, optimum), ms_runs, polish_runs, best_trial, grid, sample)
    return SearchSection(settings=s, storage=storage, resume=started.resume, trial_counts=counts, search_time=search_time,
                         ipopt_time=ipopt_time, trials=history, multistart=ms_runs, polish=polish_runs, grid=grid,
                         sample=sample, best=best, candidates=candidates, agreement=agreement)
