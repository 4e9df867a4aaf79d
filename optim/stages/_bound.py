"""Stage ``bound``: the convex lower bound of a fixed-path study and the optimum's gap to it.

Study block: ``bound: {}`` or ``bound: {steerable: [front1, front2]}``. The
bound is computed for the optimum's vehicle (its geometry, tyres and loads;
the baseline's without a design block), so it bounds every fixed steering
relation of that vehicle. See ``optim._bound``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from optim import _plots as plots
from optim._bound import BoundResult, BoundSpec, TimeLimit, solve_bound, steerable_axles, validate
from optim._deadline import Deadline, Stopped
from optim.objectives import MEASURES
from optim.objectives import label as measure_label
from optim.problem import problem_of
from optim.results import Section, StageResult
from optim.routes._bound import duty_bound
from optim.routes._checks import routes_of
from optim.routes._loadcases import LoadCase

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.results import SolveResult
    from optim.schema import CoreSpec
    from optim.stages import RunContext
    from optim.study import Study

KEY = "bound"
BLOCK = BoundSpec
RESUMABLE = ("timeout_s",)  # a time limit says how long to work, not what: no part of the fingerprint


def applies(study: Study) -> bool:
    # the bound is the linear model's; a saturating study gets it, labelled so, in the Tyres section
    return study.block(KEY) is not None and study.vehicle.tyre_setup().all_linear


def _vehicle_of(study: Study, vehicle: Vehicle) -> Vehicle:
    """The study's Vehicle with the axle columns (x, stiffness, load, steer) of ``vehicle``."""
    axles = vehicle.axles
    return study.vehicle.with_axles(**{k: [getattr(a, k) for a in axles] for k in ("x", "cornering_stiffness", "load", "steer")})


def _relation(vehicle: Vehicle, steerable: list[int]) -> dict:
    """Constant steering relation s_j / s_ref of a fixed linkage (None where s_ref = 0)."""
    ref = vehicle.axles[steerable[0]].steer
    return {vehicle.axle_names[i]: (vehicle.axles[i].steer / ref if ref else None) for i in steerable[1:]}


@dataclass(frozen=True)
class BoundBasis(Section):
    """The model the bound is built on, against the study's, when they differ (the exact kinematics)."""

    kinematics: str  # the bound's: "small_angle"
    study_kinematics: str  # the study's
    applies: bool  # does it bound the study's objective?
    reason: str


# the relations below stay maps (axle name -> steer ratio): their keys are the study's steered axles
@dataclass(frozen=True)
class BoundSection(Section):
    """results.json ``bound``: the convex lower bound and the gaps of the baseline (and optimum) to it [N m]."""

    measure: str
    vehicle: str  # whose geometry and tyres: "optimum" or "baseline"
    steerable: list[str]  # axle names
    status: str
    bound: float
    baseline_objective: float
    baseline_gap: float
    baseline_gap_percent: float
    relation_baseline: dict[str, float | None]  # axle name -> fixed steer ratio s_j / s_ref (None where s_ref = 0)
    solution: BoundResult
    optimum_objective: float | None = None  # these four with a design block
    gap: float | None = None
    gap_percent: float | None = None
    relation_optimum: dict[str, float | None] | None = None
    basis: BoundBasis | None = None  # on the exact kinematics: the bound's model and whether it certifies the study's optimum
    OPTIONAL = ("optimum_objective", "gap", "gap_percent", "relation_optimum", "basis")


SECTION = BoundSection


@dataclass(frozen=True)
class BoundStopped(Section):
    """results.json ``bound`` when the convex solver reached ``bound.timeout_s`` before converging: no bound."""

    measure: str
    status: str  # "stopped at its time limit"
    stopped: Stopped  # 0 of 1 convex programs finished
    solver: str


STOPPED = "stopped at its time limit"


def stopped_result(measure: str, timeout_s: float, solver: str) -> StageResult:
    """The stage's result when the solver reached its limit: said in results.json and the report, no number."""
    data = BoundStopped(measure, STOPPED, Stopped(timeout_s, 0, 1, "convex programs"), solver)
    text = ("## Convex lower bound\n\n" + data.stopped.sentence("the solver finished")
            + f" The convex solver (cvxpy {solver}) had not converged: an unconverged iterate bounds nothing, so no "
            "bound is reported. Raise `bound.timeout_s` to compute it.")
    return StageResult(KEY, data=data, markdown=text)


def basis_of(study: Study) -> BoundBasis | None:
    """The bound is built on the small-angle model: on the exact kinematics it does not bound the study's objective."""
    if study.vehicle.kinematics != "exact":
        return None
    return BoundBasis(kinematics="small_angle", study_kinematics="exact", applies=False,
                      reason="the bound is the small-angle model's; the study runs on the exact kinematics")


