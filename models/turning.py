"""Low-speed geometry: road-wheel angles, the turning circle and the swept path of a 90 deg turn.

Everything is a casadi expression of the vehicle's design numbers (``VehicleParams``: axle x,
cornering stiffness, steer gains), with the geometry the design does not move (track widths,
twin spacing, locks, Ackermann fractions, body) taken from the ``Vehicle`` as constants, so the
turning circle and the swept width can bound an optimisation with exact derivatives.

Conventions: body frame with x ahead of the CG and y to the left; a left turn (turn centre at
y > 0), so the inner wheels are at y = +track_width/2 and the outer ones at y = -track_width/2.

**Road-wheel angles.** Axle i's virtual centre-wheel angle is ``delta_c = s_i delta_ref``; a wheel
at lateral offset y turns to the full-Ackermann angle ``tan(delta_w) = tan(delta_c) / (1 - y
tan(delta_c) / L_a)`` (``L_a`` the axle's distance ahead of the Ackermann reference line, by
default the mean x of the unsteered axles), blended linearly in angle with the parallel angle
``delta_c`` by the axle's ``ackermann`` fraction.

**The walking-pace turn centre** (``models.kinematics.walking_pace_state``). As V -> 0 the steady
state is a rigid rotation about a centre; the inertial force M V^2/R vanishes and the tyres alone
must balance. It is the study's own model solved at walking pace: single or two track (each wheel
at y = +-track_width/2, Ackermann angles on the steered axles, twin tyres and their scrub), exact
kinematics, the study's tyres, the longitudinal components of the lateral forces carried by the
drive axles' traction. The turn centre is at ``(x_c, y_c) = R (-sin(beta), cos(beta))``. For a
2-axle vehicle whose rear axle is unsteered the rear slip is zero and the centre is on the rear
axle line; for a tandem it lies between its axles, where the two axles' scrub forces balance the
front axles'.

**The turning circle** (``turning_circle``): at the largest ``delta_ref`` at which no steered
axle's inner road wheel passes its lock (the first axle's inner wheel at full lock, unless
another axle reaches its own lock first; the minimum over the axles is a smooth minimum,
``smooth_min``, so a design crossing from one limiting axle to another has no kink), the
distances from the turn centre to

- the outer tyres (the largest: kerb-to-kerb radius),
- the body's outer corners (the largest: wall-to-wall radius),
- the body's inner side (the smallest: inner radius; 0 if the centre lies under the body).

**The swept path of a 90 deg turn** (``swept_path``): the low-speed swept path of the Australian
performance-based standards (NTC, *Performance Based Standards Scheme - The Standards and Vehicle
Assessment Rules*, low-speed swept path: the maximum width of the swept path in a 90 deg turn on a
12.5 m radius). A guide point (the body's front outer corner, or the outer steer tyre as the PBS
rules do) follows a straight entry, a 90 deg arc of 12.5 m radius and a straight exit. The rear of
the vehicle is a no-slip point Q on the centre line abreast the walking-pace turn centre (for two
axles the rear axle, for a tandem near its centre: the equivalent wheelbase of the V -> 0 state),
whose velocity stays along the body axis. With the guide P at (l, y_P) from Q in the body frame
and P moving along the path's heading theta(sigma) at unit speed, the body heading psi obeys the
tractrix equation ``d psi / d sigma = sin(theta - psi) / l`` (independent of y_P), integrated with
fixed-step RK4 from psi = 0 (vehicle straight on the entry). The swept width is the largest
distance, over the whole manoeuvre, from the guide's path inward to the body: to the path's arc
``R - |q - O|`` inside the turn's quarter, the exit line beyond it, the entry line before it; the
body's inner side is sampled at ``SIDE_SAMPLES`` points plus its point nearest the arc centre
(exact within the quarter). Out-swing of the body's outer rear corner beyond the guide's path
(tail swing, a separate PBS standard) is not part of it.

Validity: kinematics exact at any angle; the study's model and tyres at walking pace (at V -> 0 the
slip angles are geometric, so with linear tyres the turn centre depends on the stiffnesses only
through their ratios); on the single-track model the track enters the radii, not the balance; no
tyre compliance of the body's path beyond the slip angles; flat road.

Numbers (``turning_circle_of``, ``swept_width_of``, ``tightest_radius``, ``eu_circle_check``) come
from casadi Functions of the vehicle's numbers built once per geometry (``numeric_function``); the swept
width's loops its RK4 step (``_swept_function``), the same numbers as the unrolled graph of ``swept_path``.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Any, cast

import casadi as ca
import numpy as np

from models._types import Expr, Scalar
from models.kinematics import vehicle_numbers, vehicle_symbols, walking_pace_setup, walking_pace_state
from models.vehicle import VehicleParams

if TYPE_CHECKING:
    from models.axles import TyreSetup
    from models.vehicle import Vehicle

INVERSE_STEPS = 8  # road-wheel angle -> centre angle of a blended Ackermann linkage
SMOOTH_MIN_WIDTH = 1e-3  # rad: the limiting lock as a smooth minimum over the axles (smooth_min)
LARGE_INPUT = 10.0  # rad: the "limit" of an unsteered axle with a lock (never the minimum)
EU_OUTER_RADIUS = 12.5  # m, Council Directive 96/53/EC, Annex I, 1.5
EU_INNER_RADIUS = 5.3  # m, same
PBS_RADIUS = 12.5  # m, guide-point radius of the low-speed swept path
ARC_STEPS = 90  # RK4 steps of the 90 deg arc
EXIT_STEPS = 90  # RK4 steps of the exit straight, 4 tractrix lengths long
EXIT_LENGTHS = 4.0
SIDE_SAMPLES = 9


@dataclass(frozen=True)
class Geometry:
    """What the design does not move, per axle (tuples front to rear) and of the body [m, rad]."""

    half_track: tuple[float, ...]  # 0 where no track width is given (the single track's road wheel)
    half_twin: tuple[float, ...]  # 0 for single tyres
    lock: tuple[float | None, ...]  # rad; None = no lock
    ackermann: tuple[float, ...]
    reference_x: float | None
    body_length: float | None  # None: no body given (the lock's tightest radius only)
    body_width: float | None
    front_overhang: float | None
    setup: TyreSetup | None = None  # the vehicle's: the model the walking-pace state is solved on

    def body(self) -> tuple[float, float, float]:
        """(length, width, front overhang) [m]; only geometries made with a body have them (``geometry_of``)."""
        assert self.body_length is not None and self.body_width is not None and self.front_overhang is not None
        return self.body_length, self.body_width, self.front_overhang


def geometry_of(vehicle: Vehicle, body: bool = True) -> Geometry | None:
    """The vehicle's low-speed geometry; None without a lock on a steered axle, or (``body``) without a body."""
    if (body and vehicle.body is None) or not any(a.max_steer_deg is not None and a.steer != 0 for a in vehicle.axles):
        return None
    b = vehicle.body
    return Geometry(
        half_track=tuple(0.5 * (a.track_width or 0.0) for a in vehicle.axles),
        half_twin=tuple(0.5 * (a.twin_spacing or 0.0) if a.tyres == 4 else 0.0 for a in vehicle.axles),
        lock=tuple(math.radians(a.max_steer_deg) if a.max_steer_deg is not None else None for a in vehicle.axles),
        ackermann=tuple(float(a.ackermann) for a in vehicle.axles),
        reference_x=vehicle.ackermann_reference_x,
        body_length=b.length if b else None, body_width=b.width if b else None,
        front_overhang=b.front_overhang if b else None, setup=walking_pace_setup(vehicle),
    )


