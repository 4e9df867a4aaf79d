"""``maneuver: {kind: route}``: the core study drives the route block's routes (``models.maneuvers._route``).

The stations of every route, weighted by the route's share of the distance over its length
(``w_k = share_r ds_k / D_r``: wear per metre of the duty cycle), are replaced by their equivalent
stations (``models.route.equivalent_stations``: exact for linear tyres), plus two stations of the
route itself with weight 0, so that the core's constraints see its extremes: the fastest curved
station (stability margin at the top speed) and the station of the largest lateral acceleration
(friction use, wheel lift). Every station of the route is checked for a steady state of the study
vehicle as the route stage checks its load cases (``optim.routes._checks``). What cannot apply to a
route is refused here, one line each (``refusals``).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from models.route import V_FLOOR, equivalent_stations
from optim.core._steering_lock import drivable
from optim.routes import RouteError, build, distinct_rows
from optim.routes import _loadcases as loadcases
from optim.routes._loadcases import LoadCase

if TYPE_CHECKING:
    from pathlib import Path

    from numpy.typing import ArrayLike

    from models.vehicle import Vehicle
    from optim.routes._checks import Problems
    from optim.routes._spec import RouteBlockSpec
    from optim.schema import CoreSpec

WHY_NOT = {  # block or key -> why it cannot apply under kind route (docs/routes.md, "The route kind")
    ("compare",): "compare re-solves the study under each kind at maneuver.speeds_kmh; a route brings its own "
                  "stations (run a fixed_path study beside it instead)",
    ("variants",): "variants compare cases under fixed_path and step_steer at maneuver.speeds_kmh; a route brings its own stations",
    ("transient",): "the step response needs a step-steer input (maneuver.steer_deg); a route has none",
    ("sweep", "radii"): "radii re-drive a fixed_path circle; a route fixes its own curvature at every station",
    ("objective", "speed_weights"): "a route weights its stations by the distance each one stands for",
}


def route_block(spec: CoreSpec) -> RouteBlockSpec | None:
    """The study's route block: a field the route stage adds to the study schema (``optim.stages.registry``), not
    one of ``CoreSpec``'s own."""
    return getattr(spec, "route", None)


def refusals(spec: CoreSpec, vehicle: Vehicle | None) -> Problems:
    """(location, message) for every part of the study that cannot apply to a route."""
    errors: Problems = []
    if route_block(spec) is None:
        return [(("maneuver", "kind"), "kind route drives the routes of the study's route block, and there is none")]
    for loc, why in WHY_NOT.items():
        block = getattr(spec, loc[0], None)
        given = block is not None and (len(loc) == 1 or getattr(block, loc[1]) not in (None, False))
        if given:
            errors.append((loc, f"not under maneuver.kind route: {why}"))
    if vehicle is not None and not vehicle.tyre_setup().all_linear:
        errors.append((("maneuver", "kind"), "kind route needs linear tyres: its exact equivalent stations hold only when each "
                       "axle's force is linear in its slip (the route block alone, under another kind, solves every "
                       "station with saturating tyres)"))
    return errors


MAX_STATIONS = 400  # distinct curved stations the core solves one by one (exact kinematics)


def distinct_stations(curvature: ArrayLike, speed: ArrayLike,
                      weight: ArrayLike) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """The curved stations as distinct (curvature, speed) rows, each weighted by the stations it stands for:
    (speeds, curvatures, weights). Exact for every model: stations that share curvature and speed share
    their steady state (on a flat road), and a flat straight wears no tyre sideways."""
    kappa, speed, weight = (np.asarray(a, float) for a in (curvature, speed, weight))
    curved = kappa != 0
    (kappas, speeds), weights = distinct_rows([kappa[curved], speed[curved]], weight[curved])
    # a station at standstill at V_FLOOR, as the equivalent stations (the core's handling summary divides by V)
    return (tuple(np.maximum(speeds, V_FLOOR).tolist()), tuple(kappas.tolist()), tuple(weights.tolist()))


