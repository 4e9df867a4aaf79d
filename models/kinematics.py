"""Kinematics of the steady state: the small-angle model and the exact one (see docs/kinematics.md).

A wheel station at (x, y) of the vehicle (x ahead of the CG, y to the left), steered by its
road-wheel angle delta, on a vehicle whose CG moves at speed V with side slip beta and yaw rate
omega, has the velocity (u - y omega, v + x omega), u = V cos(beta), v = V sin(beta), so its slip
angle is::

    alpha = atan2(v + x omega, u - y omega) - delta                     (exact)
          = atan2(sin(beta) + x kappa, cos(beta) - y kappa) - delta     (divided by V, kappa = omega / V)
    alpha = beta + x kappa - delta                                      (small_angle: the seed's Eq. 15)

Written with the path curvature kappa of the CG, nothing divides by V: at V = 0 the slip angles
are the geometry's alone, and a station at walking pace or standstill is solved in that limit.

Force and moment balance in vehicle axes, exact. The tyre's lateral force F (wheel axes,
TYDEX/ISO) and its longitudinal force X (traction, wheel axes) act on the vehicle through the
wheel angle: (X cos(delta) - F sin(delta), X sin(delta) + F cos(delta)). The steady turn's
acceleration a_y = V^2 kappa points at the turn centre, perpendicular to the velocity, so in
vehicle axes it is a_y (-sin(beta), cos(beta))::

    sum X cos(delta) - F sin(delta) = -M a_y sin(beta)                  (longitudinal)
    sum X sin(delta) + F cos(delta) =  M a_y cos(beta)                  (lateral)
    sum x (X sin(delta) + F cos(delta)) - y (X cos(delta) - F sin(delta)) = 0   (yaw)

The longitudinal components -F sin(delta) of the steered wheels' lateral forces hold the vehicle
back in a turn: the drive axles' traction X_i = d_i T (``drive_split`` d) carries them. The first
equation gives T explicitly, so the unknowns stay (beta, delta) as in the small-angle model, whose
equations (sum F = M a_y, sum x F = 0, X = 0) are the limit of these at small angles. The
traction slips its tyres: its friction work per metre is X_i^2 / C_x,i (the longitudinal slip
stiffness C_x,i = ``LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD`` F_N,i, the route block's default).

Every function takes casadi expressions and returns casadi expressions: exact derivatives.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from models import axles as ax
from models._types import Expr, Scalar
from models.axles import LIFTED_LOAD, side_loads
from models.single_track import stiffness_moments
from models.vehicle import GRAVITY, VehicleParams

if TYPE_CHECKING:
    from models.axles import TyreSetup
    from models.vehicle import Vehicle

KINEMATICS = ("small_angle", "exact")
MODELS = ("single_track", "two_track")
LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD = 17.7  # C_x / F_N [-]: the route block's default slip stiffness


def wheel_slip_angle(x: Scalar, y: Scalar, delta: Scalar, beta: Scalar, kappa: Scalar) -> Expr:
    """Exact slip angle [rad] of a wheel at (x, y) with road-wheel angle delta, CG side slip beta,
    path curvature kappa [1/m] (``omega / V``): ``atan2(sin(beta) + x kappa, cos(beta) - y kappa) - delta``."""
    return ca.atan2(ca.sin(beta) + x * kappa, ca.cos(beta) - y * kappa) - delta


def slip_angles(p: VehicleParams, beta: Scalar, delta: Scalar, kappa: Scalar, kinematics: str = "exact") -> Expr:
    """Per-axle slip angles of the single-track model (every axle at y = 0) [rad]; exact:
    ``atan((sin(beta) + x kappa) / cos(beta)) - delta``, ``wheel_slip_angle`` at y = 0 over the model's
    range |beta| < 90 deg, where cos(beta) > 0 (one atan and a division cost less than an atan2)."""
    if kinematics == "exact":
        return ca.atan((ca.sin(beta) + p.x * kappa) / ca.cos(beta)) - p.steer * delta
    return beta + p.x * kappa - p.steer * delta


def drive_vector(setup: TyreSetup, n: int) -> ca.DM:
    """The traction's share per axle as a casadi column (the setup's, else the last axle alone)."""
    split = setup.drive_split if setup.drive_split is not None else (0.0,) * (n - 1) + (1.0,)
    return ca.DM(split)


def exact_balance(p: VehicleParams, beta: Scalar, delta: Scalar, kappa: Scalar, a_y: Scalar, drive: Expr,
                  forces: Callable[[Expr], Expr]) -> tuple[Expr, Expr, Expr, Expr]:
    """The exact single-track equilibrium at (beta, delta) on curvature kappa at lateral acceleration a_y.

    ``forces(alpha)`` gives the axles' lateral forces [N] (tyre model and load transfer), ``drive``
    the traction's split per axle. Returns ``(r, alpha, F, X)``: the residual of the lateral and yaw
    balance relative to M g (and M g times 1 m), the slip angles, lateral forces and the traction per
    axle [N] that the longitudinal balance asks for.
    """
    alpha = slip_angles(p, beta, delta, kappa, "exact")
    F = forces(alpha)
    wheel = p.steer * delta
    c, s = ca.cos(wheel), ca.sin(wheel)
    traction = (ca.sum1(F * s) - p.mass * a_y * ca.sin(beta)) / ca.sum1(drive * c)
    X = drive * traction
    lateral = X * s + F * c
    weight = p.mass * GRAVITY
    r = ca.vertcat((ca.sum1(lateral) - p.mass * a_y * ca.cos(beta)) / weight, ca.sum1(p.x * lateral) / weight)
    return r, alpha, F, X


def traction_work(X: Expr, load: Expr, distance: Scalar = 1.0) -> Expr:
    """Friction work of the traction X [N] per axle over ``distance`` [m]: X^2 / (C_x/F_N * F_N) * S (Eq. 5)."""
    return X**2 / (LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD * load) * distance


def ackermann_angle(delta_c: Scalar, y: Scalar, arm: Scalar, fraction: Scalar) -> Scalar:
    """Road-wheel angle [rad] of a wheel at lateral position y [m] for the virtual centre-wheel angle
    delta_c, its axle ``arm`` [m] ahead of the Ackermann reference line: full Ackermann
    ``tan(delta_w) = tan(delta_c) / (1 - y tan(delta_c) / arm)``, blended with the parallel wheel
    (delta_c) linearly in angle by ``fraction`` in [0, 1]."""
    t = ca.tan(delta_c)
    full = ca.atan2(t, 1 - y * t / arm)
    return delta_c + fraction * (full - delta_c)


# ---------------------------------------------------------------- the two-track model
def wheel_stations(setup: TyreSetup) -> tuple[tuple[int, str, str, float, float, int], ...]:
    """The wheel stations of a two-track setup, front to rear, left before right: tuples
    ``(axle index, side, tyre, side sign, twin offset sign, tyres at the station)``. ``side`` is
    "left" (y > 0) or "right"; ``tyre`` "single" (one tyre, or a twin merged at its centre when no
    twin_spacing is given) or "inner"/"outer" (the twin's tyre nearer to / farther from the centre line)."""
    out = []
    for i, n in enumerate(setup.n_tyres):
        twin = n == 4 and setup.twin_spacing is not None and setup.twin_spacing[i] > 0
        for side, sign in (("left", 1.0), ("right", -1.0)):
            if twin:
                out += [(i, side, "inner", sign, -1.0, 1), (i, side, "outer", sign, 1.0, 1)]
            else:
                out.append((i, side, "single", sign, 0.0, n // 2))
    return tuple(out)


def wheel_labels(setup: TyreSetup, axle_names: Sequence[str]) -> list[dict[str, str]]:
    """``[{axle, side, tyre}]`` of ``wheel_stations`` (results.json ``wheels``)."""
    return [{"axle": axle_names[i], "side": side, "tyre": tyre} for i, side, tyre, *_ in wheel_stations(setup)]


def two_track_state(p: VehicleParams, setup: TyreSetup, beta: Scalar, delta: Scalar, kappa: Scalar, a_y: Scalar, drive: Expr,
                    forces: Callable[[Expr, Expr, int], Expr] | None = None, demand: Scalar | None = None) -> dict[str, Any]:
    """The exact two-track equilibrium at (beta, delta) on curvature kappa at lateral acceleration a_y.

    Each wheel station w of axle i sits at (x_i, y_w), y_w = +-T_i/2 (+- s_i/2 for a twin's tyres),
    carries its side's load (``models.axles.side_loads``: left is the inner side of a left turn)
    spread over the side's tyres, and steers by the Ackermann angle of its hub
    (``ackermann_angle`` of s_i delta at y = +-T_i/2; the twins of a hub share it). Its slip angle
    is ``wheel_slip_angle``, its lateral force the tyre's at that slip and load. Forces: the drive
    axles' traction d_i T spread evenly over their tyres (an open differential), plus each twin
    tyre's scrub (``twin_scrub``). ``forces(alpha, fz, i)`` may replace the tyre model (the linear
    start). Returns a dict: ``r`` (lateral and yaw residual relative to M g), per wheel
    ``alpha``, ``F``, ``X``, ``scrub_work`` [J/m of the CG's path], and per axle ``F_axle`` (the
    axle's lateral forces summed), ``X_axle`` (its traction), ``scrub_axle``.
    """
    stations = wheel_stations(setup)
    n_axles = len(setup.n_tyres)
    demand = a_y if demand is None else demand  # what the balance asks of the tyres (a_y, or a_y with a crossfall's share)
    outer, inner = _side_loads(p, setup, demand)  # the in-plane side force at the CG transfers the load, gravity's share too
    cb, sb = ca.cos(beta), ca.sin(beta)
    rows = []
    for i, _side, tyre, sign, offset, count in stations:
        half_track = setup.track_width[i] / 2
        y_hub = sign * half_track
        y = sign * (half_track + offset * twin_spacing_of(p, setup, i) / 2) if offset else y_hub
        angle = hub_angle(p, setup, i, delta, y_hub)
        alpha = wheel_slip_angle(p.x[i], y, angle, beta, kappa)
        side_load = inner[i] if sign > 0 else outer[i]
        fz = side_load / (setup.n_tyres[i] / 2)  # each tyre of the side
        if setup.roll is not None:  # a lifted side carries 0: its tyres at 1 N as models.axles' (twin scrub is 0/0 at 0)
            fz = ca.fmax(fz, _lifted_load())
        scale = p.cornering_stiffness[i] / setup.reference_stiffness[i]
        F = count * (setup.tyres[i].lateral_force(alpha, fz, scale) if forces is None else forces(alpha, fz, i))
        rows.append({"i": i, "tyre": tyre, "x": p.x[i], "y": y, "angle": angle, "alpha": alpha, "F": F, "fz": fz,
                     "count": count, "speed": (cb - y * kappa) * ca.cos(angle) + (sb + p.x[i] * kappa) * ca.sin(angle)})
    for a, b in zip(rows, rows[1:]):  # a twin's tyres are neighbours: its inner, then its outer
        if a["tyre"] == "inner":
            a["X_scrub"], b["X_scrub"], a["scrub"], b["scrub"] = twin_scrub(a["speed"], b["speed"], a["fz"], b["fz"])
    n_tyres_axle = [sum(r["count"] for r in rows if r["i"] == i) for i in range(n_axles)]
    share = [r["count"] / n_tyres_axle[r["i"]] for r in rows]  # of its axle's traction
    c = [ca.cos(r["angle"]) for r in rows]
    s = [ca.sin(r["angle"]) for r in rows]
    xs = [r.get("X_scrub", 0.0) for r in rows]
    # longitudinal balance: sum (X cos - F sin) = -M a_y sin(beta), X_w = share_w d_i T + scrub_w
    known = sum(xs[k] * c[k] - r["F"] * s[k] for k, r in enumerate(rows))
    per_T = sum(share[k] * drive[r["i"]] * c[k] for k, r in enumerate(rows))
    traction = (-p.mass * demand * sb - known) / per_T
    X = [share[k] * drive[r["i"]] * traction + xs[k] for k, r in enumerate(rows)]
    fy = [X[k] * s[k] + r["F"] * c[k] for k, r in enumerate(rows)]
    fx = [X[k] * c[k] - r["F"] * s[k] for k, r in enumerate(rows)]
    weight = p.mass * GRAVITY
    lateral = sum(fy) - p.mass * demand * cb
    yaw = sum(r["x"] * fy[k] - r["y"] * fx[k] for k, r in enumerate(rows))
    def per_axle(values: Sequence[Expr]) -> Expr:
        return ca.vertcat(*[sum(v for v, r in zip(values, rows) if r["i"] == i) for i in range(n_axles)])
    scrub = [r.get("scrub", 0.0 * r["F"]) for r in rows]
    return {
        "r": ca.vertcat(lateral / weight, yaw / weight),
        "alpha": ca.vertcat(*[r["alpha"] for r in rows]),
        "F": ca.vertcat(*[r["F"] for r in rows]),
        "X": ca.vertcat(*X),
        "scrub_work": ca.vertcat(*scrub),
        "F_axle": per_axle([r["F"] for r in rows]),
        "X_axle": per_axle([share[k] * drive[r["i"]] * traction for k, r in enumerate(rows)]),
        "scrub_axle": per_axle(scrub),
        "lateral_work_axle": per_axle([-r["F"] * r["alpha"] for r in rows]),
        "alpha_axle": per_axle([r["alpha"] * r["count"] / n_tyres_axle[r["i"]] for r in rows]),
        "count": [r["count"] for r in rows],
        "fz": [r["fz"] for r in rows],
        "axle": [r["i"] for r in rows],
    }


def ackermann_of(p: VehicleParams, setup: TyreSetup, i: int) -> Scalar:
    """Axle i's Ackermann fraction: the designed one (``p.ackermann``) or the setup's."""
    designed = getattr(p, "ackermann", None)
    if designed is not None:
        return designed[i]
    assert setup.ackermann is not None  # a two-track setup's
    return setup.ackermann[i]


def twin_spacing_of(p: VehicleParams, setup: TyreSetup, i: int) -> Scalar:
    designed = getattr(p, "twin_spacing", None)
    if designed is not None:
        return designed[i]
    assert setup.twin_spacing is not None  # a two-track setup's
    return setup.twin_spacing[i]


def hub_angle(p: VehicleParams, setup: TyreSetup, i: int, delta: Scalar, y_hub: float) -> Scalar:
    """Road-wheel angle of axle i's hub at y_hub: Ackermann on an axle steered in the study, else s_i delta."""
    centre = p.steer[i] * delta
    if not (setup.steered and setup.steered[i]):
        return centre
    return ackermann_angle(centre, y_hub, p.x[i] - setup.ackermann_reference_x, ackermann_of(p, setup, i))


def twin_scrub(u_inner: Scalar, u_outer: Scalar, fz_inner: Scalar, fz_outer: Scalar) -> tuple[Scalar, Scalar, Scalar, Scalar]:
    """Longitudinal scrub of a twin's two tyres on one hub: (X_inner, X_outer, work_inner, work_outer).

    The tyres turn at one speed, the hub's, but their contact points travel at ``u`` (their ground
    speeds along the wheel, per unit speed of the CG: the path radius of each tyre over the CG's).
    Each tyre slips by ``sigma = (u_h - u) / u`` and carries ``X = C_x sigma`` (C_x =
    ``LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD`` F_z); the hub turns at the speed ``u_h`` at which the
    two forces cancel (nothing drives one tyre against the other), and each tyre's friction work per
    metre of the CG's path is ``X sigma u`` = C_x sigma^2 u (seed Eq. 5 over the tyre's own distance
    u per metre). For equal loads, tyres on path radii R_1 < R_2 (R_2 - R_1 = s for an unsteered twin
    whose hub has no side slip): u_h is the harmonic mean, sigma = +-(R_2 - R_1) / (R_1 + R_2) =
    +-s / (2 R_hub), so the twin's work per metre of the hub's path is C_x s^2 / (2 R_hub^2) per
    tyre pair (C_x of one tyre).
    """
    c_in = LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD * fz_inner
    c_out = LONGITUDINAL_SLIP_STIFFNESS_PER_LOAD * fz_outer
    # hub speed from X_in + X_out = 0 with X = C (u_h - u) / u
    u_h = (c_in + c_out) / (c_in / u_inner + c_out / u_outer)
    s_in, s_out = (u_h - u_inner) / u_inner, (u_h - u_outer) / u_outer
    return c_in * s_in, c_out * s_out, c_in * s_in**2 * u_inner, c_out * s_out**2 * u_outer


def _lifted_load() -> float:

    return LIFTED_LOAD


def _side_loads(p: VehicleParams, setup: TyreSetup, a_y: Scalar) -> tuple[Expr, Expr]:

    return side_loads(p, setup, a_y)


def balance(p: VehicleParams, setup: TyreSetup, beta: Scalar, delta: Scalar, kappa: Scalar, a_y: Scalar, drive: Expr | None = None,
            stiffness: Expr | None = None, demand: Scalar | None = None) -> dict[str, Any]:
    """The exact equilibrium of the setup's model (single or two track) at (beta, delta) on curvature
    kappa: ``r`` (2 residuals relative to M g), per axle ``alpha`` (a two-track axle's: the mean over
    its tyres), ``F`` (lateral force), ``X`` (traction), ``scrub`` (twin scrub work per metre),
    ``lateral_work`` (sum of -F alpha over its tyres, per metre), and for
    the two-track model ``wheels`` (``two_track_state``). ``stiffness``: linear tyres of these per-axle
    stiffnesses instead of the setup's tyres (the linear reference of the existence margin). ``demand``:
    the lateral acceleration the tyres must hold, normal to the path (default a_y; on a crossfall
    a_y cos(phi) + g sin(phi)), which also sets the lateral load transfer (the side force in the road plane
    acts at the CG height, whatever part of it is gravity's)."""

    n = p.x.shape[0]
    drive = drive_vector(setup, n) if drive is None else drive
    if setup.two_track:
        wheel_forces = None if stiffness is None else (lambda a, fz, i: -stiffness[i] / setup.n_tyres[i] * a)
        w = two_track_state(p, setup, beta, delta, kappa, a_y, drive, wheel_forces, demand)
        return {"r": w["r"], "alpha": w["alpha_axle"], "F": w["F_axle"], "X": w["X_axle"], "scrub": w["scrub_axle"],
                "lateral_work": w["lateral_work_axle"], "wheels": w}
    demand = a_y if demand is None else demand
    forces = (lambda a: ax.axle_forces(p, setup, a, demand)) if stiffness is None else (lambda a: -stiffness * a)
    r, alpha, F, X = exact_balance(p, beta, delta, kappa, demand, drive, forces)
    return {"r": r, "alpha": alpha, "F": F, "X": X, "scrub": 0 * X, "lateral_work": -F * alpha}


WALKING_PACE_STEPS = 12  # unrolled Newton steps of the walking-pace state: quadratic from the small-angle start


def walking_pace_state(p: VehicleParams, setup: TyreSetup, delta_ref: Scalar, steps: int = WALKING_PACE_STEPS) -> dict[str, Any]:
    """The steady state at walking pace (V -> 0, a_y = 0) under the steering input ``delta_ref`` [rad], as
    casadi expressions (SX or MX) of the vehicle ``p`` on the setup's own model (single or two track,
    exact kinematics, its tyres): ``beta`` [rad], ``curvature`` kappa and ``radius`` 1/kappa [m] of the
    CG's path, the turn centre ``x_c``, ``y_c`` = R (-sin(beta), cos(beta)) in the body frame [m], the
    ``balance`` at the solution (``balance``: slip angles, forces, per wheel on the two track) and its
    ``residual`` (max |r|, relative to M g).

    As V -> 0 the inertial force M V^2 kappa vanishes: the tyres alone balance, and the slip angles are
    the geometry's (``wheel_slip_angle`` at kappa). Newton on the lateral and yaw balance with unknowns
    (beta, kappa), unrolled ``steps`` times in the graph (exact derivatives), from the small-angle
    kinematic state of the static stiffnesses (C0 beta + C1 kappa = D0 t, C1 beta + C2 kappa = D1 t with
    t = tan(delta_ref): exact for two axles with an unsteered rear)."""


    setup = replace(setup, kinematics="exact")
    C0, C1, C2, D0, D1 = stiffness_moments(replace(p, cornering_stiffness=ax.small_slip_stiffness(p, setup)))
    t = ca.tan(delta_ref)
    det = C0 * C2 - C1**2
    z = ca.vertcat(t * (C2 * D0 - C1 * D1) / det, t * (C0 * D1 - C1 * D0) / det)
    zs: Expr = ca.MX.sym("z", 2) if isinstance(z, ca.MX) else ca.SX.sym("z", 2)
    r = balance(p, setup, zs[0], delta_ref, zs[1], 0.0)["r"]
    newton = zs - ca.solve(ca.jacobian(r, zs), r)
    for _ in range(steps):
        z = ca.substitute(newton, zs, z)
    state = balance(p, setup, z[0], delta_ref, z[1], 0.0)
    beta, kappa = z[0], z[1]
    radius = 1 / kappa
    return {"beta": beta, "curvature": kappa, "radius": radius, "x_c": -radius * ca.sin(beta),
            "y_c": radius * ca.cos(beta), "balance": state, "residual": ca.norm_inf(state["r"])}


def walking_pace_setup(vehicle: Vehicle) -> TyreSetup:
    """The vehicle's tyre setup on the exact kinematics (its traction on the unsteered axles): the model
    ``walking_pace_state`` solves, whichever kinematics the vehicle's other steady states use."""

    return replace(vehicle, kinematics="exact").tyre_setup()


def vehicle_symbols(n: int) -> tuple[VehicleParams, list[ca.SX]]:
    """(VehicleParams of SX symbols, their list): the numbers ``Vehicle.params`` gives, as inputs."""
    sym = {k: ca.SX.sym(k, n) for k in ("x", "cornering_stiffness", "steer", "load")}
    sym.update({k: ca.SX.sym(k) for k in ("mass", "yaw_inertia", "reference_load")})
    return VehicleParams(**sym), list(sym.values())


def vehicle_numbers(vehicle: Vehicle) -> list[Expr]:
    """The vehicle's numbers in the order of ``vehicle_symbols``."""
    p = vehicle.params()
    return [p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load]


def _walking_pace_function(vehicle: Vehicle) -> ca.Function:
    """(vehicle numbers, delta_ref) -> low_speed_state's numbers; built once per tyre setup and axle count."""
    setup, n = walking_pace_setup(vehicle), vehicle.n_axles
    try:
        hash(setup)
    except TypeError:  # an unhashable setup: built without sharing
        return _build_walking_pace(setup, n)
    return _walking_pace_of(setup, n)


@lru_cache(maxsize=64)  # pure memo keyed by content (the setup's value, the axle count); bounded: many setups may pass
def _walking_pace_of(setup: TyreSetup, n: int) -> ca.Function:
    return _build_walking_pace(setup, n)


def _build_walking_pace(setup: TyreSetup, n: int) -> ca.Function:
    p, inputs = vehicle_symbols(n)
    delta_ref = ca.SX.sym("delta_ref")
    st = walking_pace_state(p, setup, delta_ref)
    s = st["balance"]
    if setup.two_track:
        angles = ca.vertcat(*[hub_angle(p, setup, i, delta_ref, sign * setup.track_width[i] / 2)
                              for i, _, _, sign, _, _ in wheel_stations(setup)])
        slips = s["wheels"]["alpha"]
    else:
        angles, slips = p.steer * delta_ref, s["alpha"]
    return ca.Function("low_speed_state", inputs + [delta_ref], [st["beta"], st["curvature"], angles, slips, st["residual"]])


def low_speed_state(vehicle: Vehicle, delta_ref: float) -> dict[str, Any]:
    """``walking_pace_state`` of a Vehicle as numbers: ``beta`` [rad], ``curvature`` kappa and ``radius``
    1/kappa [m] of the CG's path, per wheel station (per axle on the single track) ``wheels``
    (``wheel_labels``; axles on the single track), ``wheel_angles`` (road-wheel angles [rad]) and
    ``slip_angles`` [rad], and ``residual`` (relative to M g)."""

    setup = walking_pace_setup(vehicle)
    beta_, kappa_, angles, slips, residual = _walking_pace_function(vehicle)(*vehicle_numbers(vehicle), delta_ref)
    beta, kappa = float(beta_), float(kappa_)
    if setup.two_track:
        labels = wheel_labels(setup, vehicle.axle_names)
    else:
        labels = [{"axle": name, "side": "centre", "tyre": "axle"} for name in vehicle.axle_names]
    return {"beta": beta, "curvature": kappa, "radius": 1 / kappa if kappa else float("inf"),
            "wheels": labels, "wheel_angles": np.array(angles, float).ravel().tolist(),
            "slip_angles": np.array(slips, float).ravel().tolist(), "residual": float(residual),
            "n_axles": vehicle.n_axles}
