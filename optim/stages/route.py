"""``route:`` block - wear where the vehicle really drives.

Routes (segments, a CSV of positions, an OpenStreetMap extract; ``optim.routes``)
are driven by each load case (``optim.routes.loadcases``); every station is a
steady state on its local curvature at its local speed (``models.route``).
The stage reports, per route and load case, the friction work per axle and per
tyre [J/km], the Eq. 11 wear index integrated over the route (S = 1 m), the
rubber lost [g per 1000 km] through an abrasion coefficient and the tread life
[km] - which axle's tyres need replacing first, and when - at the baseline,
at the duty cycle's IPOPT optimum and at the core study's (circle) optimum.
Per-station values go to ``route/<route>__<load case>.parquet``.
"""
from __future__ import annotations

import io
import json
from dataclasses import asdict, dataclass, field

import numpy as np

from models.handling import critical_speed_value
from models.route_wear import rubber_loss_per_km, tread_life_km, tread_mass
from models.vehicle import GRAVITY
from optim import tread
from optim.abrasion import C1_NOTE, is_heavy
from optim.deadline import Stopped
from optim.objectives import MEASURES
from optim.results import Section, StageResult
from optim.routes import RouteError, build, duty, loadcases
from optim.routes.spec import LongitudinalSpec, RouteBlockSpec
from optim.steering_lock import drivable, route_drive, route_refusal

KEY = "route"
BLOCK = RouteBlockSpec
SHARE_TOL = 1e-9
RESIDUAL_TOL = 1e-8  # relative to M g: a saturating-tyre station's Newton solve has converged


def applies(study) -> bool:
    return study.block(KEY) is not None


# ---------------------------------------------------------------- input
# (route block as JSON, study folder) -> its built routes. The check at loading builds them from the files
# and leaves them here, so the stages of that run read the same routes without smoothing the CSV or
# reading the OSM file again; each check starts afresh, as a file may have changed between loads.
_BUILT: dict[tuple[str, str], tuple] = {}


def routes_of(block, study_dir):
    key = (block.model_dump_json(), str(study_dir))
    if key not in _BUILT:
        if len(_BUILT) >= 8:
            _BUILT.clear()
        _BUILT[key] = tuple(build(r, block.profile, study_dir) for r in block.routes)
    return _BUILT[key]


def _per_axle(value, n, loc, errors):
    values = value if isinstance(value, list) else [value] * n
    if len(values) != n:
        errors.append((loc, f"{len(values)} values for {n} axles"))
        return [values[0]] * n
    return values


def check(study) -> list:
    """(dotted location, message) for every problem of the ``route`` block (called by optim.pipeline)."""
    block = study.block(KEY)
    vehicle = study.vehicle
    errors = []
    from optim.variables import TWO_TRACK_KINDS

    for i, v in enumerate(study.variables):
        if v.kind in TWO_TRACK_KINDS or v.kind == "roll_stiffness":  # the duty cycle's graph holds those columns at the study's values
            errors.append((("design", "variables", i), f"'{v.kind}' is not yet a design variable of the route duty cycle"))
    for key, items in (("routes", block.routes), ("load_cases", block.load_cases or [])):
        if items and abs(sum(i.share for i in items) - 1.0) > SHARE_TOL:
            errors.append((("route", key), f"shares sum to {sum(i.share for i in items):.6g}, not 1"))
        names = [i.name for i in items]
        for dup in sorted({n for n in names if names.count(n) > 1}):
            errors.append((("route", key), f"name '{dup}' appears more than once"))
    n = vehicle.n_axles
    for key in ("count", "tread_depth", "tread_width", "diameter"):
        if getattr(block.tyres, key) is not None:
            _per_axle(getattr(block.tyres, key), n, ("route", "tyres", key), errors)
    for key in ("drive_split", "brake_split"):
        split = getattr(block.longitudinal, key)
        if split is not None and (len(split) != n or abs(sum(split) - 1.0) > SHARE_TOL):
            errors.append((("route", "longitudinal", key), f"needs {n} shares summing to 1 (got {split})"))
    cases, case_errors = loadcases.resolve(block, vehicle)
    errors += [(("route",) + loc, msg) for loc, msg in case_errors]
    study_dir = study.folder
    routes = []
    for i, r in enumerate(block.routes):
        try:
            routes.append(build(r, block.profile, study_dir))
        except RouteError as exc:
            errors.append((("route", "routes", i) + tuple(int(p) if p.isdigit() else p for p in exc.where.split(".") if p), exc.message))
    if errors:
        return errors
    _BUILT.clear()
    _BUILT[(block.model_dump_json(), str(study_dir))] = tuple(routes)
    routes = drivable(routes, block, [lc.vehicle for lc in cases])
    for i, r in enumerate(routes):
        if r.n > 200_000:
            errors.append((("route", "routes", i, "step"), f"{r.n} stations, more than 200000"))
            continue
        for lc in cases:
            errors += hold_check(r, i, lc, block.friction_limit, block.longitudinal)
    return errors[:10]


def hold_check(route, i, lc, friction_limit, longitudinal=None):
    """The curve the vehicle cannot hold at the route's speed: above the friction limit or the critical speed."""
    lat = route.speed**2 * np.abs(route.curvature)
    bad = np.flatnonzero(lat > friction_limit * GRAVITY)
    where = ("route", "routes", i)
    if bad.size:
        k = int(bad[0])
        return [(where, f"load case {lc.name}: station {k} at {route.s[k]:.1f} m, curvature {route.curvature[k]:.4g} 1/m "
                 f"(radius {1 / abs(route.curvature[k]):.4g} m): {lat[k]:.4g} m/s^2 at {route.speed[k] * 3.6:.4g} km/h "
                 f"is beyond the friction limit {friction_limit:g} g; the vehicle cannot hold this curve")]
    from models.vehicle import lift_axles

    lifted = [a.name for a in lc.vehicle.axles if a.load == 0]  # a load case's lifted axles: checked without them
    vehicle = lift_axles(lc.vehicle, lifted) if lifted else lc.vehicle
    setup = vehicle.tyre_setup()
    if vehicle.cg_height > 0:  # the contract of the core (optim.study): a wheel lifting means no steady state
        # the load transfer follows the side force in the road plane, a crossfall's share of the weight included
        side = np.abs(route.speed**2 * route.curvature + GRAVITY * route.crossfall) / np.sqrt(1.0 + route.crossfall**2)
        lift = lift_margins(vehicle, side)
        bad = np.flatnonzero(~(lift > 0))
        if bad.size:
            k = int(bad[0])
            return [(where, f"load case {lc.name}: station {k} at {route.s[k]:.1f} m, curvature {route.curvature[k]:.4g} 1/m "
                     f"at {route.speed[k] * 3.6:.1f} km/h: {side[k]:.2f} m/s^2 in the road plane "
                     f"{'rolls the vehicle over (static roll model, ' if setup.roll is not None else 'lifts an inner wheel ('}cg_height "
                     f"{lc.vehicle.cg_height:g} m); no steady state, the vehicle cannot hold this curve")]
    if not setup.closed_form:
        import casadi as ca

        from models.route import param_args
        from optim.routes.newton import station_values

        # the axles on the road, as the setup: a lifted axle has no tyre forces to balance
        data = duty.axle_data(LongitudinalSpec(), vehicle)
        out = station_values(setup, vehicle.n_axles,
                             param_args(vehicle.params(), ca.DM(data.longitudinal_stiffness), ca.DM(data.drive_split),
                                        ca.DM(data.brake_split), 0.0),
                             [route.curvature[None], route.speed[None], route.acceleration[None],
                              route.crossfall[None], route.grade[None]])
        residual = np.array(out["residual"]).ravel()
        bad = np.flatnonzero(~(residual < RESIDUAL_TOL))
        if bad.size:
            k = int(bad[0])
            model = "the saturating tyres find" if not setup.all_linear else "the exact kinematics finds"
            steer = np.degrees(np.abs(np.array(out["steer"]).ravel()[k]))
            return [(where, f"load case {lc.name}: station {k} at {route.s[k]:.1f} m, curvature {route.curvature[k]:.4g} 1/m "
                     f"(radius {1 / abs(route.curvature[k]):.1f} m) at {route.speed[k] * 3.6:.1f} km/h: {model} no steady "
                     f"state (residual {residual[k]:.2g}, steering input near {steer:.0f} deg); the vehicle cannot hold this curve")]
    v_crit = critical_speed_value(lc.vehicle.params())
    fast = np.flatnonzero((route.speed >= v_crit) & (route.curvature != 0))
    if fast.size:
        k = int(fast[0])
        return [(where, f"load case {lc.name}: station {k} at {route.s[k]:.1f} m, curvature {route.curvature[k]:.4g} 1/m: "
                 f"{route.speed[k] * 3.6:.1f} km/h is at or above the critical speed {v_crit * 3.6:.1f} km/h: no steady state")]
    return route_refusal(route, i, lc, longitudinal)


