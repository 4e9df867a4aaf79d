"""Steering lock: the inner road-wheel angle each steady state needs, against each axle's lock.

The angle a station or a circle needs is taken from the steady state the study's vehicle is solved
with (its ``steer`` output, the steering input delta_ref, from ``models.steady_state`` or
``models.route``), so it follows the vehicle's kinematics. The inner road wheel of axle i turns to
``models.turning.wheel_angle(s_i delta_ref, +track/2, L_a, ackermann_i)``: with parallel steering
(``ackermann`` 0, every preset) that is the single track's road-wheel angle ``s_i delta_ref``; an
axle with an Ackermann fraction turns its inner wheel further. A station needing more than an
axle's ``max_steer_deg`` is refused (``route_refusal``, ``circle_refusals``), or, for routes drawn
from data (CSV, OpenStreetMap) with ``route.min_radius: vehicle``, widened (``widen``):

**Widening.** A station k whose curvature kappa_k needs more than the lock at its speed V_k is given
the largest curvature |kappa'| <= |kappa_k| (same sign) at which the steady state at V_k needs no
more than the lock of any axle, for every load case (bisection on the vehicle's own steady state,
``BISECTIONS`` halvings, the drivable end kept). The station keeps its heading change
kappa_k ds_k, so its step grows to ``ds' = ds kappa_k / kappa'``: a corner sharper than the vehicle
can drive becomes an arc of the vehicle's tightest radius turning through the same angle, longer
than the centre line's. The stations' speeds stay those of the centre line (the driver slows for the
corner as drawn); the accelerations follow from the speeds over the longer steps. The positions
(``x``, ``y``, drawn on the route map) stay the centre line's.

**At the optimum.** With design variables each locked axle's inner road-wheel angle at every speed
is a constraint of the design problem (``lock_rows``, kind ``lock`` in ``optim.problem``), at the
steady state's own steering input, so IPOPT's optimum is drivable; the route duty cycle holds it at
its stations (``optim.routes._lock``) and checks every design station by station (``optim.stages._route``:
``route_duty_cycle.steering_lock``).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from models.route import param_args, stations_function
from models.turning import reference_x, wheel_angle
from optim.routes._newton import station_values
from optim.routes._profile import station_acceleration
from optim.routes._spec import LongitudinalSpec
from optim.routes._traction import splits

if TYPE_CHECKING:
    from models.vehicle import Vehicle, VehicleParams
    from optim.routes import Route
    from optim.routes._loadcases import LoadCase
    from optim.routes._spec import RouteBlockSpec
    from optim.study import Maneuver


BISECTIONS = 50
ANGLE_TOL = 1e-9  # rad: a needed angle this far above the lock still counts as at the lock


def inner_wheel_angles(vehicle: Vehicle, delta_ref: ArrayLike) -> np.ndarray:
    """|inner road-wheel angle| [rad] of each axle (n_axles x N) for steering inputs ``delta_ref`` (N)."""
    d = np.abs(np.atleast_1d(np.asarray(delta_ref, float)))
    p = vehicle.params()
    x_ref = float(reference_x(p, vehicle.ackermann_reference_x))
    row = ca.DM(d[None, :])
    out = []
    for a in vehicle.axles:
        half = 0.5 * (a.track_width or 0.0)
        angle = wheel_angle(a.steer * row, half, a.x - x_ref, a.ackermann) if a.ackermann else a.steer * row
        out.append(np.abs(np.array(ca.DM(angle)).ravel()))
    return np.vstack(out)


def lock_excess(vehicle: Vehicle, delta_ref: ArrayLike) -> np.ndarray:
    """Per input: the largest needed inner angle over lock of any axle minus 1 (> 0: beyond a lock)."""
    angles = inner_wheel_angles(vehicle, delta_ref)
    ratio = np.zeros(angles.shape[1]) - 1.0
    for i, a in enumerate(vehicle.axles):
        if a.max_steer_deg is not None and a.steer != 0:
            ratio = np.maximum(ratio, (angles[i] - ANGLE_TOL) / math.radians(a.max_steer_deg) - 1.0)
    return ratio


def has_lock(vehicle: Vehicle) -> bool:
    return any(a.max_steer_deg is not None and a.steer != 0 for a in vehicle.axles)


def _worst_axle(vehicle: Vehicle, delta_ref: float) -> tuple[str, float, float]:
    """(axle name, needed angle [deg], lock [deg]) of the axle furthest beyond its lock."""
    angles = inner_wheel_angles(vehicle, [delta_ref])[:, 0]
    best = max((i for i, a in enumerate(vehicle.axles) if a.max_steer_deg is not None and a.steer != 0),
               key=lambda i: angles[i] / math.radians(cast(float, vehicle.axles[i].max_steer_deg)))
    return vehicle.axles[best].name, math.degrees(angles[best]), cast(float, vehicle.axles[best].max_steer_deg)  # it has a lock


def station_steer(vehicle: Vehicle, curvature: ArrayLike, speed: ArrayLike, drive: ArrayLike | None = None,
                  crossfall: ArrayLike | None = None) -> np.ndarray:
    """The steering input delta_ref [rad] of the steady state at each station (the route's own model).

    ``drive``: each axle's share of the traction (the route's drive split, ``optim.routes._traction.splits``);
    on the exact kinematics the traction that holds a turn acts through the wheel angles, so the steer
    follows where it is applied. None: shared equally. ``crossfall``: each station's (signed fraction, as
    the route's): its weight's share across the road is held by the tyres as the curve's acceleration is,
    and so turns the wheels as far as the station's own steady state does. None: a flat road."""

    kappa = np.asarray(curvature, float)
    n = vehicle.n_axles
    setup = vehicle.tyre_setup()
    ones = ca.DM.ones(n)
    share = ones / n if drive is None else ca.DM(np.asarray(drive, float))
    args = param_args(vehicle.params(), ones, share, ones / n, 0.0)
    flat = ca.DM.zeros(1, kappa.size)  # acceleration and grade act along the path: the steer does not depend on them
    cross = flat if crossfall is None else ca.DM(np.asarray(crossfall, float).reshape(1, -1))
    rows = [ca.DM(kappa[None, :]), ca.DM(np.asarray(speed, float)[None, :]), flat, cross, flat]
    if not setup.closed_form:  # Newton-solved stations, at speed

        return station_values(setup, n, args, rows)["steer"].ravel()
    out = stations_function(n, kappa.size, setup)(*args, *rows)
    return np.array(out[0]).ravel()


