"""``route:`` block - wear where the vehicle really drives (``optim.stages._route`` registers it).

Routes (segments, a CSV of positions, an OpenStreetMap extract; ``optim.routes``)
are driven by each load case (``optim.routes._loadcases``); every station is a
steady state on its local curvature at its local speed (``models.route``).
The stage reports, per route and load case, the friction work per axle and per
tyre [J/km], the Eq. 11 wear index integrated over the route (S = 1 m), the
rubber lost [g per 1000 km] through an abrasion coefficient and the tread life
[km] - which axle's tyres need replacing first, and when - at the baseline,
at the duty cycle's IPOPT optimum and at the core study's (circle) optimum.
Per-station values go to ``route/<route>__<load case>.parquet``.

This module is the adapter in front of the feature: the checks at load (``checks``), the duty cycle's
problem and solves (``duty``), the designs' evaluation (``evaluate``), the stations (``stations``),
the convex bound (``bound``), the Parquet files (``parquet``), the figures (``plots``) and the report
text (``report``), with the typed results in ``sections``.
"""
from __future__ import annotations

import json
from dataclasses import asdict, replace
from typing import TYPE_CHECKING

import numpy as np

from optim.core._steering_lock import drivable
from optim.problem import build_problem
from optim.results import StageResult
from optim.routes import _duty as duty
from optim.routes import _evaluate as evaluate
from optim.routes import _loadcases as loadcases
from optim.routes import _magic_formula as magic_formula
from optim.routes import _parquet as parquet
from optim.routes import _plots as plots
from optim.routes import _report as report
from optim.routes._bound import duty_bound
from optim.routes._checks import check, routes_of
from optim.routes._sections import (
    AbrasionUsed,
    DesignFirstWorn,
    DesignLives,
    DesignLockRefusals,
    DesignObjectives,
    DesignPoints,
    DesignResiduals,
    DutySolve,
    GlobalCheck,
    LoadCaseSummary,
    RouteDutyCycle,
    RouteEntry,
    RouteSummary,
)
from optim.routes._spec import RouteBlockSpec
from optim.routes._stations import Stations, low_speed_shares, wheel_work
from optim.variables import KINDS as VARIABLE_KINDS

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.stages import RunContext
    from optim.study import Study

__all__ = ["BLOCK", "KEY", "SECTION", "RouteDutyCycle", "RouteEntry", "applies", "check", "run"]

KEY = "route"
BLOCK = RouteBlockSpec
SECTION = RouteEntry  # results.json's ``route`` is a list of them (optim.stages.section_type)


def applies(study: Study) -> bool:
    return study.block(KEY) is not None


def _solve(prob: duty.DutyProblem, starts: int, seed: int, study: Study) -> dict:
    return duty.multistart(prob, starts, seed, study.solver) if starts else duty.solve(prob, study.solver)


