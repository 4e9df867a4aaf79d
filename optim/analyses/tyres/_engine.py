"""The linear model against the saturating tyre of the same files: per speed the steady states under
both, the design re-optimised under each, the settled claim of a step response under each, and each
model's convex bound against its own wear."""
from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.axles import on_tyre_model
from models.nonlinear import friction_limit
from models.steady_state import vehicle_outputs
from models.tyres import Linear, MagicFormula
from optim.analyses.bound import _saturating as bound_saturating
from optim.analyses.bound._engine import solve_bound, steerable_axles
from optim.analyses.tyres._sections import (
    BoundBasis,
    LinearBound,
    PointComparison,
    PointTable,
    Reoptimised,
    SettledClaim,
    TyreBounds,
)
from optim.analyses.variants._stage import on_model
from optim.core._optimize import design_dict, solve_local
from optim.objectives import axle_values, reduce
from optim.problem import build_problem
from optim.study import steady_state_problem

if TYPE_CHECKING:
    from models.vehicle import Axle, Vehicle
    from optim.runtime._caches import Caches
    from optim.study import Maneuver, Study

FLAG = 0.05  # the linear model's total wear is flagged where it differs from the saturating one's by more


def _linear_with_friction(vehicle: Vehicle) -> Vehicle:
    """Every axle linearised, with mu = the file's PDY1 for the friction check."""
    lin = on_tyre_model(vehicle, "linear")
    return replace(lin, axles=tuple(replace(a, mu=_tyre_file(a).friction_coefficient()) for a in lin.axles))


def linear_tyre(axle: Axle) -> Linear:
    """The tyre of an axle on the linear model (``on_tyre_model(..., "linear")``)."""
    assert isinstance(axle.tyre, Linear), f"axle '{axle.name}' is not on the linear model"
    return axle.tyre


def _tyre_file(axle: Axle) -> MagicFormula:
    """The file a linearised axle's tyre rests on: every axle has one where the stage applies (``applies``)."""
    file = linear_tyre(axle).saturating
    assert file is not None, f"axle '{axle.name}' has no tyre file"
    return file


def point_table(vehicle: Vehicle, m: Maneuver) -> PointComparison:
    """Per speed, the steady states under both tyre models, the friction limit on the same circle and the linear
    model's total wear against the saturating one's."""
    lin, sat = _linear_with_friction(vehicle), on_tyre_model(vehicle, "magic_formula")
    tables: dict[str, PointTable] = {}
    for label, veh in (("linear", lin), ("magic_formula", sat)):
        o = vehicle_outputs(veh, m.kind, m.value, m.speeds, m.abrasion, m.distance)
        ok = [steady_state_problem(o, j) is None for j in range(len(m.speeds))]
        radius = m.radius  # given for every fixed_path maneuver (the study schema)
        radii = [radius if m.kind == "fixed_path" and radius is not None else abs(V / o["yaw_rate"][0, j])
                 for j, V in enumerate(m.speeds)]
        lims = {}
        for R in sorted(set(round(r, 9) for r in radii)):
            lims[R] = friction_limit(veh, R)["lateral_acceleration"]
        tables[label] = PointTable(
            steady_state=ok,
            lateral_acceleration=o["lateral_acceleration"].ravel().tolist(),
            friction_limit_lateral_acceleration=[lims[round(r, 9)] if np.isfinite(lims[round(r, 9)]) else None for r in radii],
            friction_utilisation=o["friction_utilisation"].ravel().tolist(),
            total_wear=o["wear"].sum(axis=0).tolist(),
            wear=o["wear"].T.tolist(),
            slip_angles=o["slip_angles"].T.tolist(),
            lateral_forces=o["lateral_forces"].T.tolist(),
            tyre_loads_outer=o["tyre_loads_outer"].T.tolist(),
            tyre_loads_inner=o["tyre_loads_inner"].T.tolist(),
        )
    lw, sw = np.array(tables["linear"].total_wear), np.array(tables["magic_formula"].total_wear)
    diff = np.where(tables["magic_formula"].steady_state, lw / sw - 1, np.nan)
    return PointComparison(tables["linear"], tables["magic_formula"],
                           [None if not np.isfinite(x) else float(x) for x in diff],
                           [bool(not np.isfinite(x) or abs(x) > FLAG) for x in diff])


