"""Stage ``search``: is the IPOPT optimum the best design within the bounds? (``optim.stages._search``
registers it.)

Study-file block (``optim.search._spec.SearchSpec``)::

    search:
      trials: 200        # COMPLETE optuna trials to reach
      sampler: tpe       # tpe, cmaes, random, grid (optim.search.SAMPLERS)
      multistart: 8      # IPOPT starts spread over the bounds
      polish: 3          # best optuna trials polished by IPOPT

The evidence and its comparison are the engine's (``optim.search._engine``, ``optim.search._compare``);
this module reads the block and the run's options, and turns the typed section into the report's
text and figure and the optimum the pipeline adopts.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from optim.objectives import MEASURES
from optim.problem import problem_of
from optim.results import Optimum, StageResult
from optim.search import _report as report
from optim.search import _storage as storage
from optim.search import _trials as trials
from optim.search import validate
from optim.search._compare import adopt_best
from optim.search._engine import search
from optim.search._plots import search_figure
from optim.search._sections import SearchSection, Settings
from optim.search._spec import SearchSpec
from optim.search._trials import Started

if TYPE_CHECKING:
    from pathlib import Path

    from optim.results import SolveResult
    from optim.runtime._caches import Caches
    from optim.runtime._options import RunOptions
    from optim.stages import RunContext
    from optim.study import Study


KEY = "search"
BLOCK = SearchSpec
SECTION = SearchSection
# keys a resume may change: the count of trials to reach, a per-run time limit, and the IPOPT runs
# (recomputed on every run from the stored trials)
RESUMABLE = ("trials", "timeout", "multistart", "polish")

def applies(study: Study) -> bool:
    return study.block(KEY) is not None and bool(study.variables)


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return validate(study.config)


def settings(block: SearchSpec, options: RunOptions) -> Settings:
    """The block's settings with the command line's: ``--seed`` over the block's, ``--workers``."""
    return Settings(trials=block.trials, timeout=block.timeout, sampler=block.sampler, multistart=block.multistart,
                    spread=block.spread, polish=block.polish, seed=block.seed if options.seed is None else options.seed,
                    workers=max(1, options.workers or 1))  # None (not given) or 0 (in-process): one worker, here


def start(study: Study, out: Path, options: RunOptions, fork: bool = True, caches: Caches | None = None) -> Started:
    """Ready the storage and, with one worker and ``fork``, start the trials beside the core
    (``optim.search._trials.start``). ``caches``: the run's (``optim.runtime._caches``), where the core finds the
    problem built here."""
    return trials.start(study, problem_of(study, caches=caches), settings(study.block(KEY), options), out,
                        options.storage, options.resume, options.progress, fork=fork)


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    problem = problem_of(study, caches=ctx.caches)
    labels = [v.label for v in problem.variables]
    started = ctx.started.get(KEY) or start(study, ctx.out, ctx.options, fork=False, caches=ctx.caches)
    opt = cast(Optimum, core.optimum)  # a study with design variables has one
    data = search(study, problem, started, opt, study.block(KEY).grid_points, storage.display(started.spec, ctx.out))
    better = adopt_best(problem, opt, data.best)
    markdown = report.markdown(data, labels, MEASURES[study.objective.measure].UNIT)
    return StageResult(KEY, data=data, markdown=markdown, figures={"search.png": _figure(data, study.name)}, optimum=better)


def _figure(data: SearchSection, title: str) -> object:
    """search.png: the trials and, for one or two variables, the grid with every candidate marked."""
    optima = {row.source: (row.design, row.objective) for row in data.candidates
              if row.objective is not None and np.isfinite(row.objective)}
    history = {"numbers": [r.number for r in data.trials], "values": [r.value for r in data.trials],
               "feasible": [r.feasible for r in data.trials], "params": [r.params for r in data.trials]}
    return search_figure(history, data.grid.to_dict() if data.grid is not None else None, optima, data.best.objective, title)