def reference_x(p: VehicleParams, geometry_or_x: Geometry | Scalar | None) -> Scalar:
    """x of the Ackermann reference line: given, else the mean x of the unsteered axles (of the design)."""
    given = geometry_or_x.reference_x if isinstance(geometry_or_x, Geometry) else geometry_or_x
    if given is not None:
        return given
    unsteered = ca.if_else(p.steer == 0, 1, 0) if isinstance(p.steer, ca.SX) else ca.DM(np.array(p.steer) == 0)
    return ca.sum1(unsteered * p.x) / ca.fmax(ca.sum1(unsteered), 1)


def full_ackermann(delta_c: Scalar, y: Scalar, arm: Scalar) -> Scalar:
    """tan(delta_w) = tan(delta_c) / (1 - y tan(delta_c) / arm), written so it stays finite
    (``arm`` = L_a, signed; the quadrant of delta_c is kept)."""
    s = ca.sign(arm)
    return ca.atan2(s * arm * ca.sin(delta_c), s * (arm * ca.cos(delta_c) - y * ca.sin(delta_c)))


def wheel_angle(delta_c: Scalar, y: Scalar, arm: Scalar, fraction: Scalar) -> Scalar:
    """Road-wheel angle [rad] at lateral offset y of an axle with centre angle delta_c."""
    if isinstance(fraction, (int, float)) and fraction == 0:
        return delta_c
    return (1 - fraction) * delta_c + fraction * full_ackermann(delta_c, y, arm)