NOT_APPLIES = ("The bound is built on the small-angle model, the study on the exact kinematics: it does not certify the "
               "exact-kinematics optimum, and the gaps compare objectives of two models (docs/kinematics.md).")


def _route_run(study: Study, core: SolveResult, deadline: Deadline) -> StageResult:
    """Kind route: steering free at every station of the route block's routes (``optim._bound.route_bound``)."""

    found = core.optimum
    has_opt = found is not None
    x = [found.design[v.label] for v in study.variables] if found is not None else []
    objective = found.objective if found is not None else core.baseline.objective
    block = study.block("route")
    # the core's objective on the route counts lateral friction work only: so does its bound (the route section's
    # duty-cycle bound adds the longitudinal work)
    data = duty_bound(study, routes_of(block, study.folder), [LoadCase("study vehicle", 1.0, study.vehicle)], block,
                      study.objective.measure, x, objective, "optimum" if has_opt else "baseline", deadline.remaining(),
                      longitudinal=False).to_dict()
    if data["status"] == STOPPED:
        return stopped_result(data["measure"], study.block(KEY).timeout_s, data["solver"])

    what = "Eq. 11 wear" if MEASURES[data["measure"]].BASIS == "index" else "lateral friction work"
    gap = f"{data['gap_percent']:.3g} % above it" if data["gap_percent"] is not None else "not above it (no cornering wear)"
    text = ("## Convex lower bound\n\n"
            f"If {', '.join(data['steerable'])} steered freely at each of the route's {data['stations']} stations, the "
            f"`{data['measure']}` {what} per metre would be at least {data['fun']:.6g} (cvxpy {data['solver']}, "
            f"{data['status']}); the {data['design']}'s fixed linkage ({data['objective']:.6g}) is {gap}. "
            "See docs/routes.md and docs/wear-measures.md.")
    if data["basis"]["applies"] is False:
        text += f"\n\nThe bound is the linear small-angle model's and does not bound this objective: {data['basis']['reason']}."
    return StageResult(KEY, data=data, markdown=text)


def run(study: Study, core: SolveResult, ctx: RunContext) -> StageResult:
    deadline = Deadline(study.block(KEY).timeout_s)  # from the stage's start: building the program counts too
    if study.maneuver.kind == "route":
        return _route_run(study, core, deadline)
    found = core.optimum
    has_opt = found is not None
    vehicle = _vehicle_of(study, found.vehicle) if found is not None else study.vehicle
    steerable = steerable_axles(vehicle, study.variables, study.block(KEY).steerable)
    graph = problem_of(study, caches=ctx.caches).graph
    try:
        sol = solve_bound(vehicle, study.maneuver, study.objective, steerable=steerable, graph=graph,
                          time_limit=deadline.remaining())
    except TimeLimit:
        return stopped_result(study.objective.measure, study.block(KEY).timeout_s, "CLARABEL")
    base = core.baseline.objective
    optimum: dict = {}
    if found is not None:
        opt = found.objective
        optimum = {"optimum_objective": opt, "gap": opt - sol.fun, "gap_percent": 100.0 * (opt - sol.fun) / sol.fun,
                   "relation_optimum": _relation(vehicle, steerable)}
    data = BoundSection(
        measure=sol.measure, vehicle="optimum" if has_opt else "baseline", steerable=sol.steerable, status=sol.status,
        bound=sol.fun, baseline_objective=base, baseline_gap=base - sol.fun,
        baseline_gap_percent=100.0 * (base - sol.fun) / sol.fun, relation_baseline=_relation(study.vehicle, steerable),
        solution=sol, basis=basis_of(study), **optimum)
    figures = {}
    if sol.steer_ratio and any(sol.steer_determined):
        figures["bound_steer_relation.png"] = _figure(study, data)
    return StageResult(KEY, data=data, markdown=_markdown(study, core, data), figures=figures)


def _figure(study: Study, data: BoundSection) -> bytes:
    kmh = [v * 3.6 for v in study.maneuver.speeds]
    sol = data.solution
    ref = sol.steerable[0]
    curves = {f"ideal {name}/{ref} (convex bound, {data.measure})": ratio for name, ratio in sol.steer_ratio.items()}
    levels = {}
    for relation, label in ((data.relation_optimum, "fixed optimum"), (data.relation_baseline, "baseline")):
        for name, s in (relation or {}).items():
            if s is not None:
                levels[f"{label} {name}/{ref} = {s:.4f}"] = s
    return plots.steer_relation(kmh, curves, levels, f"{study.name}: steering relation against speed", ref)


def _f(v: float | None, d: int = 6) -> str:  # a number the table shows (None only where the row is left out)
    return "-" if v is None or not np.isfinite(v) else f"{v:.{d}g}"