def lift_margins(vehicle, lateral_acceleration):
    """``models.axles.lift_margin`` (smallest inner-side load over its static share; <= 0: a wheel lifts) per station."""
    import casadi as ca

    from models.axles import lift_margin

    a_y = ca.SX.sym("a_y")
    f = ca.Function("lift", [a_y], [lift_margin(vehicle.params(), vehicle.tyre_setup(), a_y)])
    a = np.abs(np.asarray(lateral_acceleration, float))
    return np.array(f.map(a.size)(a[None, :])).ravel()


# ---------------------------------------------------------------- results
@dataclass(frozen=True)
class RouteEntry(Section):
    """results.json ``route`` is a list of these: one route x load case at the main design (SI; per axle in ``axles``).

    ``extra``: what the stage adds beyond these fields (kept in results.json, after them).
    """

    route: str
    load_case: str
    route_share: float
    load_case_share: float
    distance: float  # m
    axles: list  # per axle: friction work, wear, rubber loss, tread life, ...
    first_worn_axle: str
    first_worn_km: float
    design: str  # which design: duty_optimum or baseline
    baseline: dict  # the same at the baseline design (short)
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class RouteDutyCycle(Section):
    """results.json ``route_duty_cycle``: the duty cycle's designs, objectives, solvers, tread life and verdict."""

    measure: str
    aggregate: str
    routes: list
    load_cases: list
    designs: dict  # name -> label -> value (SI)
    objective: dict  # name -> duty-cycle objective
    solver: dict | None
    tread_life_solver: dict | None
    abrasion_mg_per_kJ: dict
    tyres: dict
    first_worn: dict
    duty_cycle_life: dict
    global_check: dict | None = None  # with route.global_check
    bound: dict | None = None  # the convex bound at the main design (optim.bound.route_bound), beside its objective
    scan: dict | None = None  # one design variable: the duty-cycle objective over its bounds
    verdict: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    OPTIONAL = ("global_check", "bound", "scan")


SECTION = RouteEntry  # results.json's ``route`` is a list of them (optim.stages.section_type)


