"""The route block's checks at load: shares, names, per-axle lists, the routes built from their files, and
every station a steady state the vehicle can hold (friction, wheel lift, a Newton solve that converges,
the critical speed, the steering lock). Called once, when the study is loaded (``optim.pipeline``);
the routes it builds are kept for the stages of that run (``routes_of``).
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.axles import lift_margin
from models.handling import critical_speed_value
from models.route import param_args
from models.vehicle import GRAVITY, Vehicle, lift_axles
from optim.core._steering_lock import drivable, route_refusal
from optim.routes import Route, RouteError, build
from optim.routes import _duty as duty
from optim.routes import _loadcases as loadcases
from optim.routes import _newton as newton
from optim.routes._spec import LongitudinalSpec, RouteBlockSpec
from optim.variables import TWO_TRACK_KINDS

if TYPE_CHECKING:
    from optim.routes._loadcases import LoadCase
    from optim.study import Study

Problems = list[tuple[tuple, str]]  # (dotted location, message)
SHARE_TOL = 1e-9
RESIDUAL_TOL = 1e-8  # relative to M g: a saturating-tyre station's Newton solve has converged


def routes_of(block: RouteBlockSpec, study_dir: Path | str) -> tuple[Route, ...]:
    """The block's routes, built from their files once per load (``check`` leaves them with the block)."""
    return block.built_routes(str(study_dir), lambda: tuple(build(r, block.profile, study_dir) for r in block.routes))


def _per_axle(value: float | list, n: int, loc: tuple, errors: Problems) -> list:
    values = value if isinstance(value, list) else [value] * n
    if len(values) != n:
        errors.append((loc, f"{len(values)} values for {n} axles"))
        return [values[0]] * n
    return values


def check(study: Study) -> Problems:
    """(dotted location, message) for every problem of the ``route`` block (called by optim.pipeline)."""
    block = study.block("route")
    vehicle = study.vehicle
    errors: Problems = []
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
    block.keep_routes(str(study_dir), tuple(routes))
    routes = list(drivable(routes, block, [lc.vehicle for lc in cases]))
    for i, r in enumerate(routes):
        if r.n > 200_000:
            errors.append((("route", "routes", i, "step"), f"{r.n} stations, more than 200000"))
            continue
        for lc in cases:
            errors += hold_check(r, i, lc, block.friction_limit, block.longitudinal)
    return errors[:10]


def hold_check(route: Route, i: int, lc: LoadCase, friction_limit: float,
               longitudinal: LongitudinalSpec | None = None) -> Problems:
    """The curve the vehicle cannot hold at the route's speed: above the friction limit or the critical speed."""
    lat = route.speed**2 * np.abs(route.curvature)
    bad = np.flatnonzero(lat > friction_limit * GRAVITY)
    where = ("route", "routes", i)
    if bad.size:
        k = int(bad[0])
        return [(where, f"load case {lc.name}: station {k} at {route.s[k]:.1f} m, curvature {route.curvature[k]:.4g} 1/m "
                 f"(radius {1 / abs(route.curvature[k]):.4g} m): {lat[k]:.4g} m/s^2 at {route.speed[k] * 3.6:.4g} km/h "
                 f"is beyond the friction limit {friction_limit:g} g; the vehicle cannot hold this curve")]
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
        # the axles on the road, as the setup: a lifted axle has no tyre forces to balance
        data = duty.axle_data(LongitudinalSpec(), vehicle)
        out = newton.station_values(setup, vehicle.n_axles,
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


def lift_margins(vehicle: Vehicle, lateral_acceleration: np.ndarray) -> np.ndarray:
    """``models.axles.lift_margin`` (smallest inner-side load over its static share; <= 0: a wheel lifts) per station."""
    a_y = ca.SX.sym("a_y")
    f = ca.Function("lift", [a_y], [lift_margin(vehicle.params(), vehicle.tyre_setup(), a_y)])
    a = np.abs(np.asarray(lateral_acceleration, float))
    return np.array(f.map(a.size)(a[None, :])).ravel()
