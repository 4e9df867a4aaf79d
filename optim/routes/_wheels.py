"""Per wheel on the two-track model: each axle's outer and inner wheels' friction work along a route.

At each station the two-track steady state (beta, delta_ref) that the route's Newton solve found
(``optim.routes._newton``) is evaluated wheel by wheel (``models.kinematics.two_track_state``: each
wheel station's slip angle, lateral force and twin scrub). Per axle and side of the turn (the inner
side is the left in a left turn, kappa > 0; on a straight, where nothing is inner, the right):

- ``lateral``: sum over the side's tyres of -F alpha [J/m], Eq. 9 per wheel;
- ``twin_scrub``: the side's twin tyres' longitudinal scrub (``models.kinematics.twin_scrub``);
- ``longitudinal``: its share of the axle's traction and braking work plus ``twin_scrub``. The axle's
  force (the route's traction or braking, and the traction that holds the turn) is spread over its
  tyres evenly (an open differential, as the model does) and its slip stiffness with it (the axle's,
  from its static load), so each tyre does its tyre-count share of the axle's work.

Integrated over the route (``value_k ds_k``) [J]; the two sides of an axle sum to its totals.
"""
from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models import kinematics
from models.single_track import crossfall_terms
from models.vehicle import GRAVITY

if TYPE_CHECKING:
    from models.axles import TyreSetup
    from models.vehicle import Vehicle, VehicleParams
    from optim.routes import Route
    from optim.routes._stations import Values

SIDES = ("outer", "inner")
KEYS = ("lateral", "longitudinal", "twin_scrub")


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def wheel_function(setup: TyreSetup, n: int) -> ca.Function:
    """(vehicle numbers (``models.kinematics.vehicle_symbols``), drive split, curvature, speed, crossfall,
    beta, steer; rows 1 x n) -> per wheel station (``models.kinematics.wheel_stations``) lateral work
    -F alpha and twin scrub work [J/m], n_wheels x n."""
    p, inputs = kinematics.vehicle_symbols(len(setup.tyres))
    drive = ca.SX.sym("drive", len(setup.tyres))
    kappa, speed, cross, beta, delta = (ca.SX.sym(k) for k in ("kappa", "speed", "crossfall", "beta", "steer"))
    cos, sin = crossfall_terms(cross)
    a_y = speed**2 * kappa
    w = kinematics.two_track_state(p, setup, beta, delta, kappa, a_y, drive, demand=a_y * cos + GRAVITY * sin)
    f = ca.Function("route_wheels", inputs + [drive, kappa, speed, cross, beta, delta],
                    [-w["F"] * w["alpha"], w["scrub_work"]])
    return f.map(n)


def side_work(vehicle: Vehicle, params: VehicleParams, drive: np.ndarray, route: Route, station: Values) -> list[dict]:
    """Per axle of ``vehicle`` (a two-track load case's): {axle, outer: {KEYS}, inner: {KEYS}} [J over the route],
    from the route's station values ``station`` (``optim.routes._stations.station_values``: beta, steer and the
    axles' longitudinal work) at the design whose numbers are ``params`` (``VehicleParams``)."""
    setup = vehicle.tyre_setup()
    n = route.n
    numbers = [params.x, params.cornering_stiffness, params.steer, params.load, params.mass, params.yaw_inertia,
               params.reference_load]
    rows = [route.curvature, route.speed, route.crossfall, station["beta"].ravel(), station["steer"].ravel()]
    lateral, scrub = (np.array(v) for v in wheel_function(setup, n)(*numbers, ca.DM(drive), *[r[None, :] for r in rows]))
    stations = kinematics.wheel_stations(setup)
    left_inner = route.curvature > 0
    out = []
    for i, a in enumerate(vehicle.axles):
        rows_i = [k for k, st in enumerate(stations) if st[0] == i]
        tyres = sum(stations[k][5] for k in rows_i)
        scrub_axle = scrub[rows_i].sum(axis=0)
        traction = station["longitudinal_work"][i] - scrub_axle  # the axle's traction and braking work [J/m]
        entry: dict[str, str | dict[str, float]] = {"axle": a.name}
        for side in SIDES:
            inner = left_inner if side == "inner" else ~left_inner
            lat = sum(np.where((stations[k][3] > 0) == inner, lateral[k], 0.0) for k in rows_i)
            scr = sum(np.where((stations[k][3] > 0) == inner, scrub[k], 0.0) for k in rows_i)
            share = sum(np.where((stations[k][3] > 0) == inner, stations[k][5], 0) for k in rows_i) / tyres
            entry[side] = {"lateral": float(lat @ route.ds), "twin_scrub": float(scr @ route.ds),
                           "longitudinal": float((share * traction + scr) @ route.ds)}
        out.append(entry)
    return out