# ---------------------------------------------------------------- run
def run(study, core, ctx) -> StageResult:
    block: RouteBlockSpec = study.block(KEY)
    vehicle = study.vehicle
    cases, _ = loadcases.resolve(block, vehicle)
    routes = drivable(routes_of(block, study.folder), block, [c.vehicle for c in cases])
    measure = block.objective.measure or study.objective.measure
    prob = duty.build(study, routes, cases, block, measure, study.objective.axles)
    designs = {"baseline": prob.x0 if not study.variables else _baseline(study)}
    solution = life_solution = None
    if study.variables and block.optimise:
        from optim.problem import build_problem

        duty.add_study_constraints(prob, build_problem(study))
        starts = block.multistart if block.multistart is not None else (0 if len(study.variables) == 1 else 8)
        seed = ctx.options.seed or 0
        solution = duty.multistart(prob, starts, seed, study.solver) if starts else duty.solve(prob, study.solver)
        designs["duty_optimum"] = np.array(solution["x"])
        # the fleet's question: the design that keeps the first tyres longest (max over axles of the wear-out rate)
        life_prob = duty.build(study, routes, cases, block, "max_axle", study.objective.axles, _tread_masses(block, vehicle))
        duty.add_study_constraints(life_prob, build_problem(study))
        life_solution = duty.multistart(life_prob, starts, seed, study.solver) if starts else duty.solve(life_prob, study.solver)
        if life_solution["success"]:
            designs["tread_life_optimum"] = np.array(life_solution["x"])
    # the core's optimum is the circle's under a speed kind; under kind route it is the study vehicle's on these routes
    circle = core.optimum.design if core.optimum is not None and not _core_is_route(study) else None
    if circle and block.compare_circle:
        designs["circle_optimum"] = np.array([circle[v.label] for v in study.variables])
    tyres = _tyres(block, vehicle)
    evaluated = {name: _entries(prob, x, routes, cases, vehicle, block, tyres) for name, x in designs.items()}
    main = "duty_optimum" if "duty_optimum" in designs else "baseline"
    _STATIONS.clear()
    shares = low_speed_shares(prob, designs[main], routes, cases, block, study)
    entries = [dict(e, design=main, baseline=_short(b), low_speed_share=shares[(e["route"], e["load_case"])],
                    kinematics=vehicle.kinematics)
               for e, b in zip(evaluated[main], evaluated["baseline"])]
    if vehicle.model == "two_track":  # each axle's outer and inner wheels (optim.routes.wheels)
        wheels = wheel_work(prob, designs[main], routes, cases, block, study)
        entries = [dict(e, wheel_friction_work=wheels[(e["route"], e["load_case"])]) for e in entries]
    labels = [v.label for v in study.variables]
    summary = {
        "measure": measure,
        "aggregate": block.objective.aggregate,
        "routes": [{"name": r.name, "share": r.share, "source": r.source, "distance": r.distance, "stations": r.n,
                    "has_map": r.x is not None, "info": _jsonable(r.info)} for r in routes],
        "load_cases": [{"name": c.name, "share": c.share, "mass": c.vehicle.mass, "yaw_inertia": c.vehicle.yaw_inertia,
                        "loads": [a.load for a in c.vehicle.axles], "note": c.note} for c in cases],
        "designs": {k: dict(zip(labels, np.asarray(x, float).tolist())) for k, x in designs.items()},
        "objective": {k: prob.objective_value(x) for k, x in designs.items()},
        "solver": solution,
        "tread_life_solver": life_solution if solution is not None else None,
        "abrasion_mg_per_kJ": {**block.abrasion.model_dump(), **asdict(block.abrasion.resolved())},
        "tyres": {**{k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in tyres.items()}, "axles": vehicle.axle_names},
        "first_worn": {k: _first_worn(v) for k, v in evaluated.items()},
        "duty_cycle_life": {k: _duty_life(v, vehicle.axle_names) for k, v in evaluated.items()},
    }
    if not vehicle.tyre_setup().closed_form:  # Newton-solved stations: each design's largest residual (of M g)
        summary["station_residual"] = {k: float(prob.residual_function()(np.asarray(x, float))) for k, x in designs.items()}
    if study.variables:  # the lock at each design on every station (the duty IPOPT holds only the core's maneuver to it)
        summary["steering_lock"] = {k: _lock_refusals(study, routes, cases, x, block.longitudinal)
                                    for k, x in designs.items() if k != "baseline"}
    if solution is not None and block.global_check:
        from optim.routes.global_check import tpe_check

        summary["global_check"] = tpe_check(prob, solution, block.global_check, ctx.options.seed or 0, study.solver, labels)
    summary["bound"] = _bound(study, routes, cases, block, measure, designs[main], prob.objective_value(designs[main]), main)
    if vehicle.kinematics == "exact":  # the bound is built on the small-angle model (optim.bound)
        summary["bound"].update(kinematics="small_angle", study_kinematics="exact", applies=False)
    grid_scan = _grid_scan(prob, study.variables[0]) if len(study.variables) == 1 else None
    if grid_scan is not None:
        summary["scan"] = _scan(prob, study, designs, grid_scan)
    summary["verdict"] = _verdict(prob, study, core, designs, cases, vehicle, block, grid_scan)
    figures = _station_files(prob, designs[main], routes, cases, block, study)
    figures.update(_figures(prob, designs[main], routes, cases, block, study, evaluated[main], main))
    if "scan" in summary:
        from optim.routes import plots
        from optim.variables import KINDS as VARIABLE_KINDS

        circle_scan = None if _core_is_route(study) or core.scan is None else core.scan.to_dict()  # under kind route the core's scan is this one
        label = study.variables[0].label
        duty_opt = (float(designs["duty_optimum"][0]), summary["objective"]["duty_optimum"]) if "duty_optimum" in designs else None
        circle_opt = ((core.optimum.design[label], core.optimum.objective)
                      if circle_scan is not None and core.optimum is not None and label in core.optimum.design else None)
        figures["route_duty_cycle_scan.png"] = plots.duty_scan(
            summary["scan"], circle_scan, f"{study.name}: duty cycle" + ("" if circle_scan is None else " against the circle"),
            unit=VARIABLE_KINDS[study.variables[0].kind].UNIT, duty_opt=duty_opt, circle_opt=circle_opt)
    return StageResult(KEY, data=[RouteEntry.from_dict(e) for e in entries], markdown=markdown(entries, summary, study),
                       lead=lead(summary, study),
                       figures=figures, sections={"route_duty_cycle": RouteDutyCycle.from_dict(summary)})


SCAN_POINTS = 201


def _bound(study, routes, cases, block, measure, x, objective, design, time_limit=None, longitudinal=True):
    """The convex bound (``optim.bound.route_bound``) for the load cases' vehicles at design x, beside its objective.
    ``time_limit`` [s]: the solver's (default: the bound block's ``timeout_s``, else its default); reached, the
    status says so and no bound is given.

    Under a physical measure each axle's longitudinal friction work at x (traction, braking, rolling
    resistance, grade: on the linear small-angle model the steering does not change it) is a constant
    of the program (``longitudinal=False``: left out, for an objective of lateral friction work only, as the
    core's under kind route). ``basis``: the bound's model, and whether it bounds the study's objective (not where
    the stations are Newton-solved: saturating tyres, the exact kinematics or the two-track model)."""
    from models.vehicle import VehicleParams
    from optim.bound import SOLVER, BoundSpec, TimeLimit, route_bound, steerable_axles
    from optim.design import design_function

    vehicles = []
    for lc in cases:
        xs, C, s, load = design_function(lc.vehicle, study.variables)(np.asarray(x, float))
        base = lc.vehicle.params()
        vehicles.append((lc.name, lc.share, VehicleParams(x=xs, cornering_stiffness=C, steer=s, load=load, mass=base.mass,
                                                          yaw_inertia=base.yaw_inertia, reference_load=base.reference_load)))
    steerable = steerable_axles(study.vehicle, study.variables)
    if time_limit is None:
        time_limit = (study.block("bound") or BoundSpec()).timeout_s
    offsets = None
    if MEASURES[measure].BASIS != "index" and longitudinal:
        offsets = {lc.name: _longitudinal_per_m(study, routes, lc, block, x) for lc in cases}
    try:
        res = route_bound(vehicles, routes, steerable, measure, block.objective.aggregate, study.objective.axles,
                          [study.vehicle.axle_names[i] for i in steerable], scale=objective, objective=study.objective,
                          offsets=offsets, time_limit=time_limit)
    except TimeLimit as exc:
        return {"measure": measure, "status": "stopped at its time limit", "solver": SOLVER, "design": design,
                "objective": objective, "stopped": Stopped(exc.time_limit, 0, 1, "convex programs").to_dict()}
    gap = 100 * (objective / res.fun - 1) if res.fun > 0 else None  # no cornering wear on the routes: no gap to state
    return {**res.to_dict(), "design": design, "objective": objective, "gap_percent": gap,
            "basis": _bound_basis(study.vehicle, measure), "longitudinal_work": offsets is not None}


def _longitudinal_per_m(study, routes, lc, block, x) -> list:
    """Each axle's longitudinal friction work per metre of load case ``lc``'s routes at design x [J/m]."""
    import casadi as ca

    data = duty.axle_data(block.longitudinal, lc.vehicle)
    total_share = sum(r.share for r in routes)
    d = ca.DM(np.asarray(x, float).reshape(-1, 1)) if len(x) else ca.DM(0, 1)
    work = sum(r.share / total_share / r.distance
               * np.array(duty.route_totals(lc.vehicle, study.variables, r, data, d)["longitudinal_work"], float).ravel()
               for r in routes)
    return np.asarray(work, float).tolist()


def _bound_basis(vehicle, measure) -> dict:
    """What the route bound is built on and whether it bounds the study's objective (with the reason where not)."""
    setup = vehicle.tyre_setup()
    out = {"tyre_model": "linear", "kinematics": "small_angle", "measure": measure,
           "measure_basis": MEASURES[measure].BASIS, "applies": bool(setup.closed_form)}
    if not setup.all_linear:
        out["reason"] = ("the study's tyres saturate: its slip angles are not affine in the steering, so its friction "
                         "work is not convex in it")
    elif setup.exact:
        out["reason"] = "the study runs on the exact kinematics" + (" (two-track model)" if setup.two_track else "")
    return out