def centre_angle(delta_w: Scalar, y: Scalar, arm: Scalar, fraction: Scalar) -> Scalar:
    """The centre angle whose wheel at offset y turns to delta_w (Newton on ``wheel_angle``)."""
    if isinstance(fraction, (int, float)) and fraction == 0:
        return delta_w
    s = ca.sign(arm)
    exact_full = ca.atan2(s * arm * ca.sin(delta_w), s * (arm * ca.cos(delta_w) + y * ca.sin(delta_w)))
    dc = (1 - fraction) * delta_w + fraction * exact_full
    d: Expr = ca.SX.sym("d") if not isinstance(delta_w, ca.MX) else ca.MX.sym("d")
    for _ in range(INVERSE_STEPS):
        g = wheel_angle(dc, y, arm, fraction) - delta_w
        dg = ca.substitute(ca.jacobian(wheel_angle(d, y, arm, fraction), d), d, dc)
        dc = dc - g / dg
    return dc


def low_speed_state(p: VehicleParams, g: Geometry, delta_ref: Scalar) -> dict[str, Expr]:
    """The walking-pace state of the geometry's model (``models.kinematics.walking_pace_state``)."""
    assert g.setup is not None  # geometry_of gives every geometry its setup
    return walking_pace_state(p, g.setup, delta_ref)


def lock_input(p: VehicleParams, g: Geometry) -> Scalar:
    """The largest steering input delta_ref [rad] at which no steered axle's inner road wheel passes its lock."""
    x_ref = reference_x(p, g)
    limits = []
    for i, lock in enumerate(g.lock):
        if lock is None:
            continue
        s = p.steer[i]
        target = ca.sign(s) * lock  # a counter-steered axle turns the other way; its inner wheel is still at y > 0
        dc = centre_angle(target, g.half_track[i], p.x[i] - x_ref, g.ackermann[i])
        limits.append(ca.if_else(s != 0, dc / ca.if_else(s != 0, s, 1), LARGE_INPUT))
    return smooth_min(limits)


def smooth_min(values: Sequence[Scalar], width: float = SMOOTH_MIN_WIDTH) -> Scalar:
    """min of ``values`` as a log-sum-exp: smooth where the minimum passes from one to another (a design
    moving a second axle's gain across the ratio of the locks), so IPOPT sees no kink. Exact to rounding
    where the values differ by more than 40 ``width``; at most ``width`` ln(n) below the minimum."""
    if len(values) == 1:
        return values[0]
    low = values[0]
    for v in values[1:]:
        low = ca.fmin(low, v)
    return low - width * ca.log(sum(ca.exp(-(v - low) / width) for v in values))