def reoptimise(study: Study, model: str, caches: Caches | None = None) -> Reoptimised:

    try:
        st = replace(study, vehicle=on_tyre_model(study.vehicle, model))
        problem = build_problem(st, caches=caches)
        result = solve_local(problem)
        f, f0 = problem.objective_at(result.x), problem.objective_at(problem.baseline)
        return Reoptimised(result.status, bool(result.success), design_dict(problem, result.x), f, f0, 100.0 * (f / f0 - 1))
    except Exception as exc:  # a model that cannot be optimised is reported, never a crash of the run
        return Reoptimised(f"failed: {exc.__class__.__name__}: {str(exc).splitlines()[0][:200]}", False)


def settled_claim(study: Study) -> dict[str, SettledClaim] | None:
    """The step response's claim (``transient.expect.worst_axle``) on the settled wear under each tyre model."""
    block = study.block("transient")
    if block is None or block.expect is None or not block.expect.worst_axle:
        return None

    want, names, speeds = block.expect.worst_axle, study.vehicle.axle_names, [v / 3.6 for v in block.speeds_kmh]
    out: dict[str, SettledClaim] = {}
    for model in ("linear", "magic_formula"):
        o = vehicle_outputs(on_model(study.vehicle, model), "step_steer", study.maneuver.steer, speeds,
                            study.maneuver.abrasion, study.maneuver.distance)
        reasons = [steady_state_problem(o, j) for j in range(len(speeds))]
        worst = [names[int(np.argmax(o["wear"][:, j]))] for j in range(len(speeds))]
        bad = [f"{v * 3.6:g} km/h: " + (f"no steady state ({why})" if why else w)
               for v, w, why in zip(speeds, worst, reasons) if why or w != want]
        out[model] = SettledClaim(f"{want} has the largest settled wear rate at every speed", not bad,
                                  "yes" if not bad else "no (" + ", ".join(bad) + ")", worst,
                                  o["lateral_acceleration"].ravel().tolist(), o["wear"].T.tolist(), reasons)
    return out


def _measure(vehicle: Vehicle, study: Study, measure: str) -> float:
    """The objective's measure of ``vehicle`` on its own tyres (speed-weighted axle sums, chosen axles)."""
    m, obj = study.maneuver, study.objective
    o = vehicle_outputs(vehicle, m.kind, m.value, m.speeds, m.abrasion, m.distance)
    work = -o["lateral_forces"] * o["slip_angles"]  # J/m per axle
    return reduce(measure, np.array(axle_values(measure, ca.DM(o["wear"]), ca.DM(work), obj)).ravel())


def bounds(study: Study, optimum_vehicle: Vehicle | None, caches: Caches | None = None) -> TyreBounds | None:
    """The convex bound of each tyre model for the optimum's (or the baseline's) vehicle, against that model's wear."""
    block = study.block("bound")
    if block is None or study.maneuver.kind != "fixed_path":
        return None

    measure = study.objective.measure
    which = "optimum" if optimum_vehicle is not None else "baseline"
    designs = {"baseline": study.vehicle, **({"optimum": optimum_vehicle} if optimum_vehicle is not None else {})}
    lin = {k: on_tyre_model(v, "linear") for k, v in designs.items()}
    sat = {k: on_tyre_model(v, "magic_formula") for k, v in designs.items()}
    steerable = steerable_axles(lin[which], study.variables, block.steerable)
    objective = {k: _measure(v, study, measure) for k, v in lin.items()}
    names = [lin[which].axle_names[i] for i in steerable]
    if study.vehicle.tyre_setup().all_linear:  # the bound stage has it: not computed twice
        linear = LinearBound(objective, names, None, in_section="bound")
    else:
        sol = solve_bound(lin[which], study.maneuver, study.objective, measure=measure, steerable=steerable, caches=caches)
        linear = LinearBound(objective, names, sol.fun, status=sol.status)
    saturating = bound_saturating.solve(sat[which], study.maneuver, study.objective, measure)
    magic_formula = {**saturating.to_dict(), "bound": saturating.fun,
                     "objective": {k: _measure(v, study, measure) for k, v in sat.items()}}
    # both bounds are the small-angle model's; with exact kinematics the objectives are not
    basis = BoundBasis("small_angle", "exact", False) if study.vehicle.tyre_setup().exact else None
    return TyreBounds(measure, which, linear, magic_formula, basis)