def _markdown(study: Study, core: SolveResult, d: BoundSection) -> str:
    sol = d.solution
    ref = sol.steerable[0]
    lines = [
        "## Convex lower bound",
        f"Every axle of {', '.join(sol.steerable)} steers on its own at each speed (delta_j free, beta free, "
        f"yaw rate V/R): the least `{d.measure}` wear that satisfies the lateral force and yaw moment balance is a "
        + ("convex QP" if MEASURES[d.measure].REDUCE == "sum" else "second-order cone program over all speeds at once")
        + f", solved with cvxpy ({sol.solver}, status {d.status}; equilibrium residual "
        f"{sol.equilibrium_residual:.1e}). A fixed linkage is one feasible point of it, so no fixed steering relation of "
        f"this vehicle ({d.vehicle}'s geometry and tyres) can wear less; handling constraints are not imposed on the bound.",
        "",
        f"The objective: {measure_label(d.measure)}.",
        "",
        f"| design | objective [{MEASURES[d.measure].UNIT}] | gap to bound [{MEASURES[d.measure].UNIT}] | gap [% of bound] |",
        "|---|---|---|---|",
        f"| convex bound (active steering) | {_f(d.bound)} | 0 | 0 |",
    ]
    if d.optimum_objective is not None:
        lines.append(f"| fixed optimum (IPOPT) | {_f(d.optimum_objective)} | {_f(d.gap, 4)} | {d.gap_percent:.4f} |")
    lines.append(f"| baseline | {_f(d.baseline_objective)} | {_f(d.baseline_gap, 4)} | {d.baseline_gap_percent:.4f} |")
    if sol.steer_ratio:
        others = list(sol.steer_ratio)
        lines += ["", f"Ideal speed-dependent steering relation s_j(V) = delta_j/delta_{ref} (what an actively steered axle would do) "
                  "beside the fixed relations:", ""]
        header = ["speed [km/h]", "beta [mrad]", f"delta_{ref} [mrad]"] + [f"delta_{n} [mrad]" for n in others] \
            + [f"ideal s_{n}" for n in others] + [f"fixed optimum s_{n}" for n in others if d.relation_optimum is not None] \
            + [f"chosen axles' measure, bound [{MEASURES[d.measure].UNIT}]"] \
            + ([f"chosen axles' measure, optimum [{MEASURES[d.measure].UNIT}]"] if core.optimum is not None else [])
        lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        names = study.vehicle.axle_names
        chosen = list(study.objective.axles)
        opt_wear = np.array(core.optimum.evaluation.wear) if core.optimum is not None else None
        for k, v in enumerate(study.maneuver.speeds):
            fixed = sol.steer_determined[k]  # else the steering (and beta) at this speed is arbitrary
            row = [f"{v * 3.6:g}", _f(1e3 * sol.beta[k], 4) if fixed else "-",
                   _f(1e3 * sol.delta[k][names.index(ref)], 4) if fixed else "-"]
            row += [_f(1e3 * sol.delta[k][names.index(n)], 4) if fixed else "-" for n in others]
            row += [_f(sol.steer_ratio[n][k], 5) for n in others]
            if d.relation_optimum is not None:
                row += [_f(d.relation_optimum[n], 5) for n in others]
            weighted = study.objective.speed_weights[k] > 0
            row.append(_f(float(np.sum(np.array(sol.wear[k])[chosen])), 5) if weighted else "-")
            if opt_wear is not None:
                row.append(_f(float(np.sum(opt_wear[k][chosen])), 5))
            lines.append("| " + " | ".join(row) + " |")
        if MEASURES[d.measure].REDUCE == "max":
            lines += ["", f"For `{d.measure}` only the worst axles' sums count, so the steering at speeds of little wear hardly "
                      "moves the bound; the relation shown minimises the bound's Lagrangian (the multiplier-weighted axle "
                      "sums under the equilibrium rows) and, where that leaves a choice, the total wear."]
        if not all(sol.steer_determined):
            lines += ["", "Where the ideal relation shows '-', the wear does not fix the steering at that speed (a steering change "
                      "that keeps the equilibrium leaves every chosen slip angle unchanged - on two axles the force and moment "
                      "balance alone fix both slip angles - or the speed has weight 0): any relation wears the same there."]
        if any(sol.steer_determined):
            lines += ["", "![ideal and fixed steering relation against speed](bound_steer_relation.png)"]
    if d.basis is not None:
        lines += ["", NOT_APPLIES]
    return "\n".join(lines)


def check(study: Study) -> list:
    """Semantic checks of this stage's block: [(dotted location, message)] (called by optim.pipeline)."""
    return validate(cast("CoreSpec", study.config), study.vehicle)  # a loaded study has its validated input