def _radii_at(p: VehicleParams, g: Geometry, state: dict[str, Expr]) -> tuple[Scalar, Scalar, Scalar]:
    xc, yc = state["x_c"], state["y_c"]
    n = p.x.shape[0]
    kerb = None
    for i in range(n):
        y_out = -(g.half_track[i] + g.half_twin[i])
        r = ca.hypot(p.x[i] - xc, yc - y_out)
        kerb = r if kerb is None else ca.fmax(kerb, r)
    body_length, body_width, front_overhang = g.body()
    x_front = p.x[0] + front_overhang
    x_rear = x_front - body_length
    w2 = body_width / 2
    wall = ca.fmax(ca.hypot(x_front - xc, yc + w2), ca.hypot(x_rear - xc, yc + w2))
    dx = ca.fmax(ca.fmax(x_rear - xc, xc - x_front), 0)
    inner = ca.sqrt(dx**2 + ca.fmax(yc - w2, 0) ** 2 + 1e-30)
    return kerb, wall, inner


def turning_circle(p: VehicleParams, g: Geometry) -> dict[str, Scalar]:
    """Turning circle at full lock, walking pace: kerb_to_kerb_radius, wall_to_wall_radius, inner_radius [m],
    and the state it rests on (steer_input, beta, turn centre x_c, y_c, residual); casadi expressions."""
    d_ref = lock_input(p, g)
    state = low_speed_state(p, g, d_ref)
    kerb, wall, inner = _radii_at(p, g, state)
    return {"kerb_to_kerb_radius": kerb, "wall_to_wall_radius": wall, "inner_radius": inner,
            "steer_input": d_ref, "beta": state["beta"], "x_c": state["x_c"], "y_c": state["y_c"],
            "residual": state["residual"]}


def _path_heading(sigma: Scalar, arc_length: Scalar) -> Scalar:
    return ca.fmin(sigma, arc_length) / PBS_RADIUS


def _inward_distance(qx: Scalar, qy: Scalar, turn: float) -> Scalar:
    """Distance of q inward from the guide's path: the entry along y = 0 up to (0, 0), the arc of radius R
    about O = (0, R) through the angle ``turn``, the exit straight from its end E; a point is measured
    against the piece whose region (before the start radius, within the arc's sector, past the end
    radius) holds it."""
    radius = PBS_RADIUS
    ex, ey = radius * math.sin(turn), radius * (1 - math.cos(turn))
    arc = radius - ca.hypot(qx, qy - radius)
    past_end = (qx - ex) * math.cos(turn) + (qy - ey) * math.sin(turn) > 0
    exit_distance = -(qx - ex) * math.sin(turn) + (qy - ey) * math.cos(turn)
    before_start = ca.logic_and(qx < 0, qy < radius)  # the entry's side of O (turns up to 180 deg)
    return ca.if_else(before_start, qy, ca.if_else(past_end, exit_distance, arc))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _body_widths(turn_deg: float) -> ca.Function:
    """(sigma, psi, arc_length, l, y_P, x_q, x_rear, x_front, w/2) -> the largest inward distance of the
    body's inner side from the guide's path, with the guide at arc length sigma and the body at heading psi."""
    turn = math.radians(turn_deg)
    sigma, heading, arc_length, length, gy, x_q, x_rear, x_front, w2 = (ca.SX.sym(n) for n in
                                                                          "s psi arc l gy xq xr xf w2".split())
    theta = _path_heading(sigma, arc_length)
    past = ca.fmax(sigma - arc_length, 0)
    px = PBS_RADIUS * ca.sin(theta) + past * math.cos(turn)
    py = PBS_RADIUS * (1 - ca.cos(theta)) + past * math.sin(turn)
    c, s = ca.cos(heading), ca.sin(heading)
    qx = px - (c * length - s * gy)  # Q from the guide: P = Q + R(psi) (l, y_P)
    qy = py - (s * length + c * gy)
    out = []
    for k in range(SIDE_SAMPLES):
        lx = x_rear + (x_front - x_rear) * k / (SIDE_SAMPLES - 1) - x_q
        out.append(_inward_distance(qx + c * lx - s * w2, qy + s * lx + c * w2, turn))
    # the inner side's point nearest the arc centre (0, R): exact where it lies in the turn's quarter
    lam = ca.fmin(ca.fmax(c * (0 - qx) + s * (PBS_RADIUS - qy), x_rear - x_q), x_front - x_q)
    out.append(_inward_distance(qx + c * lam - s * w2, qy + s * lam + c * w2, turn))
    width = out[0]
    for w in out[1:]:
        width = ca.fmax(width, w)
    return ca.Function("body_widths", [sigma, heading, arc_length, length, gy, x_q, x_rear, x_front, w2], [width])


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _tractrix_step(turn_deg: float) -> ca.Function:
    """One RK4 step of d psi/d sigma = sin(theta - psi)/l on the state (psi, sigma, widest so far)."""
    state, h = ca.SX.sym("state", 3), ca.SX.sym("h")
    params = [ca.SX.sym(n) for n in "arc l gy xq xr xf w2".split()]
    arc_length, length = params[0], params[1]
    psi, sigma = state[0], state[1]

    def rate(sg: Scalar, heading: Scalar) -> Scalar:
        return ca.sin(_path_heading(sg, arc_length) - heading) / length

    k1 = rate(sigma, psi)
    k2 = rate(sigma + h / 2, psi + h / 2 * k1)
    k3 = rate(sigma + h / 2, psi + h / 2 * k2)
    k4 = rate(sigma + h, psi + h * k3)
    psi_next = psi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    width = ca.fmax(state[2], _body_widths(turn_deg)(sigma + h, psi_next, *params))
    return ca.Function("tractrix_step", [state, h] + params, [ca.vertcat(psi_next, sigma + h, width)])


