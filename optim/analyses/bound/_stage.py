"""The bound stage (``optim.stages._bound`` registers it): the convex lower bound of a fixed-path or route study
and the optimum's gap to it.

Study block: ``bound: {}`` or ``bound: {steerable: [front1, front2]}``. The
bound is computed for the optimum's vehicle (its geometry, tyres and loads;
the baseline's without a design block), so it bounds every fixed steering
relation of that vehicle. The engine is ``optim.analyses.bound._engine``.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from optim.analyses.bound._engine import SOLVER, TimeLimit, solve_bound, steerable_axles
from optim.analyses.bound._plots import relation_figure
from optim.analyses.bound._report import FIGURE, markdown, route_markdown, stopped_markdown
from optim.analyses.bound._sections import STOPPED, BoundBasis, BoundSection, BoundStopped
from optim.analyses.bound._spec import BoundSpec, validate
from optim.problem import problem_of
from optim.results import StageResult
from optim.routes._bound import duty_bound
from optim.routes._checks import routes_of
from optim.routes._loadcases import LoadCase
from optim.routes._sections import DutyBoundStopped
from optim.runtime._deadline import Deadline, Stopped

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.results import SolveResult
    from optim.schema import CoreSpec
    from optim.stages import RunContext
    from optim.study import Study

KEY = "bound"
BLOCK = BoundSpec
RESUMABLE = ("timeout_s",)  # a time limit says how long to work, not what: no part of the fingerprint
SECTION = BoundSection


def applies(study: Study) -> bool:
    # the bound is the linear model's; a saturating study gets it, labelled so, in the Tyres section
    return study.block(KEY) is not None and study.vehicle.tyre_setup().all_linear


def _vehicle_of(study: Study, vehicle: Vehicle) -> Vehicle:
    """The study's Vehicle with the axle columns (x, stiffness, load, steer) of ``vehicle``."""
    axles = vehicle.axles
    return study.vehicle.with_axles(**{k: [getattr(a, k) for a in axles] for k in ("x", "cornering_stiffness", "load", "steer")})


def _relation(vehicle: Vehicle, steerable: list[int]) -> dict[str, float | None]:
    """Constant steering relation s_j / s_ref of a fixed linkage (None where s_ref = 0)."""
    ref = vehicle.axles[steerable[0]].steer
    return {vehicle.axle_names[i]: (vehicle.axles[i].steer / ref if ref else None) for i in steerable[1:]}


def stopped_result(measure: str, timeout_s: float, solver: str) -> StageResult:
    """The stage's result when the solver reached its limit: said in results.json and the report, no number."""
    data = BoundStopped(measure, STOPPED, Stopped(timeout_s, 0, 1, "convex programs"), solver)
    return StageResult(KEY, data=data, markdown=stopped_markdown(data.stopped, solver))


def basis_of(study: Study) -> BoundBasis | None:
    """The bound is built on the small-angle model: on the exact kinematics it does not bound the study's objective."""
    if study.vehicle.kinematics != "exact":
        return None
    return BoundBasis(kinematics="small_angle", study_kinematics="exact", applies=False,
                      reason="the bound is the small-angle model's; the study runs on the exact kinematics")


def _route_run(study: Study, core: SolveResult, deadline: Deadline) -> StageResult:
    """Kind route: steering free at every station of the route block's routes (``_engine.route_bound``)."""
    found = core.optimum
    x = [found.design[v.label] for v in study.variables] if found is not None else []
    objective = found.objective if found is not None else core.baseline.objective
    block = study.block("route")
    # the core's objective on the route counts lateral friction work only: so does its bound (the route section's
    # duty-cycle bound adds the longitudinal work)
    data = duty_bound(study, routes_of(block, study.folder), [LoadCase("study vehicle", 1.0, study.vehicle)], block,
                      study.objective.measure, x, objective, "optimum" if found is not None else "baseline",
                      deadline.remaining(), longitudinal=False)
    if isinstance(data, DutyBoundStopped):
        return stopped_result(data.measure, study.block(KEY).timeout_s, data.solver)
    return StageResult(KEY, data=data, markdown=route_markdown(data))


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    deadline = Deadline(study.block(KEY).timeout_s)  # from the stage's start: building the program counts too
    if study.maneuver.kind == "route":
        return _route_run(study, core, deadline)
    found = core.optimum
    vehicle = _vehicle_of(study, found.vehicle) if found is not None else study.vehicle
    steerable = steerable_axles(vehicle, study.variables, study.block(KEY).steerable)
    graph = problem_of(study, caches=ctx.caches).graph
    try:
        sol = solve_bound(vehicle, study.maneuver, study.objective, steerable=steerable, graph=graph,
                          time_limit=deadline.remaining())
    except TimeLimit:
        return stopped_result(study.objective.measure, study.block(KEY).timeout_s, SOLVER)
    base = core.baseline.objective
    optimum: dict = {}
    if found is not None:
        opt = found.objective
        optimum = {"optimum_objective": opt, "gap": opt - sol.fun, "gap_percent": 100.0 * (opt - sol.fun) / sol.fun,
                   "relation_optimum": _relation(vehicle, steerable)}
    data = BoundSection(
        measure=sol.measure, vehicle="optimum" if found is not None else "baseline", steerable=sol.steerable,
        status=sol.status, bound=sol.fun, baseline_objective=base, baseline_gap=base - sol.fun,
        baseline_gap_percent=100.0 * (base - sol.fun) / sol.fun, relation_baseline=_relation(study.vehicle, steerable),
        solution=sol, basis=basis_of(study), **optimum)
    figures = {}
    if sol.steer_ratio and any(sol.steer_determined):
        figures[FIGURE] = relation_figure(data, study.maneuver.speeds, study.name)
    optimum_wear = np.array(found.evaluation.wear) if found is not None else None
    text = markdown(data, study.maneuver.speeds, study.objective.speed_weights, study.vehicle.axle_names,
                    study.objective.axles, optimum_wear)
    return StageResult(KEY, data=data, markdown=text, figures=figures)


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return validate(cast("CoreSpec", study.config), study.vehicle)  # a loaded study has its validated input
