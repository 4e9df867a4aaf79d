"""The Pareto stage: wear against handling (optuna NSGA-II or multi-objective TPE); ``optim.stages._pareto``
registers it.

Study block (``optim.analyses.pareto._spec.ParetoSpec``)::

    pareto: {handling: understeer_gradient_change | yaw_rate_gain_change,
             speed_kmh: 60,          # yaw_rate_gain_change only
             trials: 300, sampler: nsga2 | motpe, seed: 1}

The block's seed (default 1) makes the run repeatable; the CLI's ``--seed``
(``ctx.options.seed``, where given) takes precedence.
The search is ``optim.analyses.pareto._engine``.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from optim.analyses.pareto import _plots as plots
from optim.analyses.pareto import _report as report
from optim.analyses.pareto._engine import front_search, validate
from optim.analyses.pareto._sections import ParetoSection
from optim.analyses.pareto._spec import ParetoSpec
from optim.problem import problem_of
from optim.results import StageResult

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.schema import CoreSpec
    from optim.stages import RunContext
    from optim.study import Study

KEY = "pareto"
BLOCK = ParetoSpec
SECTION = ParetoSection


def applies(study: Study) -> bool:
    return study.block(KEY) is not None and bool(study.variables)


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    spec: ParetoSpec = study.block(KEY)
    seed = spec.seed if ctx.options.seed is None else ctx.options.seed
    optimum = np.array(core.optimum.solver.x) if core.optimum is not None else None
    data = front_search(problem_of(study, caches=ctx.caches), spec, seed, optimum, study.objective.speed_weights)
    text = report.markdown(data, [v.label for v in study.variables], study.objective.measure)
    return StageResult(KEY, data=data, markdown=text, figures={"pareto_front.png": plots.front_figure(data, study.name)})


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return validate(cast("CoreSpec", study.config), study.vehicle)  # a loaded study has its validated input