def swept_path(p: VehicleParams, g: Geometry, guide: str = "front_outer_corner", turn_deg: float = 90.0) -> dict[str, Scalar]:
    """Swept width [m] of the turn (90 deg) whose guide point follows a 12.5 m radius (module docstring).

    ``guide``: ``front_outer_corner`` (the body's) or ``outer_steer_tyre`` (the first axle's outer tyre
    centre); ``turn_deg`` up to 180. Returns dict: swept_width, no-slip point ``x_q`` [m] and tractrix
    length ``length`` [m] (guide ahead of the no-slip point).
    """
    start = _swept_start(p, g, guide, turn_deg)
    step = _tractrix_step(turn_deg)
    state, params = start["state"], start["params"]
    for n_steps, h in zip((ARC_STEPS, EXIT_STEPS), start["steps"]):
        for _ in range(n_steps):
            state = step(state, h, *params)
    return {"swept_width": state[2], "x_q": start["x_q"], "length": start["length"]}


def _swept_start(p: VehicleParams, g: Geometry, guide: str, turn_deg: float) -> dict[str, Any]:
    """What ``swept_path`` integrates from: the tractrix's first state (psi, sigma, widest), its parameters, the
    step length of the arc and of the exit, the no-slip point and the tractrix length."""
    x_q = low_speed_state(p, g, lock_input(p, g))["x_c"]
    body_length, body_width, front_overhang = g.body()
    w2 = body_width / 2
    x_front = p.x[0] + front_overhang
    x_rear = x_front - body_length
    if guide == "front_outer_corner":
        gx, gy = x_front, -w2
    else:
        gx, gy = p.x[0], -(g.half_track[0] + g.half_twin[0])
    length = gx - x_q
    arc_length = PBS_RADIUS * math.radians(turn_deg)
    params = (arc_length, length, gy, x_q, x_rear, x_front, w2)
    state = ca.vertcat(0 * length, 0 * length, _body_widths(turn_deg)(0 * length, 0 * length, *params))
    return {"state": state, "params": params, "steps": (arc_length / ARC_STEPS, EXIT_LENGTHS * length / EXIT_STEPS),
            "x_q": x_q, "length": length}


