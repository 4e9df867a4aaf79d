"""Each design's friction work per tyre and metre driven, and the tread-life optimum beside the study's."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from optim.core._evaluate import evaluate_design
from optim.core._optimize import design_dict, solve_local
from optim.problem import problem_of

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.runtime._caches import Caches
    from optim.study import Study


def tread_life_optimum(study: Study, caches: Caches | None = None) -> dict:
    """{name: per-axle friction work} of the design that keeps the first tyres longest (IPOPT under ``tread_life``),
    when the study optimises another measure."""

    if study.objective.measure == "tread_life" or not study.variables:
        return {}
    problem = problem_of(study, measure="tread_life", caches=caches)
    result = solve_local(problem, problem.baseline)
    if not result.success:
        return {}
    design = ", ".join(f"{k} = {v:.4f}" for k, v in design_dict(problem, result.x).items())
    return {f"tread-life optimum ({design})": evaluate_design(problem, result.x, friction=False)["axle_friction_work"]}


def work_per_metre(study: Study, core: SolveResult, caches: Caches | None = None) -> dict[str, np.ndarray]:
    """Design name -> each axle's friction work per metre driven [J/m]: the speed-weighted sum divided by the
    weights' sum (the weights as shares of the distance). The study's optimum first, then the tread-life
    optimum, then the baseline."""
    share = float(np.sum(study.objective.speed_weights))
    evaluations = {"baseline": core.baseline.extra["axle_friction_work"]}
    if core.optimum is not None:
        evaluations = {f"optimum (`{study.objective.measure}`)": core.optimum.evaluation.extra["axle_friction_work"],
                       **tread_life_optimum(study, caches), **evaluations}
    return {name: np.asarray(work) / share for name, work in evaluations.items()}