def resolve(spec: CoreSpec, vehicle: Vehicle, folder: Path | str) -> tuple[dict | None, Problems]:
    """({speeds, curvature, weights, route}, errors): the study vehicle's equivalent stations of the route block."""

    # the route block's station check, imported here: it loads the duty cycle's problem graph, which validating a
    # study does not otherwise load (optim.study loads no stage: tests/optim/test_pipeline.py)
    from optim.routes._checks import hold_check

    block, errors, routes = route_block(spec), [], []
    if block is None:
        return None, refusals(spec, vehicle)
    for i, entry in enumerate(block.routes):
        try:
            routes.append(build(entry, block.profile, folder))
        except RouteError as exc:
            errors.append((("route", "routes", i) + tuple(p for p in exc.where.split(".") if p), exc.message))
    if errors:
        return None, errors
    for i, r in enumerate(routes):
        if np.any(r.crossfall != 0):  # a crossfall adds a slip term the two equivalent stations cannot carry
            errors.append((("route", "routes", i), "kind route takes flat roads only (crossfall 0): its equivalent stations "
                           "hold for curvature alone; the route block under another kind drives the crossfall"))
    if errors:
        return None, errors

    cases, _ = loadcases.resolve(block, vehicle)  # widened as the route stage widens them: for every load case
    routes = list(drivable(routes, block, [vehicle] + [c.vehicle for c in cases]))
    total = sum(r.share for r in routes)
    study_vehicle = LoadCase("study vehicle", 1.0, vehicle)
    for i, r in enumerate(routes):
        errors += hold_check(r, i, study_vehicle, block.friction_limit, block.longitudinal)
    if errors:
        return None, errors
    kappa = np.concatenate([r.curvature for r in routes])
    speed = np.concatenate([r.speed for r in routes])
    weight = np.concatenate([r.share / total * r.ds / r.distance for r in routes])
    exact = vehicle.kinematics == "exact"
    # the equivalent stations hold for the small-angle linear model only; on the exact kinematics every distinct
    # curved station is a core speed
    speeds, curvature, weights = (distinct_stations if exact else equivalent_stations)(kappa, speed, weight)
    if not speeds:
        return None, [(("route", "routes"), "no station of the routes is curved: a route of straights wears no tyre sideways")]
    if len(speeds) > MAX_STATIONS:
        return None, [(("maneuver", "kind"), f"kind route on the exact kinematics solves each distinct curved station in the "
                       f"core problem: these routes have {len(speeds)}, more than {MAX_STATIONS}; keep the core on a "
                       "circle (kind fixed_path) and let the route block's duty cycle solve every station on the exact "
                       "kinematics, or give vehicle.kinematics: small_angle for the route's exact equivalent stations")]
    curved = np.flatnonzero(kappa != 0)
    fast = curved[np.argmax(speed[curved])]
    lateral = curved[np.argmax(speed[curved] ** 2 * np.abs(kappa[curved]))]
    extremes = [k for k in dict.fromkeys((int(fast), int(lateral)))]
    summary = {
        "routes": [{"name": r.name, "share": r.share / total, "distance": r.distance, "stations": r.n} for r in routes],
        "stations": int(sum(r.n for r in routes)),
        "equivalent_stations": 0 if exact else len(speeds),
        "distinct_stations": len(speeds) if exact else 0,
        "extreme_stations": [{"speed": float(speed[k]), "curvature": float(kappa[k])} for k in extremes],
    }
    if exact:  # the extremes are stations of their own
        return {"speeds": speeds, "curvature": curvature, "weights": weights, "route": summary}, []
    return {"speeds": speeds + tuple(float(max(speed[k], 1e-3)) for k in extremes),
            "curvature": curvature + tuple(float(kappa[k]) for k in extremes),
            "weights": weights + (0.0,) * len(extremes),
            "route": summary}, []