def _swept_function(g: Geometry, guide: str, turn_deg: float) -> ca.Function:
    """vehicle numbers -> swept width: ``swept_path``'s integration as two ``mapaccum`` loops of its RK4 step
    over the start's numbers. The same operations in the same order as the unrolled graph (the same numbers),
    at a fraction of its build: 180 steps copied into one graph take most of a turning-circle stage."""
    p, inputs = vehicle_symbols(len(g.lock))
    start = _swept_start(p, g, guide, turn_deg)
    params = [ca.SX(x) for x in start["params"]]
    begin = ca.Function("swept_start", inputs, [start["state"], *start["steps"], *params])
    numbers = [ca.MX.sym(f"in{k}", x.sparsity()) for k, x in enumerate(inputs)]
    state, h_arc, h_exit, *values = begin(*numbers)
    step = _tractrix_step(turn_deg)
    for n_steps, h in ((ARC_STEPS, h_arc), (EXIT_STEPS, h_exit)):
        state = step.mapaccum(n_steps)(state, h, *values)[:, -1]
    return ca.Function(f"swept_{guide}", numbers, [state[2]])


# ---------------------------------------------------------------- numbers for reports and checks
@dataclass(frozen=True)
class TurningCircle:
    """results.json ``turning_circle`` [m, rad]: at full lock, walking pace (module docstring)."""

    kerb_to_kerb_radius: float
    wall_to_wall_radius: float
    inner_radius: float
    steer_input: float  # delta_ref at full lock
    beta: float
    turn_centre_x: float  # body frame, from the CG
    turn_centre_y: float
    cg_path_radius: float  # the tightest CG path the vehicle can drive [m]


def _tightest(p: VehicleParams, g: Geometry) -> dict[str, Scalar]:
    d_ref = lock_input(p, g)
    return {"radius": low_speed_state(p, g, d_ref)["radius"], "steer_input": d_ref}


def _circle(p: VehicleParams, g: Geometry) -> dict[str, Scalar]:
    out = turning_circle(p, g)
    return {**out, "radius": ca.hypot(out["x_c"], out["y_c"])}


def _eu(p: VehicleParams, g: Geometry) -> tuple[dict[str, Scalar], list[ca.SX]]:
    d = ca.SX.sym("d")
    _, wall, inner = _radii_at(p, g, low_speed_state(p, g, d))
    return {"wall": wall, "inner": inner, "lock": lock_input(p, g)}, [d]


# what: (p, geometry) -> {name: expression}, or (that, the extra inputs it declares)
NUMBERS: dict[str, Callable[[VehicleParams, Geometry], Any]] = {"tightest": _tightest, "circle": _circle, "eu": _eu}
# the swept widths of the 90 deg turn: (guide, turn) of ``_swept_function``; another turn is asked by its guide's name
SWEPT = {"swept_corner": ("front_outer_corner", 90.0), "swept_tyre": ("outer_steer_tyre", 90.0)}


def numeric_function(g: Geometry, what: str, turn_deg: float | None = None) -> tuple[ca.Function, tuple[str, ...]]:
    """(Function of the vehicle's numbers (``models.kinematics.vehicle_numbers``) and of any extra inputs
    ``what`` declares, its output names) for the numbers ``what`` of ``NUMBERS`` or ``SWEPT`` (or the swept
    width of guide ``what`` through ``turn_deg``) on geometry ``g``: built once per geometry, then called as
    often as a scan or a bisection needs."""
    try:
        return _shared_function(g, what, turn_deg)
    except TypeError:  # an unhashable tyre setup: build without sharing
        return _build_function(g, what, turn_deg)


@lru_cache(maxsize=64)  # a scan over tyres or geometry makes a new one per design: keep the memory bounded
def _shared_function(g: Geometry, what: str, turn_deg: float | None) -> tuple[ca.Function, tuple[str, ...]]:
    return _build_function(g, what, turn_deg)


