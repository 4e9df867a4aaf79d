"""``wear:`` block - tread life in km per axle and the first tyres to replace, at the baseline and the optimum.

The circle (or step-steer) study's friction work per tyre is taken as a rate per metre driven: the
speed-weighted sum over the speeds divided by the weights' sum (the weights as shares of the distance,
``optim._life``). The tyre block gives the tread (``optim._tread``), the abrasion block the coefficient and
its band (``optim._abrasion``). Route studies report their own tread life (``optim.stages._route``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from optim import _life as life
from optim import _tread as tread
from optim._abrasion import is_heavy
from optim._evaluate import evaluate_design
from optim._optimize import design_dict, solve_local
from optim.problem import problem_of
from optim.results import Section, StageResult
from optim.routes._spec import AbrasionSpec, TyresSpec
from optim.schema import Strict


class WearSpec(Strict):
    """Tread and abrasion data of a study: tread life in km per axle and the tread_life objective's tread masses."""

    tyres: TyresSpec = TyresSpec()
    abrasion: AbrasionSpec = AbrasionSpec()


if TYPE_CHECKING:
    from optim._caches import Caches
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "wear"
BLOCK = WearSpec


def applies(study: Study) -> bool:
    return study.block(KEY) is not None and study.block("route") is None


def check(study: Study) -> list:
    return []


@dataclass(frozen=True)
class WearLife(Section):
    """results.json ``wear``: per design, each axle's tread life; the coefficient and its source."""

    basis: str
    abrasion_mg_per_kJ: dict
    designs: dict  # design name -> list of AxleLife
    first_worn: dict  # design name -> {axle, km, km_range}


SECTION = WearLife


def _tread_life_optimum(study: Study, caches: Caches | None = None) -> dict:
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


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block = study.block(KEY)
    ab = block.abrasion.resolved()
    t = tread.geometry(block.tyres, study.vehicle)
    kg = tread.mass_per_tyre(block.tyres, study.vehicle)
    share = float(np.sum(study.objective.speed_weights))
    evaluations = {"baseline": core.baseline.extra["axle_friction_work"]}
    if core.optimum is not None:
        evaluations = {f"optimum (`{study.objective.measure}`)": core.optimum.evaluation.extra["axle_friction_work"],
                       **_tread_life_optimum(study, ctx.caches), **evaluations}
    designs = {name: life.axle_lives(study.vehicle.axle_names, np.asarray(work) / share, t["count"], kg, ab)
               for name, work in evaluations.items()}
    basis = (f"Basis: lateral friction work -F alpha per tyre on the study's `{study.maneuver.kind}` maneuver, the speeds "
             "sharing the distance as the speed weights do; as if the vehicle drove only this maneuver (no straights, no "
             "longitudinal slip). Tread: " + ", ".join(f"{a} {m:.3g} kg" for a, m in zip(study.vehicle.axle_names, kg))
             + f" usable per tyre ({block.tyres.density:g} kg/m^3).")
    names = list(designs)
    if len(names) == 3:  # the study's optimum, the tread-life optimum, the baseline
        a, b = (life.first_worn(designs[n]).tread_life_km for n in names[:2])
        if a and b and b > a * (1 + 1e-6):
            basis = (f"The tread-life optimum keeps the first tyres {100 * (b / a - 1):.1f} % longer than the study's optimum "
                     f"under `{study.objective.measure}`. " + basis)
    first = {k: {"axle": life.first_worn(v).axle, "km": life.first_worn(v).tread_life_km,
                 "km_range": life.first_worn(v).tread_life_km_range} for k, v in designs.items()}
    data = WearLife(basis, {"coefficient": ab.coefficient_mg_per_kJ, "low": ab.low_mg_per_kJ, "high": ab.high_mg_per_kJ,
                            "source": ab.source}, designs, first)
    return StageResult(KEY, data=data, lead=life.lead(designs, ab, is_heavy(study.vehicle), basis))