def route_drive(vehicle: Vehicle, longitudinal: LongitudinalSpec | None = None) -> np.ndarray:
    """The traction shares of the route's ``longitudinal`` block (``optim.routes._spec.LongitudinalSpec``;
    None: its defaults, the unsteered axles) for ``vehicle``: the drive split of every route station."""
    return splits(longitudinal or LongitudinalSpec(), vehicle)[0]


def route_refusal(route: Route, i: int, lc: LoadCase, longitudinal: LongitudinalSpec | None = None,
                  drive: ArrayLike | None = None) -> list:
    """(location, message): the first station of ``route`` whose steady state needs more than a lock
    (the curve on the station's crossfall, at its speed, with the traction where the ``longitudinal`` block puts it;
    ``drive``: these shares instead, e.g. the load case's for a vehicle at a design)."""
    if not has_lock(lc.vehicle):
        return []
    curved = np.flatnonzero(route.curvature != 0)
    if not curved.size:
        return []
    delta = station_steer(lc.vehicle, route.curvature[curved], route.speed[curved],
                          route_drive(lc.vehicle, longitudinal) if drive is None else drive, np.asarray(route.crossfall)[curved])
    bad = np.flatnonzero(lock_excess(lc.vehicle, delta) > 0)
    if not bad.size:
        return []
    j = int(bad[0])
    k = int(curved[j])
    name, need, lock = _worst_axle(lc.vehicle, delta[j])
    hint = ("; give route.min_radius: vehicle to follow the tightest path the vehicle can drive"
            if route.source in ("csv", "osm") and "min_radius" not in route.info else
            "; the route follows the tightest path of the study's vehicle, which this design steers past"
            if route.source in ("csv", "osm") else "")
    return [(("route", "routes", i), f"load case {lc.name}: station {k} at {route.s[k]:.1f} m, radius "
             f"{1 / abs(route.curvature[k]):.1f} m, {route.speed[k] * 3.6:.1f} km/h: the inner road wheel of axle "
             f"'{name}' needs {need:.1f} deg, beyond its {lock:g} deg lock{hint}")]


def circle_refusals(vehicle: Vehicle, maneuver: Maneuver, steer: ArrayLike) -> list:
    """(location, message) for each speed of a circle or step-steer study that needs more than a lock.

    ``steer``: the steering input delta_ref [rad] at each speed (the steady state's ``steer`` output;
    under a step steer, the input itself).
    """
    if not has_lock(vehicle):
        return []
    errors = []
    steer = np.atleast_1d(np.asarray(steer, float))
    excess = lock_excess(vehicle, steer)
    for j in np.flatnonzero(excess > 0):
        name, need, lock = _worst_axle(vehicle, steer[j])
        v = maneuver.speeds[j] * 3.6
        what = (f"on the {maneuver.radius:g} m circle" if maneuver.kind == "fixed_path"
                else f"under the {math.degrees(cast(float, maneuver.steer)):g} deg step steer")  # a step steer's input
        errors.append((("maneuver", "speeds_kmh", int(j)), f"{v:g} km/h {what}: the inner road wheel of axle '{name}' "
                       f"needs {need:.1f} deg, beyond its {lock:g} deg lock"))
    return errors