def _build_function(g: Geometry, what: str, turn_deg: float | None) -> tuple[ca.Function, tuple[str, ...]]:
    if what in SWEPT or turn_deg is not None:
        return _swept_function(g, *SWEPT.get(what, (what, cast(float, turn_deg)))), ("swept_width",)
    p, inputs = vehicle_symbols(len(g.lock))
    out = NUMBERS[what](p, g)
    out, extra = out if isinstance(out, tuple) else (out, [])
    return ca.Function(f"geometry_{what}", extra + inputs, list(out.values())), tuple(out)


def _numbers(vehicle: Vehicle, what: str, body: bool = True, turn_deg: float | None = None) -> dict[str, float]:
    g = geometry_of(vehicle, body)
    assert g is not None  # the callers return None without a geometry
    f, names = numeric_function(g, what, turn_deg)
    return dict(zip(names, (float(v) for v in f.call(vehicle_numbers(vehicle)))))


def tightest_radius(vehicle: Vehicle) -> dict[str, float] | None:
    """The CG path radius [m] at full lock, walking pace (needs only the locks): ``radius``, ``steer_input``."""
    if geometry_of(vehicle, body=False) is None:
        return None
    return _numbers(vehicle, "tightest", body=False)


def turning_circle_of(vehicle: Vehicle) -> TurningCircle | None:
    """Numeric turning circle of a Vehicle (None without body or lock)."""
    if geometry_of(vehicle) is None:
        return None
    v = _numbers(vehicle, "circle")
    return TurningCircle(v["kerb_to_kerb_radius"], v["wall_to_wall_radius"], v["inner_radius"], v["steer_input"],
                         v["beta"], v["x_c"], v["y_c"], v["radius"])


def swept_width_of(vehicle: Vehicle, guide: str = "front_outer_corner", turn_deg: float = 90.0) -> float | None:
    """Numeric swept width [m] of a Vehicle (None without body or lock)."""
    if geometry_of(vehicle) is None:
        return None
    if turn_deg == 90.0:
        return _numbers(vehicle, "swept_corner" if guide == "front_outer_corner" else "swept_tyre")["swept_width"]
    return _numbers(vehicle, guide, turn_deg=turn_deg)["swept_width"]


def eu_circle_check(vehicle: Vehicle) -> dict[str, Any] | None:
    """Directive 96/53/EC, Annex I, 1.5: the vehicle turns within a swept circle of 12.5 m outer and
    5.3 m inner radius. The outer radius at full lock (wall to wall) must be at most 12.5 m; then, on
    the circle whose wall-to-wall radius is 12.5 m (a steering input below lock, found by bisection),
    the inner radius must be at least 5.3 m. Numeric (a report, not a design constraint)."""
    g = geometry_of(vehicle)
    if g is None:
        return None
    f, _ = numeric_function(g, "eu")
    numbers = vehicle_numbers(vehicle)

    def at(delta: float) -> tuple[float, float, float]:
        w, i, lock = (float(v) for v in f.call([delta, *numbers]))
        return w, i, lock

    wall_lock, inner_lock, d_lock = at(1.0)
    wall_lock, inner_lock, _ = at(d_lock)
    out: dict[str, Any] = {"outer_radius_limit": EU_OUTER_RADIUS, "inner_radius_limit": EU_INNER_RADIUS,
           "wall_to_wall_radius_at_lock": wall_lock, "inner_radius_at_12_5m": None, "passes": False}
    if wall_lock > EU_OUTER_RADIUS:
        out["reason"] = f"at full lock the body sweeps a {wall_lock:.4f} m outer radius, more than {EU_OUTER_RADIUS} m"
        return out
    lo, hi = 1e-4, d_lock  # wall-to-wall radius falls as the steering input grows
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if at(mid)[0] > EU_OUTER_RADIUS:
            lo = mid
        else:
            hi = mid
    inner = at(hi)[1]
    out.update(inner_radius_at_12_5m=inner, passes=bool(inner >= EU_INNER_RADIUS))
    out["reason"] = (f"on the 12.5 m outer circle the inner radius is {inner:.2f} m "
                     f"({'at least' if inner >= EU_INNER_RADIUS else 'less than'} {EU_INNER_RADIUS} m)")
    return out
