"""Tyres: the linear model against the saturating tyre of the same file, side by side.

Runs for every study whose axles name a tyre file (every preset does). For the
baseline, and the optimum when the study optimises, it gives per speed the
lateral acceleration, the friction limit on the same circle, the friction
utilisation and the total wear under both tyre models (``tyre_model`` linear:
each file linearised at its static load; magic_formula: the file's PAC2002
formula with load transfer); the difference flags points where the linear
model is off by more than 5 %. With a design block it also re-optimises under
the other tyre model, so the design verdict is shown under both; with a
``transient`` block whose claim names the worst axle it checks that claim on
the settled (steady-state) wear under both tyre models. With a ``bound`` block
on a fixed path it says what the convex bound is a bound of: the linear
model's (``optim.analyses.bound._engine``), and, for the saturating tyres, the relaxation bound
of ``optim.analyses.bound._saturating``, each against its own model's wear. The figure
draws each axle's force-slip curve (per tyre, at its static load and at the
outer/inner loads of the fastest point) with the operating points marked.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from models.axles import tyre_of
from models.maneuvers import KINDS
from models.tyres import Linear, MagicFormula
from optim.analyses.tyres._engine import FLAG, bounds, point_table, reoptimise, settled_claim
from optim.analyses.tyres._plots import curves, force_slip_figure
from optim.analyses.tyres._report import markdown
from optim.analyses.tyres._sections import TyreAxle, TyresSection
from optim.core._design import vehicle_at
from optim.results import StageResult

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

KEY = "tyres"
BLOCK = None  # no block: it runs for every vehicle whose tyres saturate
SECTION = TyresSection


def applies(study: Study) -> bool:

    if KINDS[study.maneuver.kind].STATIONS:  # a route's equivalent stations are exact for linear tyres only
        return False
    return all(isinstance(a.tyre, MagicFormula) or (isinstance(a.tyre, Linear) and a.tyre.saturating is not None)
               for a in study.vehicle.axles)


def check(study: Study) -> list:
    return []


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    m = study.maneuver
    baseline = point_table(study.vehicle, m)
    # asked before the re-optimisations and the bounds (cvxpy's import, most of the stage's time), which it does
    # not draw: the figure process draws it while they compute
    figure = force_slip_figure(curves(study.vehicle, m.speeds, baseline), study.name)
    claim = settled_claim(study)
    transient = study.block("transient")  # settled_claim has a claim only from the transient block
    optimum_vehicle, optimum, optimum_by_model = None, None, None
    if study.variables and core.optimum is not None:
        values = [core.optimum.design[v.label] for v in study.variables]
        optimum_vehicle = vehicle_at(study.vehicle, study.variables, values)
        optimum = point_table(optimum_vehicle, m)
        optimum_by_model = {model: reoptimise(study, model, ctx.caches) for model in ("linear", "magic_formula")}
    section = TyresSection(
        speeds=list(m.speeds), flag_threshold=FLAG, baseline=baseline,
        axles=[TyreAxle(a.name, a.tyres, tyre_of(a).describe()) for a in study.vehicle.axles],
        settled_claim=claim,
        transient_speeds=[v / 3.6 for v in transient.speeds_kmh] if claim is not None and transient is not None else None,
        optimum=optimum, optimum_by_model=optimum_by_model, bounds=bounds(study, optimum_vehicle, ctx.caches))
    return StageResult(KEY, data=section, markdown=markdown(section, m),
                       figures={"tyres.png": figure})