def _lock_refusals(study, routes, cases, x, longitudinal=None) -> list:
    """Each route x load case whose first station needs more steer than a lock at design x (messages; [] drivable)."""
    from types import SimpleNamespace

    from optim.design import vehicle_at

    out = []
    for i, r in enumerate(routes):
        for lc in cases:
            at = SimpleNamespace(name=lc.name, vehicle=vehicle_at(lc.vehicle, study.variables, np.asarray(x, float)))
            # the traction where the duty cycle puts it: the load case's drive split (optim.routes.duty.axle_data)
            drive = route_drive(lc.vehicle, longitudinal)
            out += [message for _, message in route_refusal(r, i, at, drive=drive)]
    return out


def _core_is_route(study) -> bool:
    from models.maneuvers import KINDS

    return KINDS[study.maneuver.kind].STATIONS


def _grid_scan(prob, var):
    """(grid, objective, steady) of the duty cycle over the one variable's bounds: evaluated once, read by the
    scan and the verdict (each station solved at SCAN_POINTS designs is most of the stage's time)."""
    grid = np.linspace(*var.bounds, SCAN_POINTS)
    values = np.array(prob.functions()[0].map(SCAN_POINTS)(grid[None, :])).ravel()
    return grid, values, steady_points(prob, grid)  # steady: every station keeps its steady state


def _scan(prob, study, designs, grid_scan):
    """The duty-cycle objective on a grid over the one variable's bounds: brute-force evidence for IPOPT's optimum."""
    var = study.variables[0]
    grid, values, steady = grid_scan
    feasible = np.ones(SCAN_POINTS, bool)
    import casadi as ca

    for expr, lo, hi, _ in prob.constraints:  # the study's handling constraints, as IPOPT sees them
        g = np.array(ca.Function("g", [prob.d], [expr]).map(SCAN_POINTS)(grid[None, :])).reshape(-1, SCAN_POINTS)
        feasible &= np.all((g >= lo - 1e-9) & (g <= hi + 1e-9), axis=0)
    feasible &= steady
    best = int(np.argmin(np.where(feasible, values, np.inf)))
    out = {"variable": var.label, "grid": grid.tolist(), "objective": values.tolist(), "feasible": feasible.tolist(),
           "grid_best": float(grid[best]), "grid_best_objective": float(values[best])}
    if not steady.all():
        out["without_steady_state"] = [float(g) for g in grid[~steady]]
    if "duty_optimum" in designs:
        out["ipopt_at_or_below_grid"] = bool(prob.objective_value(designs["duty_optimum"]) <= values[best] * (1 + 1e-9))
    return out


def steady_points(prob, grid) -> np.ndarray:
    """Which designs of the one-variable ``grid`` keep a steady state at every station (residual below RESIDUAL_TOL)."""
    residual = np.array(prob.residual_function().map(grid.size)(np.asarray(grid, float)[None, :])).ravel()
    return residual < RESIDUAL_TOL


def _verdict(prob, study, core, designs, cases, vehicle, block, grid_scan):
    """Does the circle's finding survive the duty cycle? Worst axle at the baseline, and the optimum's place."""
    names = vehicle.axle_names
    out = {}
    core_is_circle = not _core_is_route(study)  # under kind route the core's results are these routes', not a circle's
    circle = core.baseline.axle_wear if core_is_circle else None
    if circle:
        out["circle_worst_axle"] = names[int(np.argmax(circle))]
    tot = prob.totals_at(designs["baseline"], vehicle.n_axles)
    per_m = sum(lc.share * r_share * tot[(r_name, lc.name)]["wear"] / dist
                for lc in cases for (r_name, r_share, dist) in prob.route_shares)
    out["duty_worst_axle"] = names[int(np.argmax(per_m))]
    out["duty_wear_per_m_baseline"] = per_m.tolist()
    if "duty_optimum" in designs and "circle_optimum" in designs:
        lo, hi = prob.lower, prob.upper
        x_d, x_c, x_b = designs["duty_optimum"], designs["circle_optimum"], designs["baseline"]
        inside = lambda x: bool(np.all((x > lo + 1e-6 * (hi - lo)) & (x < hi - 1e-6 * (hi - lo))))  # noqa: E731
        out["duty_optimum_interior"] = inside(x_d)
        out["circle_optimum_interior"] = inside(x_c)
        out["same_direction_as_circle"] = bool(np.all(np.sign(x_d - x_b) == np.sign(x_c - x_b)))
        out["circle_optimum_extra_percent"] = 100 * (prob.objective_value(x_c) / prob.objective_value(x_d) - 1)
    core_scan = core.scan if core_is_circle else None
    if core_scan and len(study.variables) == 1 and core_scan.variable == study.variables[0].label:
        _, duty_values, steady = grid_scan
        duty_values = duty_values[steady]  # designs that lose a station's steady state have no wear to compare
        circle_values = np.asarray(core_scan.objective, float)
        if duty_values.size and duty_values.min() > 0 and circle_values.min() > 0:  # a route without curves has no cornering wear to spread
            out["circle_spread_percent"] = float(100 * (circle_values.max() / circle_values.min() - 1))
            out["duty_spread_percent"] = float(100 * (duty_values.max() / duty_values.min() - 1))
    return out


def _baseline(study):
    from optim.design import baseline_values

    return baseline_values(study.vehicle, study.variables)


def _tread_masses(block, vehicle):
    t = _tyres(block, vehicle)
    return tread_mass(t["count"], t["tread_depth"], t["tread_width"], t["diameter"], t["density"])


FALLBACK_SIZE = tread.FALLBACK_SIZE


def _tyres(block, vehicle):
    """Per-axle tread geometry: the study's values, else the axle's tyre file, else the estimates (``optim.tread``)."""
    return tread.geometry(block.tyres, vehicle)


def _tread_sizes(t) -> str:
    """One sentence: each axle's tread width and diameter and where they came from."""
    groups: dict[str, list[str]] = {}  # axles with the same size and source share one entry
    for a, w, d, wf, df in zip(t["axles"], t["tread_width"], t["diameter"], t["tread_width_from"], t["diameter_from"]):
        groups.setdefault(f"{w:.4g} x {d:.5g} m ({wf if wf == df else wf + ', ' + df})", []).append(a)
    return "Tread width x diameter: " + "; ".join(f"{', '.join(axles)} {size}" for size, axles in groups.items()) + "."


