"""``wear:`` block - tread life in km per axle and the first tyres to replace, at the baseline and the optimum.

The circle (or step-steer) study's friction work per tyre is taken as a rate per metre driven: the
speed-weighted sum over the speeds divided by the weights' sum (the weights as shares of the distance,
``optim.core._life``). The tyre block gives the tread (``optim.core._tread``), the abrasion block the coefficient and
its band (``optim.core._abrasion``). Route studies report their own tread life (``optim.routes``).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from optim.analyses.wear import _report as report
from optim.analyses.wear._engine import work_per_metre
from optim.analyses.wear._sections import AbrasionCoefficient, FirstWorn, WearLife
from optim.analyses.wear._spec import WearSpec
from optim.core import _life as life
from optim.core import _tread as tread
from optim.core._abrasion import is_heavy
from optim.results import StageResult

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "wear"
BLOCK = WearSpec
SECTION = WearLife


def applies(study: Study) -> bool:
    return study.block(KEY) is not None and study.block("route") is None


def check(study: Study) -> list:
    return []


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block: WearSpec = study.block(KEY)
    ab = block.abrasion.resolved()
    t = tread.geometry(block.tyres, study.vehicle)
    kg = tread.mass_per_tyre(block.tyres, study.vehicle)
    designs = {name: life.axle_lives(study.vehicle.axle_names, work, t["count"], kg, ab)
               for name, work in work_per_metre(study, core, ctx.caches).items()}
    basis = report.basis(study.maneuver.kind, study.vehicle.axle_names, kg, block.tyres.density,
                         study.objective.measure, designs)
    first = {name: FirstWorn(f.axle, f.tread_life_km, f.tread_life_km_range)
             for name, f in ((name, life.first_worn(lives)) for name, lives in designs.items())}
    coefficient = AbrasionCoefficient(ab.coefficient_mg_per_kJ, ab.low_mg_per_kJ, ab.high_mg_per_kJ, ab.source)
    data = WearLife(basis, coefficient, designs, first)
    return StageResult(KEY, data=data, lead=life.lead(designs, ab, is_heavy(study.vehicle), basis))