def _jsonable(info: dict) -> dict:
    return json.loads(json.dumps(info, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    block: RouteBlockSpec = study.block(KEY)
    vehicle = study.vehicle
    cases, _ = loadcases.resolve(block, vehicle)
    routes = drivable(routes_of(block, study.folder), block, [c.vehicle for c in cases])
    measure = block.objective.measure or study.objective.measure
    prob = duty.build(study, routes, cases, block, measure, study.objective.axles, caches=ctx.caches)
    designs = {"baseline": prob.x0 if not study.variables else evaluate.baseline(study)}  # design name -> its vector
    solution = life_solution = None
    if study.variables and block.optimise:
        duty.add_study_constraints(prob, build_problem(study))
        starts = block.multistart if block.multistart is not None else (0 if len(study.variables) == 1 else 8)
        seed = ctx.options.seed or 0
        solution = DutySolve.from_dict(_solve(prob, starts, seed, study))
        designs["duty_optimum"] = np.array(solution.x)
        # the fleet's question: the design that keeps the first tyres longest (max over axles of the wear-out rate)
        life_prob = duty.build(study, routes, cases, block, "max_axle", study.objective.axles,
                               evaluate.tread_masses(block, vehicle), caches=ctx.caches)
        duty.add_study_constraints(life_prob, build_problem(study))
        life_solution = DutySolve.from_dict(_solve(life_prob, starts, seed, study))
        if life_solution.success:
            designs["tread_life_optimum"] = np.array(life_solution.x)
    # the core's optimum is the circle's under a speed kind; under kind route it is the study vehicle's on these routes
    circle = core.optimum.design if core.optimum is not None and not evaluate.core_is_route(study) else None
    if circle and block.compare_circle:
        designs["circle_optimum"] = np.array([circle[v.label] for v in study.variables])
    tyres = evaluate.tyres(block, vehicle)
    evaluated = {name: evaluate.entries(prob, x, routes, cases, vehicle, block, tyres) for name, x in designs.items()}
    main = "duty_optimum" if "duty_optimum" in designs else "baseline"
    stations = Stations(block, study)
    shares = low_speed_shares(stations, designs[main], routes, cases)
    wheels = wheel_work(stations, designs[main], routes, cases) if vehicle.model == "two_track" else None
    entries = [RouteEntry(e.route, e.load_case, e.route_share, e.load_case_share, e.distance, e.axles, e.first_worn_axle,
                          e.first_worn_km, design=main, baseline=evaluate.short(b),
                          low_speed_share=shares[(e.route, e.load_case)], kinematics=vehicle.kinematics,
                          wheel_friction_work=wheels[(e.route, e.load_case)] if wheels is not None else None)
               for e, b in zip(evaluated[main], evaluated["baseline"])]
    labels = [v.label for v in study.variables]
    # computed in the order the stage always has: a Newton-solved duty problem warm-starts from its last designs
    objective = DesignObjectives(**{k: prob.objective_value(x) for k, x in designs.items()})
    first_worn = DesignFirstWorn(**{k: evaluate.first_worn(v) for k, v in evaluated.items()})
    lives = DesignLives(**{k: evaluate.duty_life(v, vehicle.axle_names) for k, v in evaluated.items()})
    residual = None
    if not vehicle.tyre_setup().closed_form:  # Newton-solved stations: each design's largest residual (of M g)
        residual = DesignResiduals(**{k: float(prob.residual_function()(np.asarray(x, float))) for k, x in designs.items()})
    lock = None
    if study.variables:  # the lock at each design on every station (the duty IPOPT holds only the core's maneuver to it)
        lock = DesignLockRefusals(**{k: evaluate.lock_refusals(study, routes, cases, x, block.longitudinal)
                                     for k, x in designs.items() if k != "baseline"})
    checked = None
    if solution is not None and block.global_check:  # optuna's TPE over the bounds, then IPOPT from its best trial
        checked = GlobalCheck.from_dict(_global_check(prob, solution, block, ctx, study, labels))
    bound = duty_bound(study, routes, cases, block, measure, designs[main], prob.objective_value(designs[main]), main,
                       stations=ctx.caches.stations)
    if vehicle.kinematics == "exact":  # the bound is built on the small-angle model (optim.analyses.bound._engine)
        bound = replace(bound, kinematics="small_angle", study_kinematics="exact", applies=False)
    scanned = evaluate.grid_scan(prob, study.variables[0].bounds) if len(study.variables) == 1 else None
    scan = evaluate.scan(prob, study.variables[0].label, designs.get("duty_optimum"), scanned) if scanned is not None else None
    verdict = evaluate.verdict(prob, study, core, designs, cases, vehicle, scanned)
    summary = RouteDutyCycle(
        measure=measure,
        aggregate=block.objective.aggregate,
        routes=[RouteSummary(r.name, r.share, r.source, r.distance, r.n, r.x is not None, _jsonable(r.info)) for r in routes],
        load_cases=[LoadCaseSummary(c.name, c.share, c.vehicle.mass, c.vehicle.yaw_inertia, [a.load for a in c.vehicle.axles],
                                    c.note) for c in cases],
        designs=DesignPoints(**{k: dict(zip(labels, np.asarray(x, float).tolist())) for k, x in designs.items()}),
        objective=objective,
        solver=solution,
        tread_life_solver=life_solution if solution is not None else None,
        abrasion_mg_per_kJ=AbrasionUsed.from_dict({**block.abrasion.model_dump(), **asdict(block.abrasion.resolved())}),
        tyres=evaluate.tread_geometry(tyres, vehicle),
        first_worn=first_worn,
        duty_cycle_life=lives,
        global_check=checked,
        bound=bound,
        scan=scan,
        verdict=verdict,
        station_residual=residual,
        steering_lock=lock,
    )
    # the linear designs again on the axles' tyre files: does the route answer hold on saturating tyres?
    on_mf, why_not = (magic_formula.evaluate(study, routes, cases, block, measure, designs)
                      if vehicle.tyre_setup().all_linear else (None, "the study's tyres are Magic Formula already"))
    figures = parquet.station_files(stations, designs[main], routes, cases)
    figures.update(plots.figures(stations, designs[main], routes, cases, study, entries, main))
    if summary.scan is not None:
        figures["route_duty_cycle_scan.png"] = _scan_figure(summary, study, core, designs)
    sections: dict = {"route_duty_cycle": summary}
    if on_mf is not None:
        sections["route_magic_formula"] = on_mf
    text = f"{report.markdown(entries, summary, study)}\n\n{magic_formula.markdown(on_mf, why_not)}"
    lead = report.lead(summary, study)
    mf_line = magic_formula.lead(on_mf)
    return StageResult(KEY, data=entries, markdown=text, lead=lead if mf_line is None else f"{lead}\n\n{mf_line}",
                       figures=figures, sections=sections)


def _global_check(prob: duty.DutyProblem, solution: DutySolve, block: RouteBlockSpec, ctx: RunContext, study: Study,
                  labels: list[str]) -> dict:
    from optim.routes._global_check import tpe_check  # start-up time: optuna loads only for a study that asks for it

    return tpe_check(prob, solution.to_dict(), block.global_check, ctx.options.seed or 0, study.solver, labels)


def _scan_figure(summary: RouteDutyCycle, study: Study, core: SolveResult, designs: dict[str, np.ndarray]) -> bytes:
    """The duty-cycle objective along the one variable, beside the circle's (the core's scan) under a speed kind."""
    assert summary.scan is not None
    circle_scan = None if evaluate.core_is_route(study) else core.scan  # under kind route the core's scan is this one
    label = study.variables[0].label
    duty_opt = ((float(designs["duty_optimum"][0]), summary.objective.duty_optimum)
                if summary.objective.duty_optimum is not None else None)
    circle_opt = ((core.optimum.design[label], core.optimum.objective)
                  if circle_scan is not None and core.optimum is not None and label in core.optimum.design else None)
    return plots.duty_scan(summary.scan, circle_scan,
                           f"{study.name}: duty cycle" + ("" if circle_scan is None else " against the circle"),
                           unit=VARIABLE_KINDS[study.variables[0].kind].UNIT, duty_opt=duty_opt, circle_opt=circle_opt)