def widen(route: Route, vehicles: Sequence[Vehicle], longitudinal: LongitudinalSpec | None = None) -> tuple[Route, dict]:
    """``route`` with each station beyond a lock widened to the tightest drivable curvature (module docstring).

    Returns (route, summary) where summary gives the widened stations' count, their distance before
    and after, its share of the route's (widened) distance and the largest change of radius [m].
    """
    kappa = route.curvature.copy()
    locked = [v for v in vehicles if has_lock(v)]
    drive = {id(v): route_drive(v, longitudinal) for v in locked}
    curved = np.flatnonzero(kappa != 0)
    bad = np.zeros(len(curved), bool)
    for v in locked:
        if curved.size:
            bad |= lock_excess(v, station_steer(v, kappa[curved], route.speed[curved], drive[id(v)],
                                                np.asarray(route.crossfall)[curved])) > 0
    idx = curved[bad]
    summary = {"stations": int(idx.size), "distance_before": 0.0, "distance_after": 0.0, "share_of_distance": 0.0,
               "largest_radius_change": 0.0, "smallest_radius_before": None, "smallest_radius_after": None}
    if not idx.size:  # nothing to widen: the route as given, marked as following the vehicle's path
        return replace(route, info={**route.info, "min_radius": summary}), summary
    k_abs, speed, cross = np.abs(kappa[idx]), route.speed[idx], np.asarray(route.crossfall)[idx]
    lo, hi = np.zeros(idx.size), k_abs.copy()
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        ok = np.ones(idx.size, bool)
        for v in locked:
            ok &= lock_excess(v, station_steer(v, np.sign(kappa[idx]) * mid, speed, drive[id(v)], cross)) <= 0
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    k_new = np.maximum(lo, 1e-12)
    ds = route.ds.copy()
    ds[idx] = route.ds[idx] * k_abs / k_new
    kappa[idx] = np.sign(kappa[idx]) * k_new
    s = np.cumsum(ds) - ds / 2

    accel = station_acceleration(s, route.speed**2)
    r_old, r_new = 1 / k_abs, 1 / k_new
    summary.update(distance_before=float(route.ds[idx].sum()), distance_after=float(ds[idx].sum()),
                   share_of_distance=float(ds[idx].sum() / ds.sum()),
                   largest_radius_change=float(np.max(r_new - r_old)),
                   smallest_radius_before=float(r_old.min()), smallest_radius_after=float(r_new.min()))
    info = {**route.info, "min_radius": summary}
    return replace(route, s=s, ds=ds, curvature=kappa, acceleration=accel, info=info), summary


def drivable(routes: Sequence[Route], block: RouteBlockSpec, vehicles: Sequence[Vehicle]) -> Sequence[Route]:
    """The routes as the vehicles drive them: widened where ``route.min_radius: vehicle`` applies
    (routes from CSV or OpenStreetMap data), else as given."""
    if getattr(block, "min_radius", None) != "vehicle":
        return routes
    lon = getattr(block, "longitudinal", None)
    return tuple(widen(r, vehicles, lon)[0] if r.source in ("csv", "osm") else r for r in routes)


# ---------------------------------------------------------------- the lock as a design constraint
def locked_axles(vehicle: Vehicle) -> tuple:
    """Steered axles with a lock: (index, half track [m], Ackermann fraction, lock [rad]), front to rear."""
    return tuple((i, 0.5 * (a.track_width or 0.0), float(a.ackermann), math.radians(a.max_steer_deg))
                 for i, a in enumerate(vehicle.axles) if a.max_steer_deg is not None and a.steer != 0)


def lock_key(vehicle: Vehicle) -> tuple:
    """What the lock constraints' expressions depend on beyond the design (not the locks: those are bounds)."""
    return tuple(row[:3] for row in locked_axles(vehicle)) + (vehicle.ackermann_reference_x,)


def lock_rows(vehicle: Vehicle, p: VehicleParams, steer: ca.SX) -> list:
    """The steering lock at the design ``p``: for each steered axle with a lock, (label, the road-wheel angle
    its inner wheel needs at every speed (``inner_wheel_angles``, as casadi expressions of the design and of
    the steering inputs ``steer``, 1 x n_speeds), -lock, lock) [rad]; the problem's constraints of kind
    ``lock``. Empty without a lock.

    So an optimum is drivable: a design that needs more steer than an axle's lock (a larger gain on a
    tight circle or an equivalent route station) is infeasible, not reported."""
    rows = locked_axles(vehicle)
    if not rows:
        return []
    x_ref = reference_x(p, vehicle.ackermann_reference_x)
    magnitude = ca.fabs(steer)  # the inner wheel of the turn, whichever way it turns (as inner_wheel_angles)
    out = []
    for i, half, fraction, lock in rows:
        centre = p.steer[i] * magnitude
        angle = wheel_angle(centre, half, p.x[i] - x_ref, fraction) if fraction else centre
        out.append((f"steering_lock[{vehicle.axles[i].name}]", ca.vec(angle), -lock, lock))
    return out