def _entries(prob, x, routes, cases, vehicle, block, tyres):
    totals = prob.totals_at(x, vehicle.n_axles)
    ab = block.abrasion.resolved()
    out = []
    for r in routes:
        for lc in cases:
            t = totals[(r.name, lc.name)]
            work = t["lateral_work"] + t["longitudinal_work"]
            per_km = work / r.distance * 1000.0
            life = {k: tread_life_km(per_km, c, tyres["count"], tyres["tread_depth"], tyres["tread_width"],
                                     tyres["diameter"], tyres["density"])
                    for k, c in (("central", ab.coefficient_mg_per_kJ), ("low_abrasion", ab.low_mg_per_kJ),
                                 ("high_abrasion", ab.high_mg_per_kJ))}
            axles = []
            for i, a in enumerate(lc.vehicle.axles):
                axles.append({
                    "name": a.name,
                    "friction_work": float(work[i]),
                    "lateral_friction_work": float(t["lateral_work"][i]),
                    "longitudinal_friction_work": float(t["longitudinal_work"][i]),
                    "friction_work_per_km": float(per_km[i]),
                    "friction_work_per_km_per_tyre": float(per_km[i] / tyres["count"][i]),
                    "wear": float(t["wear"][i]),
                    "rubber_loss_g_per_1000km": float(rubber_loss_per_km(per_km[i], ab.coefficient_mg_per_kJ) * 1e6),
                    "rubber_loss_g_per_1000km_range": [float(rubber_loss_per_km(per_km[i], c) * 1e6)
                                                        for c in (ab.low_mg_per_kJ, ab.high_mg_per_kJ)],
                    "tread_mass_kg": float(tread_mass(tyres["count"][i], tyres["tread_depth"][i], tyres["tread_width"][i],
                                                      tyres["diameter"][i], tyres["density"])),
                    "tread_life_km": _finite(life["central"][i]),
                    "tread_life_km_range": [_finite(life["high_abrasion"][i]), _finite(life["low_abrasion"][i])],
                })
            first = min(range(len(axles)), key=lambda i: life["central"][i])
            out.append({"route": r.name, "load_case": lc.name, "route_share": r.share, "load_case_share": lc.share,
                        "distance": r.distance, "axles": axles,
                        "first_worn_axle": axles[first]["name"], "first_worn_km": axles[first]["tread_life_km"]})
    return out


def _finite(v):
    return float(v) if np.isfinite(v) else None  # None: no friction work, the tread never wears here


def _short(entry):
    return {"axles": [{k: a[k] for k in ("name", "friction_work", "wear", "rubber_loss_g_per_1000km", "tread_life_km")}
                      for a in entry["axles"]], "first_worn_axle": entry["first_worn_axle"], "first_worn_km": entry["first_worn_km"]}


def _first_worn(entries):
    return [{"route": e["route"], "load_case": e["load_case"], "axle": e["first_worn_axle"], "km": e["first_worn_km"]} for e in entries]


def _duty_life(entries, names):
    """Over the whole duty cycle (route and load-case shares of distance): per-axle friction work and tread life."""
    work = sum(e["route_share"] * e["load_case_share"] * np.array([a["friction_work_per_km"] for a in e["axles"]]) for e in entries)
    life = sum(e["route_share"] * e["load_case_share"] / np.array([a["tread_life_km"] or np.inf for a in e["axles"]]) for e in entries)
    life_km = [float(1.0 / v) if v > 0 else None for v in life]  # wear rates add: 1/life is per km
    band = [[float(1.0 / v) if v > 0 else None for v in
             sum(e["route_share"] * e["load_case_share"] / np.array([a["tread_life_km_range"][j] or np.inf for a in e["axles"]])
                 for e in entries)] for j in (0, 1)]
    first = int(np.argmax(life))
    return {"friction_work_per_km": work.tolist(), "tread_life_km": life_km, "first_worn_axle": names[first],
            "first_worn_km": life_km[first], "axles": list(names),
            "tread_life_km_range": [list(pair) for pair in zip(*band)]}


def lead(summary, study) -> str:
    """The report's first lines: tread life per axle over the duty cycle and the first tyres to replace
    (``optim.life``), then the duty cycle's answer (the question of a route study is the duty cycle): the
    design of least wear, its first tyres to replace against the baseline's, and the design that keeps
    them longest. Both read ``duty_cycle_life``, so they name the same tyres and distances."""
    from optim import life

    t, lives = summary["tyres"], summary["duty_cycle_life"]
    kg = tread_mass(1.0, np.array(t["tread_depth"]), np.array(t["tread_width"]), np.array(t["diameter"]), t["density"])
    designs = {}
    for k in (k for k in ("duty_optimum", "tread_life_optimum", "circle_optimum", "baseline") if k in lives):
        d = lives[k]
        designs[k.replace("_", " ")] = [
            life.AxleLife(a, float(n), float(w) / 1000.0 / n, float(m), km, list(band))
            for a, n, w, m, km, band in zip(d["axles"], t["count"], d["friction_work_per_km"], kg, d["tread_life_km"],
                                            d["tread_life_km_range"])]
    basis = ("Basis: lateral and longitudinal friction work over the duty cycle (routes and load cases by their shares "
             "of distance).")
    text = life.lead(designs, study.block(KEY).abrasion.resolved(), is_heavy(study.vehicle), basis)
    d, f = summary["designs"], summary["objective"]
    if "duty_optimum" not in d:
        return text
    what = "worst-axle" if summary["measure"] == "max_axle" else "total"
    design = "; ".join(f"**{k} = {v:.4f}** (original {d['baseline'][k]:.4f})" for k, v in d["duty_optimum"].items())
    pct = 100.0 * (f["duty_optimum"] / f["baseline"] - 1.0) if f["baseline"] else float("nan")

    def first(name):
        x = lives[name]
        return f"{x['first_worn_axle']}'s, after {x['first_worn_km']:,.0f} km" if x.get("first_worn_km") else "none"

    answer = (f"**Over the duty cycle** ({', '.join(r['name'] for r in summary['routes'])}; load cases "
              f"{', '.join(c['name'] for c in summary['load_cases'])}) the least {what} wear is at {design}: "
              f"{f['baseline']:.5g} -> {f['duty_optimum']:.5g} J/m ({pct:+.2f} %). Its first tyres to replace are "
              f"{first('duty_optimum')} (at the baseline: {first('baseline')})")
    if "tread_life_optimum" in d and lives["tread_life_optimum"].get("first_worn_km"):
        answer += ("; the design that keeps the first tyres longest, "
                   + ", ".join(f"{k} = {v:.4f}" for k, v in d["tread_life_optimum"].items())
                   + f", replaces them after {lives['tread_life_optimum']['first_worn_km']:,.0f} km")
    answer += "."
    if "circle_optimum" in d:
        answer += (f" The optimum below is the core maneuver's (the circle's), not the duty cycle's: over the duty cycle "
                   f"it wears {100 * (f['circle_optimum'] / f['duty_optimum'] - 1):.2f} % more.")
    return f"{text}\n\n{answer}"


