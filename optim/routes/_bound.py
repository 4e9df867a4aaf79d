"""The convex bound over a duty cycle at a design (``optim.analyses.bound._engine.route_bound``): the least wear if the
steerable axles steered freely at every station of every route and load case, beside the design's
objective, with the model it is built on and whether it bounds the study's objective.

The route section reports it at its main design; the bound stage under ``maneuver: {kind: route}``
reports it at the core's optimum (``optim.analyses.bound._stage``).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.vehicle import Vehicle
from optim.analyses.bound._engine import SOLVER, TimeLimit, route_bound, steerable_axles
from optim.analyses.bound._spec import BoundSpec
from optim.objectives import MEASURES
from optim.routes import Route
from optim.routes import _duty as duty
from optim.routes._loadcases import LoadCase
from optim.routes._sections import BoundBasis, DutyBound, DutyBoundStopped
from optim.routes._spec import RouteBlockSpec
from optim.routes._stations import designed_params
from optim.runtime._deadline import Stopped

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from optim.runtime._caches import Store
    from optim.study import Study


def duty_bound(study: Study, routes: Sequence[Route], cases: Sequence[LoadCase], block: RouteBlockSpec, measure: str,
               x: Sequence[float] | np.ndarray, objective: float, design: str, time_limit: float | None = None,
               longitudinal: bool = True, stations: Store | None = None) -> DutyBound | DutyBoundStopped:
    """The convex bound (``optim.analyses.bound._engine.route_bound``) for the load cases' vehicles at design x, beside its objective.
    ``time_limit`` [s]: the solver's (default: the bound block's ``timeout_s``, else its default); reached, the
    status says so and no bound is given.

    Under a physical measure each axle's longitudinal friction work at x (traction, braking, rolling
    resistance, grade: on the linear small-angle model the steering does not change it) is a constant
    of the program (``longitudinal=False``: left out, for an objective of lateral friction work only, as the
    core's under kind route). ``basis``: the bound's model, and whether it bounds the study's objective (not where
    the stations are Newton-solved: saturating tyres, the exact kinematics or the two-track model)."""
    vehicles = [(lc.name, lc.share, designed_params(lc, study, x)) for lc in cases]
    steerable = steerable_axles(study.vehicle, study.variables)
    if time_limit is None:
        time_limit = (study.block("bound") or BoundSpec()).timeout_s
    offsets: dict[str, ArrayLike] | None = None
    if MEASURES[measure].BASIS != "index" and longitudinal:
        offsets = {lc.name: longitudinal_per_m(study, routes, lc, block, x, stations) for lc in cases}
    try:
        res = route_bound(vehicles, routes, steerable, measure, block.objective.aggregate, study.objective.axles,
                          [study.vehicle.axle_names[i] for i in steerable], scale=objective, objective=study.objective,
                          offsets=offsets, time_limit=time_limit)
    except TimeLimit as exc:
        return DutyBoundStopped(measure=measure, status="stopped at its time limit", solver=SOLVER, design=design,
                                objective=objective, stopped=Stopped(exc.time_limit, 0, 1, "convex programs"))
    gap = 100 * (objective / res.fun - 1) if res.fun > 0 else None  # no cornering wear on the routes: no gap to state
    return DutyBound.from_dict({**res.to_dict(), "design": design, "objective": objective, "gap_percent": gap,
                                "basis": bound_basis(study.vehicle, measure).to_dict(), "longitudinal_work": offsets is not None})


def longitudinal_per_m(study: Study, routes: Sequence[Route], lc: LoadCase, block: RouteBlockSpec,
                       x: Sequence[float] | np.ndarray, stations: Store | None = None) -> list[float]:
    """Each axle's longitudinal friction work per metre of load case ``lc``'s routes at design x [J/m]
    (``stations``: the run's station functions, ``optim.routes._duty.route_totals``'s)."""
    data = duty.axle_data(block.longitudinal, lc.vehicle)
    total_share = sum(r.share for r in routes)
    d = ca.DM(np.asarray(x, float).reshape(-1, 1)) if len(x) else ca.DM(0, 1)
    work = sum(r.share / total_share / r.distance
               * np.array(duty.route_totals(lc.vehicle, study.variables, r, data, d, stations)["longitudinal_work"], float).ravel()
               for r in routes)
    return np.asarray(work, float).tolist()


def bound_basis(vehicle: Vehicle, measure: str) -> BoundBasis:
    """What the route bound is built on and whether it bounds the study's objective (with the reason where not)."""
    setup = vehicle.tyre_setup()
    reason = None
    if not setup.all_linear:
        reason = ("the study's tyres saturate: its slip angles are not affine in the steering, so its friction "
                  "work is not convex in it")
    elif setup.exact:
        reason = "the study runs on the exact kinematics" + (" (two-track model)" if setup.two_track else "")
    return BoundBasis(tyre_model="linear", kinematics="small_angle", measure=measure, measure_basis=MEASURES[measure].BASIS,
                      applies=bool(setup.closed_form), reason=reason)