def _jsonable(info):
    return json.loads(json.dumps(info, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


LOW_RADIUS = 15.0  # m: stations tighter than this ...
LOW_SPEED = 20.0 / 3.6  # m/s: ... or slower than this are where the small-angle model is least true (docs/kinematics.md)


def low_speed_shares(prob, x, routes, cases, block, study) -> dict:
    """(route, load case) -> the share of the friction work (lateral and longitudinal, all axles) done at
    stations of radius below LOW_RADIUS and at stations below LOW_SPEED, at design x."""
    out = {}
    for r in routes:
        for lc in cases:
            st = station_values(prob, x, r, lc, block, study)
            work = (st["lateral_work"] + st["longitudinal_work"]).sum(axis=0) * r.ds
            total = float(work.sum())
            tight = np.abs(r.curvature) > 1.0 / LOW_RADIUS
            slow = r.speed < LOW_SPEED
            out[(r.name, lc.name)] = {
                "radius_below_15_m": float(work[tight].sum() / total) if total > 0 else 0.0,
                "speed_below_20_kmh": float(work[slow].sum() / total) if total > 0 else 0.0,
                "distance_share_radius_below_15_m": float(r.ds[tight].sum() / r.ds.sum()),
                "distance_share_speed_below_20_kmh": float(r.ds[slow].sum() / r.ds.sum()),
            }
    return out


def wheel_work(prob, x, routes, cases, block, study) -> dict:
    """(route, load case) -> per axle its outer and inner wheels' friction work over the route [J] at design x
    (two-track model; ``optim.routes.wheels``), with each side's per km."""
    from models.vehicle import VehicleParams
    from optim.design import design_function
    from optim.routes.wheels import KEYS, SIDES, side_work

    out = {}
    for r in routes:
        for lc in cases:
            xs, C, s, load = design_function(lc.vehicle, study.variables)(np.asarray(x, float))
            base = lc.vehicle.params()
            p = VehicleParams(x=xs, cornering_stiffness=C, steer=s, load=load, mass=base.mass,
                              yaw_inertia=base.yaw_inertia, reference_load=base.reference_load)
            drive = duty.axle_data(block.longitudinal, lc.vehicle).drive_split
            rows = side_work(lc.vehicle, p, drive, r, station_values(prob, x, r, lc, block, study))
            for row in rows:
                for side in SIDES:
                    row[side].update({f"{k}_per_km": row[side][k] / r.distance * 1000.0 for k in KEYS})
            out[(r.name, lc.name)] = rows
    return out


_STATIONS: dict = {}  # one run's station values, by design, route and load case (the shares, files and figures share them)


def station_values(prob, x, route, lc, block, study):
    """Per-station outputs of one route and load case at design x (numpy, n_axles x n)."""
    key = (id(prob), tuple(np.asarray(x, float).ravel().tolist()), route.name, lc.name)
    if key not in _STATIONS:
        _STATIONS[key] = _station_values(prob, x, route, lc, block, study)
    return _STATIONS[key]


def _station_values(prob, x, route, lc, block, study):
    import casadi as ca

    from models.route import param_args, stations_function
    from models.vehicle import VehicleParams
    from optim.design import design_function

    data = duty.axle_data(block.longitudinal, lc.vehicle)
    xs, C, s, load = design_function(lc.vehicle, study.variables)(np.asarray(x, float))
    base = lc.vehicle.params()
    p = VehicleParams(x=xs, cornering_stiffness=C, steer=s, load=load, mass=base.mass, yaw_inertia=base.yaw_inertia,
                      reference_load=base.reference_load)
    args = param_args(p, ca.DM(data.longitudinal_stiffness), ca.DM(data.drive_split), ca.DM(data.brake_split),
                      data.rolling_resistance)
    rows = [route.curvature[None], route.speed[None], route.acceleration[None], route.crossfall[None], route.grade[None]]
    setup = lc.vehicle.tyre_setup()
    if not setup.closed_form:  # Newton-solved stations, at speed (optim.routes.newton)
        from optim.routes.newton import station_values

        out = station_values(setup, lc.vehicle.n_axles, args, rows)
        del out["fast"]
        return out
    f = stations_function(lc.vehicle.n_axles, route.n, setup)
    return {k: np.array(v) for k, v in zip(f.name_out(), f(*args, *rows))}


def _station_files(prob, x, routes, cases, block, study) -> dict:
    import pyarrow as pa
    import pyarrow.parquet as pq

    files = {}
    for r in routes:
        for lc in cases:
            st = station_values(prob, x, r, lc, block, study)
            cols = {"s": r.s, "ds": r.ds, "curvature": r.curvature, "speed": r.speed, "acceleration": r.acceleration,
                    "crossfall": r.crossfall, "grade": r.grade}
            if r.x is not None:
                cols.update(x=r.x, y=r.y)
            cols.update(steer=st["steer"].ravel(), beta=st["beta"].ravel())
            for i, a in enumerate(lc.vehicle.axles):
                for k in ("slip_angles", "lateral_work", "longitudinal_work", "wear"):
                    cols[f"{k}_{a.name}"] = st[k][i]
            buf = io.BytesIO()
            pq.write_table(pa.table(cols), buf)
            files[f"route/{r.name}__{lc.name}.parquet"] = buf.getvalue()
    return files


# ---------------------------------------------------------------- report
def _figures(prob, x, routes, cases, block, study, entries, design) -> dict:
    from optim.routes import plots

    lc = cases[0]
    figs = {}
    for r in routes:
        st = station_values(prob, x, r, lc, block, study)
        rate = st["lateral_work"] + st["longitudinal_work"]  # J/m per axle
        names = lc.vehicle.axle_names
        if r.x is not None:
            plan = " - plan view integrated from the segments' curvature" if r.source == "segments" else ""
            figs[f"route_{r.name}_map.png"] = plots.route_map(r, rate.sum(axis=0), f"{study.name}: {r.name}, {lc.name} ({design}){plan}")
        figs[f"route_{r.name}_wear_rate.png"] = plots.wear_rate(r, rate, names, f"{study.name}: {r.name}, {lc.name} ({design})")
    figs["route_tread_life.png"] = plots.tread_life(entries, f"{study.name}: tread life per axle ({design})")
    return figs


def _global_check_note(g) -> str:
    verdict = ("agrees with IPOPT's optimum" if g["agrees"] else
               f"**disagrees**: it is {100 * g['relative_gap']:.3g} % below IPOPT's optimum, which is therefore only local")
    return (f"Global check (optuna TPE, {g['trials']} trials, seed {g['seed']}, {g['feasible_trials']} feasible; then IPOPT "
            f"from its best trial): best trial {g['best_trial']['objective']:.5g}, polished {g['polish']['objective']:.5g} "
            f"({g['polish']['status']}) against IPOPT's {g['ipopt_objective']:.5g} J/m; relative gap "
            f"{100 * g['relative_gap']:.2g} %, designs {g['design_distance']:.3g} apart: the global search {verdict}.")


def _widened_text(r) -> str:
    w = r["info"]["min_radius"]
    return (f"**{r['name']}** follows the tightest path the vehicle can drive (`route.min_radius: vehicle`) where its "
            f"centre line is sharper than the steering lock allows: {w['stations']} stations, "
            f"{w['distance_before']:.1f} m of centre line driven as {w['distance_after']:.1f} m "
            f"({100 * w['share_of_distance']:.2f} % of the route's distance), radii widened by up to "
            f"{w['largest_radius_change']:.2f} m (the sharpest from {w['smallest_radius_before']:.2f} m to "
            f"{w['smallest_radius_after']:.2f} m).")


def markdown(entries, summary, study) -> str:
    parts = ["## Wear on real routes: duty cycle, load cases, tread life"]
    routes = summary["routes"]
    parts.append("Routes: " + "; ".join(f"**{r['name']}** ({r['source']}, {r['distance'] / 1000:.2f} km, {r['stations']} stations, "
                                         f"share {r['share']:g})" for r in routes) + ".")
    parts += [_widened_text(r) for r in routes if r["info"].get("min_radius", {}).get("stations")]
    for k, messages in summary.get("steering_lock", {}).items():
        if messages:
            parts.append(f"**Not drivable - {k}**: at this design a station needs more steer than a lock: "
                         + "; ".join(messages) + ".")
    for r in routes:
        cap, warn = r["info"].get("speed_capping"), r["info"].get("speed_warning")
        if cap:
            parts.append(f"**{r['name']}**: the data's speeds are capped by the profile's acceleration, braking and lateral "
                         f"limits: {100 * cap['stations_changed_share']:.1f} % of the stations lowered, by at most "
                         f"{cap['largest_reduction_kmh']:.1f} km/h ({cap['mean_reduction_kmh']:.2f} km/h on average).")
        if warn:
            parts.append(f"**Warning - {r['name']}**: its speeds are used as given (`speeds: data`) and exceed the profile's "
                         "limits: " + "; ".join(f"{k.replace('_', ' ')} up to {w['largest']:.2f} m/s^2 (limit {w['limit']:g}, "
                                                  f"{100 * w['stations_share']:.1f} % of the stations, first at {w['first_station_m']:.0f} m)"
                                                  for k, w in warn.items()) + ".")
    parts.append("Load cases: " + "; ".join(f"**{c['name']}** ({c['mass']:.0f} kg, share {c['share']:g})" for c in summary["load_cases"]) + ".")
    ab = summary["abrasion_mg_per_kJ"]
    parts.append(f"Rubber loss from friction work with an abrasion coefficient of {ab['coefficient_mg_per_kJ']:g} mg/kJ "
                 f"(range {ab['low_mg_per_kJ']:g}-{ab['high_mg_per_kJ']:g} mg/kJ; {ab['source']}; see docs/wear-measures.md). "
                 + (C1_NOTE + " " if is_heavy(study.vehicle) else "")
                 + _tread_sizes(summary["tyres"]))
    d = summary["designs"]
    if "duty_optimum" in d:
        sol = summary["solver"]
        rows = ["| design | " + " | ".join(d["baseline"]) + f" | duty-cycle objective ({summary['aggregate']}, {summary['measure']}) [J/m] "
                "| first tyres to replace, duty cycle |",
                "|---|" + "---|" * (len(d["baseline"]) + 2)]
        for k, vals in d.items():
            life = summary["duty_cycle_life"][k]
            km = f"{life['first_worn_axle']} after {life['first_worn_km']:,.0f} km" if life["first_worn_km"] else "never"
            rows.append(f"| {k} | " + " | ".join(f"{v:.4f}" for v in vals.values()) + f" | {summary['objective'][k]:.5g} | {km} |")
        multi = (f" Best of {sol['starts']} IPOPT starts (scrambled Sobol in the bounds), {sol['converged']} converged; "
                 f"their optima differ by at most {100 * sol['objective_spread']:.2g} % in the objective.") if "starts" in sol else ""
        lock_note = (f" Each locked axle's inner road-wheel angle is a constraint at the {sol['lock_stations']} distinct curved "
                     f"station{'s' if sol.get('lock_stations') != 1 else ''} that can come near its lock (every station is checked at the optimum; docs/routes.md)"
                     + (f": {' and '.join(k for k, m in summary.get('steering_lock', {}).items() if not m)} "
                        "need no more than the lock anywhere." if any(not m for m in summary.get("steering_lock", {}).values())
                        else ".") if sol.get("lock_stations") else "")
        life_note = (" `tread_life_optimum` is a second IPOPT solve that minimises the largest axle's friction work per kg "
                     "of usable tread, i.e. keeps the first tyres longest." if "tread_life_optimum" in d else "")
        derivatives = ("exact first and second derivatives through every station" if sol.get("hessian", "exact") == "exact"
                       else "exact gradients through every station, IPOPT's limited-memory Hessian")
        parts.append(f"IPOPT over the whole duty cycle ({derivatives}): {sol['status']}, "
                     f"{sol['iterations']} iterations.{multi}{lock_note}{life_note}\n\n" + "\n".join(rows))
        if "global_check" in summary:
            parts.append(_global_check_note(summary["global_check"]))
        if "circle_optimum" in d:
            f_d, f_c = summary["objective"]["duty_optimum"], summary["objective"]["circle_optimum"]
            parts.append(f"The circle's optimum costs {100 * (f_c / f_d - 1):.2f} % more on the duty cycle than the duty cycle's own optimum.")
        v = summary["verdict"]
        if "duty_optimum_interior" in v:
            labels = list(d["baseline"])
            moves = ", ".join(f"{k} {d['baseline'][k]:.4f} -> circle {d['circle_optimum'][k]:.4f}, duty cycle {d['duty_optimum'][k]:.4f}" for k in labels)
            parts.append(
                "**Does the circle's finding survive this duty cycle?** The paper concludes that a vehicle with two steered "
                "axles has an optimal steering relation between them. Over the duty cycle there is one too "
                f"({'inside' if v['duty_optimum_interior'] else 'at'} the bounds), "
                f"{'in the same direction from the baseline as' if v['same_direction_as_circle'] else 'in the opposite direction from'} "
                f"the circle's ({moves}"
                + ("" if v.get("circle_optimum_interior", True) else "; the circle's lies on a bound")
                + "); but it is not the circle's: the circle's optimum wears "
                f"{v['circle_optimum_extra_percent']:.1f} % more over the duty cycle. At the baseline the axle with the most Eq. 11 "
                f"wear per metre is {v['duty_worst_axle']} on the duty cycle and {v.get('circle_worst_axle', '?')} on the circle."
                + (f" Across the bounds the circle's objective changes by {v['circle_spread_percent']:.0f} %, the duty cycle's by "
                   f"{v['duty_spread_percent']:.0f} %." if v.get("duty_spread_percent") is not None else ""))
        if "tread_life_optimum" in d:
            lives = {k: summary["duty_cycle_life"][k] for k in ("baseline", "duty_optimum", "tread_life_optimum") if k in d}
            km = {k: v["first_worn_km"] for k, v in lives.items()}
            if all(km.values()):
                first = lives["duty_optimum"]["first_worn_axle"]
                counts = dict(zip(summary["tyres"]["axles"], summary["tyres"]["count"]))
                fewest = " (an axle with the fewest tyres)" if counts[first] == min(counts.values()) else ""
                shorter = km["duty_optimum"] < km["baseline"]
                parts.append(
                    ("**Least wear is not longest tyre life.** " if km["duty_optimum"] < 0.95 * km["baseline"] else "")
                    + "The Eq. 11 index weighs each axle's friction work by its load, not by how much tread its tyres carry. "
                    f"At the index's optimum the first tyres to replace are {first}'s{fewest}, after {km['duty_optimum']:,.0f} km "
                    f"({'shorter' if shorter else 'longer'} than the baseline's {km['baseline']:,.0f} km); the design that keeps the "
                    f"first tyres longest (tread_life_optimum) gets {km['tread_life_optimum']:,.0f} km.")
        if summary.get("bound") and "stopped" in summary["bound"]:
            parts.append(Stopped.from_dict(summary["bound"]["stopped"]).sentence("the convex bound's solver finished")
                         + " An unconverged iterate bounds nothing: no bound is reported.")
        elif summary.get("bound") and np.isfinite(summary["bound"]["fun"]):
            b = summary["bound"]
            unit = MEASURES[b["measure"]].UNIT.replace("N m", "J/m")  # the index per metre driven (S = 1 m)
            what = "Eq. 11 wear" if MEASURES[b["measure"]].BASIS == "index" else "objective (lateral and longitudinal friction work)"
            reason = (b.get("basis") or {}).get("reason") or "the routes are solved on the exact kinematics"
            parts.append(f"Convex bound (`optim.bound.route_bound`, cvxpy {b['solver']}, {b['status']}): if "
                         f"{', '.join(b['steerable'])} steered freely at each of the {b['stations']} stations of every route and "
                         f"load case, the duty cycle's {b['aggregate']} {b['measure']} {what} would be at least "
                         f"{b['fun']:.5g} {unit}; the fixed linkage of the {b['design']} ({b['objective']:.5g} {unit}) is "
                         + (f"{b['gap_percent']:.3g} % above it" if b["gap_percent"] is not None else "not above it (no cornering wear)")
                         + f" (equilibrium residual {b['equilibrium_residual']:.1e} of M g). "
                         "What active steering could still save on these routes, for these vehicles."
                         + (f" The bound is the linear small-angle model's and does not bound this objective: {reason} "
                            "(docs/wear-measures.md)." if b.get("applies") is False else ""))
        if "scan" in summary:
            sc = summary["scan"]
            verdict = "at or below" if sc.get("ipopt_at_or_below_grid") else "ABOVE"
            parts.append("![duty-cycle objective" + ("" if study.maneuver.kind == "route" else " and the circle's")
                         + " against the design variable](route_duty_cycle_scan.png)")
            parts.append(f"Brute force: the duty-cycle objective on {len(sc['grid'])} points of {sc['variable']} is lowest, among "
                         f"the points that meet the study's constraints, at {sc['grid_best']:.4f} ({sc['grid_best_objective']:.5g} J/m); "
                         f"IPOPT's optimum is {verdict} every such grid value.")
    rows = ["| route | load case | axle | friction work [kJ/km] | per tyre [kJ/km] | rubber loss [g/1000 km] | tread life [km] |",
            "|---|---|---|---|---|---|---|"]
    for e in entries:
        for a in e["axles"]:
            life = f"{a['tread_life_km']:,.0f}" if a["tread_life_km"] is not None else "no wear"
            rows.append(f"| {e['route']} | {e['load_case']} | {a['name']} | {a['friction_work_per_km'] / 1000:.3g} | "
                        f"{a['friction_work_per_km_per_tyre'] / 1000:.3g} | {a['rubber_loss_g_per_1000km']:.3g} | {life} |")
    parts.append("\n".join(rows))
    if any("wheel_friction_work" in e for e in entries):
        parts.append(_wheel_table(entries))
    worst = [f"- {e['route']}, {e['load_case']}: **{e['first_worn_axle']}** first, after "
             + (f"{e['first_worn_km']:,.0f} km" if e["first_worn_km"] is not None else "never") for e in entries]
    dl = summary["duty_cycle_life"][entries[0]["design"]]
    worst.append(f"- **the whole duty cycle** (shares of distance): **{dl['first_worn_axle']}** first, after "
                 + (f"{dl['first_worn_km']:,.0f} km" if dl["first_worn_km"] is not None else "never"))
    parts.append("![tread life per axle, route and load case](route_tread_life.png)")
    for r in routes:
        if r.get("has_map"):
            parts.append(f"![{r['name']}: the route coloured by friction work rate](route_{r['name']}_map.png)")
        parts.append(f"![{r['name']}: friction work rate per axle and speed against distance](route_{r['name']}_wear_rate.png)")
    parts.append(f"Which axle's tyres need replacing first ({entries[0]['design']}, central abrasion coefficient):\n" + "\n".join(worst))
    lost = [k for k, r in summary.get("station_residual", {}).items() if not r < RESIDUAL_TOL]
    if lost:
        parts.append(f"**No steady state at every station** for {', '.join(lost)}: some stations' equilibrium residual "
                     f"exceeds {RESIDUAL_TOL:g} of M g, so their wear is not a steady state's (results.json "
                     "`route_duty_cycle.station_residual`).")
    parts.append(_low_speed_text(entries, study))
    return "\n\n".join(parts)


def _wheel_table(entries) -> str:
    """Each axle's outer and inner wheels (two-track model): lateral and longitudinal friction work per km."""
    rows = ["| route | load case | axle | outer: lateral [kJ/km] | outer: longitudinal [kJ/km] (twin scrub) "
            "| inner: lateral [kJ/km] | inner: longitudinal [kJ/km] (twin scrub) |", "|---|---|---|---|---|---|---|"]
    for e in entries:
        for a in e["wheel_friction_work"]:
            o, i = a["outer"], a["inner"]
            rows.append(f"| {e['route']} | {e['load_case']} | {a['axle']} | {o['lateral_per_km'] / 1000:.3g} | "
                        f"{o['longitudinal_per_km'] / 1000:.3g} ({o['twin_scrub_per_km'] / 1000:.3g}) | "
                        f"{i['lateral_per_km'] / 1000:.3g} | {i['longitudinal_per_km'] / 1000:.3g} "
                        f"({i['twin_scrub_per_km'] / 1000:.3g}) |")
    return ("Per wheel (two-track model, the design above): each axle's wheels on the outer and on the inner side of "
            "the turns (docs/routes.md); the two sides sum to the axle's friction work.\n\n" + "\n".join(rows))


def _low_speed_text(entries, study) -> str:
    kin = study.vehicle.kinematics
    rows = ["| route | load case | friction work below 15 m radius | distance below 15 m | friction work below 20 km/h "
            "| distance below 20 km/h |", "|---|---|---|---|---|---|"]
    for e in entries:
        sh = e["low_speed_share"]
        rows.append(f"| {e['route']} | {e['load_case']} | {100 * sh['radius_below_15_m']:.1f} % | "
                    f"{100 * sh['distance_share_radius_below_15_m']:.1f} % | {100 * sh['speed_below_20_kmh']:.1f} % | "
                    f"{100 * sh['distance_share_speed_below_20_kmh']:.1f} % |")
    return (f"Where the friction work is done ({entries[0]['design']}, kinematics `{kin}`; docs/kinematics.md): the share "
            "of each route's friction work from its tight and its slow stations, beside their share of the distance.\n\n"
            + "\n".join(rows))
