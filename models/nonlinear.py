"""Steady states with saturating tyres: Newton's method on the equilibrium equations.

Unknowns z: (beta, delta) on a fixed path (yaw rate V/R), (beta, omega) under a
fixed steering input. Residual, relative to the weight M g::

    r1 = (sum F_i(alpha_i, a_y) - M a_y) / (M g)
    r2 = sum x_i F_i(alpha_i, a_y) / (M g * 1 m)
    alpha_i = beta + x_i omega / V - s_i delta,   a_y = V omega

with F_i from ``models.axles`` (tyre model and load transfer).

The branch: a homotopy scales the manoeuvre by t (path curvature t/R, or
steering input t delta) through ``STAGES``; it starts from the linear steady
state (each axle's small-slip stiffness at its static load) at t = STAGES[0],
predicts each next stage by scaling, and corrects with Newton steps. So the
solution grows from the linear one and stays on its branch, below the force
peak. The iteration is unrolled in the casadi graph (a fixed number of steps);
the residual is an output, so every caller checks convergence per point.
After the last full Newton step, the derivative of z with respect to any
parameter is the implicit-function-theorem derivative -J^-1 dr/dp up to
O(|r|) (the residual is ~1e-13 at convergence): exact for practical purposes.

``existence_margin`` = det J(z) / det J_linear: 1 at small a_y, 0 at the fold
(the friction limit: no steady state beyond). ``friction_limit`` solves
for the largest a_y on a path with a steady state (IPOPT: maximise a_y subject
to r = 0, no wheel lift and, for linear tyres with mu, no tyre above mu Fz).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from models import axles as ax
from models import kinematics
from models import roll as roll_model
from models._types import Expr, Scalar
from models.maneuvers import KINDS
from models.single_track import curvature_steady_state
from models.vehicle import GRAVITY, VehicleParams

if TYPE_CHECKING:
    from models.vehicle import Vehicle

STAGES = (0.5, 0.8, 0.9, 0.95, 0.98, 1.0)
ITERATIONS = (2, 2, 2, 2, 3, 8)  # Newton steps at each stage (converges to within 0.1 % of the friction limit)
# "fast": few steps straight from the loaded linear start (``solve_fast``), for batches whose points are
# checked one by one (residual, existence margin) and re-solved with the robust schedule where they did not
# converge. A fast schedule is a sequence of steps: "newton"; "chebyshev" (third order: the Newton step
# corrected by the residual's second derivative along it, which costs no transcendental function more, as
# F', F'' of the Magic Formula come from the same atan, sin and cos); "chord" (the residual alone, no slope,
# so no cosine of the Magic Formula: through the last Newton step's Jacobian, or the last Chebyshev step's
# carried to its new point to first order). The start carries the load transfer's loss of stiffness and
# ``SERIES_STEPS`` (one Newton step on the tyres' series, rational) most of their saturation, so two
# Chebyshev steps do more than 2 Newton steps and 1 chord step did (docs/tyres.md): two evaluations of
# the formula instead of three, with the final state's (the check) the third.
NEWTON, CHEBYSHEV, CHORD = "newton", "chebyshev", "chord"
FAST_STEPS = (CHEBYSHEV, CHEBYSHEV)
SERIES_STEPS = 1  # Newton steps on the tyres' series polynomials before FAST_STEPS (``solve_fast``)
FAST_STEPS_WITHOUT_SERIES = (NEWTON, NEWTON, NEWTON, CHORD)  # the two-track model (no series step): from the loaded start alone
SCHEDULES = {"robust": (STAGES, ITERATIONS)}
# The fast schedule graded by the lateral acceleration: the further a_y is below the tyres' friction, the
# nearer the series start is to the root, so fewer steps reach the tolerance. (largest a_y / (mu g), steps)
# in ascending order; above the last bound FAST_STEPS. ``graded_schedule`` names one per speed.
GRADED_STEPS = ((0.05, (NEWTON,)), (0.2, (CHEBYSHEV,)), (0.45, (CHEBYSHEV, CHORD)))
FAST_SCHEDULES = {"fast": None, **{"_".join(("fast",) + steps): steps for _, steps in GRADED_STEPS}}  # name -> steps
P_FIELDS = ("x", "cornering_stiffness", "steer", "load", "mass", "yaw_inertia", "reference_load")


def states(kind: str, z: Expr, t: Scalar, speed: Scalar, value: Scalar) -> tuple[Expr, Expr, Expr]:
    """(delta, beta, yaw_rate) from the unknowns z at homotopy parameter t."""
    if kind == "fixed_path":
        return z[1], z[0], t * speed / value
    if kind == "step_steer":
        return t * value, z[0], z[1]
    if kind == "route":  # value: the curvature; yaw rate V kappa, finite at V = 0 (models.maneuvers._route)
        return z[1], z[0], t * speed * value
    raise KeyError(kind)


def unknowns(kind: str, delta: Scalar, beta: Scalar, yaw_rate: Scalar) -> Expr:
    return ca.vertcat(beta, delta) if kind in ("fixed_path", "route") else ca.vertcat(beta, yaw_rate)


def curvature(kind: str, z: Expr, t: Scalar, speed: Scalar, value: Scalar) -> Scalar:
    """The CG path's curvature kappa = omega / V [1/m] at the unknowns z (finite at V = 0 on a path)."""
    if kind == "fixed_path":
        return t / value
    if kind == "route":
        return t * value
    return z[1] / speed  # step_steer: the yaw rate is the unknown, V > 0


def _residual(p: VehicleParams, setup: ax.TyreSetup, kind: str, z: Expr, t: Scalar, speed: Scalar, value: Scalar,
              forces: Expr | Callable[[Expr], Expr] | None = None) -> Expr:
    delta, beta, yaw = states(kind, z, t, speed, value)
    a_y = speed * yaw
    if setup.exact:  # forces: the linear reference, given as its stiffness, or (single track) a function of alpha
        kappa = curvature(kind, z, t, speed, value)
        if forces is not None and not isinstance(forces, (ca.SX, ca.MX, ca.DM)):
            drive = kinematics.drive_vector(setup, p.x.shape[0])
            return kinematics.exact_balance(p, beta, delta, kappa, a_y, drive, forces)[0]
        return kinematics.balance(p, setup, beta, delta, kappa, a_y, stiffness=forces)["r"]
    alpha = beta + p.x * yaw / speed - p.steer * delta
    F = ax.axle_forces(p, setup, alpha, a_y) if forces is None else forces(alpha)
    weight = p.mass * GRAVITY
    return ca.vertcat((ca.sum1(F) - p.mass * a_y) / weight, ca.sum1(p.x * F) / weight)


def fields(setup: ax.TyreSetup | None = None) -> tuple[str, ...]:
    """The vehicle's inputs of the graphs built here: P_FIELDS, and the setup's design columns."""
    return P_FIELDS + design_fields(setup)


TWO_TRACK_FIELDS = ("ackermann", "twin_spacing")
ROLL_FIELDS = ("roll_stiffness",)


def design_fields(setup: ax.TyreSetup | None = None) -> tuple[str, ...]:
    """The design columns a setup's graphs take as inputs: the two-track model's, the roll model's K."""
    if setup is None:
        return ()
    return (TWO_TRACK_FIELDS if setup.two_track else ()) + (ROLL_FIELDS if setup.roll is not None else ())


def design_default(setup: ax.TyreSetup, key: str) -> ca.DM:
    """A design column's value of the setup (where ``p`` has none)."""
    if key in ROLL_FIELDS:
        assert setup.roll is not None  # design_fields gives the roll model's columns only with it
        return ca.DM(setup.roll.roll_stiffness)
    return ca.DM(getattr(setup, key))


def _symbols(n: int, setup: ax.TyreSetup | None = None) -> tuple[VehicleParams, list[ca.SX]]:
    names = fields(setup)
    sym = {k: ca.SX.sym(k, n) for k in P_FIELDS[:4] + names[len(P_FIELDS):]}
    sym.update({k: ca.SX.sym(k) for k in P_FIELDS[4:]})
    return VehicleParams(**sym), [sym[k] for k in names]


def _args(p: VehicleParams, setup: ax.TyreSetup | None = None) -> list[Expr]:
    """``p``'s values of ``fields(setup)`` (the design columns: the setup's where ``p`` has none)."""
    out = [getattr(p, k) for k in P_FIELDS]
    if setup is not None:  # design_fields(None) is empty
        out += [getattr(p, k) if getattr(p, k, None) is not None else design_default(setup, k) for k in design_fields(setup)]
    return out


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _functions(setup: ax.TyreSetup, kind: str) -> tuple[ca.Function, ca.Function, ca.Function]:
    """Newton step, residual norm and existence margin as casadi Functions (built once per setup and kind)."""
    n = len(setup.tyres)
    p, pargs = _symbols(n, setup)
    z, t, V, value = ca.SX.sym("z", 2), ca.SX.sym("t"), ca.SX.sym("V"), ca.SX.sym("value")
    r = _residual(p, setup, kind, z, t, V, value)
    J = ca.jacobian(r, z)
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    dz = ca.vertcat(J[1, 1] * r[0] - J[0, 1] * r[1], -J[1, 0] * r[0] + J[0, 0] * r[1]) / det
    c_lin = ax.small_slip_stiffness(p, setup)
    r_lin = _residual(p, setup, kind, z, t, V, value, forces=c_lin if setup.exact else lambda a: -c_lin * a)
    J_lin = ca.jacobian(r_lin, z)
    det_lin = J_lin[0, 0] * J_lin[1, 1] - J_lin[0, 1] * J_lin[1, 0]
    ins = [z, t] + pargs + [V, value]
    names = ["z", "t"] + list(fields(setup)) + ["speed", "value"]
    step = ca.Function("newton_step", ins, [z - dz], names, ["z_next"])
    res = ca.Function("residual", ins, [ca.norm_inf(r)], names, ["residual"])
    margin = ca.Function("existence_margin", ins, [det / det_lin], names, ["margin"])
    return step, res, margin


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _step_parts(setup: ax.TyreSetup, kind: str) -> tuple[ca.Function, ca.Function]:
    """(r, J) and r alone at the unknowns z, as casadi Functions of ``_functions``' inputs (the fast
    schedule's Newton and chord steps)."""
    n = len(setup.tyres)
    p, pargs = _symbols(n, setup)
    z, t, V, value = ca.SX.sym("z", 2), ca.SX.sym("t"), ca.SX.sym("V"), ca.SX.sym("value")
    r = _residual(p, setup, kind, z, t, V, value)
    ins = [z, t] + pargs + [V, value]
    names = ["z", "t"] + list(fields(setup)) + ["speed", "value"]
    return (ca.Function("residual_jacobian", ins, [r, ca.jacobian(r, z)], names, ["r", "J"]),
            ca.Function("residual_vector", ins, [r], names, ["r"]))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _series_step(setup: ax.TyreSetup, kind: str) -> ca.Function | None:
    """A Newton step on the equilibrium with each tyre's force its fifth-order series
    (``lateral_force_series``: rational, no transcendental function), as a casadi Function of
    ``_functions``' inputs; None on the two-track model (its wheels' forces are not axle functions)."""
    if setup.two_track:
        return None
    p, pargs = _symbols(len(setup.tyres), setup)
    z, t, V, value = ca.SX.sym("z", 2), ca.SX.sym("t"), ca.SX.sym("V"), ca.SX.sym("value")
    a_y = V * states(kind, z, t, V, value)[2]
    r = _residual(p, setup, kind, z, t, V, value, forces=lambda a: ax.axle_series_forces(p, setup, a, a_y))
    ins = [z, t] + pargs + [V, value]
    return ca.Function("series_step", ins, [z - _solve2(ca.jacobian(r, z), r)],
                       ["z", "t"] + list(fields(setup)) + ["speed", "value"], ["z_next"])


def _solve2(J: Expr, r: Expr) -> Expr:
    """J^-1 r of the 2 x 2 system in closed form (Cramer's rule)."""
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    return ca.vertcat(J[1, 1] * r[0] - J[0, 1] * r[1], -J[1, 0] * r[0] + J[0, 0] * r[1]) / det


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _chebyshev_step(setup: ax.TyreSetup, kind: str) -> ca.Function:
    """``(z, ...) -> (z_next, J_next)``: one Chebyshev step, as a casadi Function of ``_functions``' inputs.

    With d = -J^-1 r the Newton step and H[d, d] the residual's second derivative along it (forward over
    forward mode: the tyres' F'' from the atan, sin and cos of F and F'), z_next = z + d - J^-1 H[d, d] / 2
    converges cubically. J_next = J + dJ/dz [z_next - z] is the Jacobian at z_next to first order, for a
    chord step after it (rational: no formula evaluated at z_next)."""
    p, pargs = _symbols(len(setup.tyres), setup)
    z, t, V, value, v = ca.SX.sym("z", 2), ca.SX.sym("t"), ca.SX.sym("V"), ca.SX.sym("value"), ca.SX.sym("v", 2)
    r = _residual(p, setup, kind, z, t, V, value)
    J = ca.jacobian(r, z)
    d = -_solve2(J, r)
    s = d - 0.5 * _solve2(J, ca.substitute(ca.jtimes(ca.jtimes(r, z, v), z, v), v, d))
    J_next = J + ca.substitute(ca.jtimes(J, z, v), v, s)
    ins = [z, t] + pargs + [V, value]
    return ca.Function("chebyshev_step", ins, [z + s, J_next], ["z", "t"] + list(fields(setup)) + ["speed", "value"],
                       ["z_next", "J_next"])


def solve_fast(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar,
               steps: tuple[str, ...] | None = None) -> tuple[Expr, Expr, Expr]:
    """(delta, beta, yaw_rate) after ``SERIES_STEPS`` Newton steps on the tyres' series and then ``steps``
    ("newton", "chebyshev", "chord", in order; None: ``FAST_STEPS``, or ``FAST_STEPS_WITHOUT_SERIES`` on the
    two-track model) from ``loaded_linear_start``. Unchecked: the caller checks the residual and the existence
    margin at the state (``steady_state.outputs`` gives both)."""
    rj, rv = _step_parts(setup, kind)
    series = _series_step(setup, kind) if SERIES_STEPS else None
    steps = steps or (FAST_STEPS if series is not None else FAST_STEPS_WITHOUT_SERIES)
    if steps[0] == CHORD or any(s not in (NEWTON, CHEBYSHEV, CHORD) for s in steps):
        raise ValueError(f"a fast schedule is newton, chebyshev and chord steps, the first no chord step; not {steps}")
    args = _args(p, setup)
    z = z0 = unknowns(kind, *loaded_linear_start(p, setup, kind, value, speed))
    if series is not None:
        for _ in range(SERIES_STEPS):
            z = series(z, 1.0, *args, speed, value)
        # the series is a start only: where its steps ran off (not finite, or moved the start by more
        # than half of it: past the series' range, near the friction limit), the loaded start
        z = ca.if_else(ca.norm_inf(z - z0) <= 0.5 * ca.norm_inf(z0), z, z0)
    J = None
    for step in steps:
        if step == NEWTON:
            r, J = rj(z, 1.0, *args, speed, value)
            z = z - _solve2(J, r)
        elif step == CHEBYSHEV:
            z, J = _chebyshev_step(setup, kind)(z, 1.0, *args, speed, value)
        else:
            z = z - _solve2(J, rv(z, 1.0, *args, speed, value))
    return states(kind, z, 1.0, speed, value)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _local_stiffness_function(setup: ax.TyreSetup) -> ca.Function:
    p, pargs = _symbols(len(setup.tyres))
    alpha, a_y = ca.SX.sym("alpha", len(setup.tyres)), ca.SX.sym("a_y")
    F = ax.axle_forces(p, setup, alpha, a_y)
    return ca.Function("local_stiffness", [alpha, a_y] + pargs, [-ca.diag(ca.jacobian(F, alpha))])


def linear_start(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar) -> tuple[Expr, Expr, Expr]:
    """The linear steady state with each axle's small-slip stiffness at its static load."""
    pl = replace(p, cornering_stiffness=ax.small_slip_stiffness(p, setup))
    if setup.exact and kind == "fixed_path":  # in curvature form: a circle at standstill starts from its geometry

        delta, beta, _ = curvature_steady_state(pl, 1 / value, speed)
        return delta, beta, speed / value
    return KINDS[kind].steady_state(pl, speed, value)


def loaded_linear_start(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar) -> tuple[Expr, Expr, Expr]:
    """The linear steady state with each axle's small-slip stiffness at its loads of the manoeuvre's
    lateral acceleration (outer and inner side), on a path, where a_y = V^2 kappa is known before the
    solve: the load transfer's loss of axle stiffness is in the start, only the tyres' saturation is
    left to Newton. Under a fixed steering input (a_y unknown): ``linear_start``."""
    if kind not in ("fixed_path", "route") or setup.all_linear:
        return linear_start(p, setup, kind, value, speed)
    a_y = speed * states(kind, ca.DM.zeros(2), 1.0, speed, value)[2]
    pl = replace(p, cornering_stiffness=ax.loaded_small_slip_stiffness(p, setup, a_y))
    if setup.exact and kind == "fixed_path":
        delta, beta, _ = curvature_steady_state(pl, 1 / value, speed)
        return delta, beta, speed / value
    return KINDS[kind].steady_state(pl, speed, value)


def solve(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar,
          schedule: str = "robust") -> tuple[Expr, Expr, Expr]:
    """(delta, beta, yaw_rate) of the steady state on the branch of the linear one (casadi expressions);
    the fast schedule: ``solve_fast``."""
    if schedule in FAST_SCHEDULES:
        return solve_fast(p, setup, kind, value, speed, FAST_SCHEDULES[schedule])
    step = _functions(setup, kind)[0]
    stages, iterations = SCHEDULES[schedule]
    z = unknowns(kind, *linear_start(p, setup, kind, value, speed)) * stages[0]
    t_prev = stages[0]
    for t, n_iter in zip(stages, iterations):
        z = z * (t / t_prev)
        t_prev = t
        for _ in range(n_iter):
            z = step(z, t, *_args(p, setup), speed, value)
    return states(kind, z, 1.0, speed, value)


def graded_schedule(setup: ax.TyreSetup, lateral_acceleration: float) -> str:
    """The fast schedule (a name of ``FAST_SCHEDULES``) for states of lateral acceleration at most
    ``lateral_acceleration`` [m/s^2]: ``GRADED_STEPS`` by its share of the tyres' least friction
    coefficient times g; "fast" (``FAST_STEPS``) above them, on the two-track model (no series step)
    and on tyres without a friction coefficient. Fewer steps are a cost only: the caller checks every
    state and solves those that missed again by the robust schedule."""
    mu = [t.friction_coefficient() for t in setup.tyres]
    if setup.two_track or not mu or any(m is None or m <= 0 for m in mu):
        return "fast"
    share = abs(lateral_acceleration) / (min(m for m in mu if m is not None) * GRAVITY)
    for bound, steps in GRADED_STEPS:
        if share <= bound:
            return "_".join(("fast",) + steps)
    return "fast"


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def branch_function(setup: ax.TyreSetup, kind: str, schedule: str = "robust") -> ca.Function:
    """``(x, C, s, F_N, M, I, F_N0, V, value) -> z``: the unknowns of ``solve`` at one speed, alone.

    The same Newton iteration without the rest of the outputs' graph: a numeric start for an NLP
    that takes the steady states as its variables, at a fraction of the unrolled outputs' build.
    """
    p, pargs = _symbols(len(setup.tyres), setup)
    V, value = ca.SX.sym("V"), ca.SX.sym("value")
    z = unknowns(kind, *solve(p, setup, kind, value, V, schedule))
    return ca.Function(f"branch_{kind}", pargs + [V, value], [z], list(fields(setup)) + ["speed", "value"], ["z"])


def equations(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar, delta: Scalar, beta: Scalar,
              yaw_rate: Scalar) -> Expr:
    """The residual r (2 values, relative to M g) at a state: 0 exactly at a steady state."""
    return _residual(p, setup, kind, unknowns(kind, delta, beta, yaw_rate), 1.0, speed, value)


def residual_norm(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar, delta: Scalar, beta: Scalar,
                  yaw_rate: Scalar) -> Expr:
    """max |r| (relative to M g) at the solution: the convergence check."""
    return _functions(setup, kind)[1](unknowns(kind, delta, beta, yaw_rate), 1.0, *_args(p, setup), speed, value)


def existence_margin(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar, delta: Scalar,
                     beta: Scalar, yaw_rate: Scalar) -> Expr:
    return _functions(setup, kind)[2](unknowns(kind, delta, beta, yaw_rate), 1.0, *_args(p, setup), speed, value)


def local_stiffness(p: VehicleParams, setup: ax.TyreSetup, alpha: Expr, a_y: Scalar) -> Expr:
    """-dF_i/dalpha_i at the operating point, loads held [N/rad]: the linearisation for handling metrics."""
    if setup.all_linear:
        return p.cornering_stiffness
    return _local_stiffness_function(setup)(alpha, a_y, *_args(p))


def friction_limit(vehicle: Vehicle, radius: float) -> dict[str, Any]:
    """Largest lateral acceleration [m/s^2] with a steady state on a path of ``radius`` [m] (see
    ``_friction_limit``); remembered per vehicle and radius, as a run asks for the same ones
    several times (loading, the core, the comparison, the tyres stage)."""
    try:
        return dict(_remembered_limit(vehicle, float(radius)))
    except TypeError:  # an unhashable vehicle: compute
        return _friction_limit(vehicle, radius)


@lru_cache(maxsize=256)  # pure memo: a vehicle's friction limit on a radius, by value; at most 256
def _remembered_limit(vehicle: Vehicle, radius: float) -> dict[str, Any]:
    return _friction_limit(vehicle, radius)


def _friction_limit(vehicle: Vehicle, radius: float) -> dict[str, Any]:
    """Largest lateral acceleration [m/s^2] with a steady state on a path of ``radius`` [m].

    On a fixed path the slip angles depend on the speed only through a_y, so
    the limit is one number per radius. Returns ``{"lateral_acceleration",
    "reason"}``, reason ``saturation`` (the fold of the solution branch, where
    det J = 0), ``wheel_lift`` (an inner side unloads first; the rigid body),
    ``rollover`` (the roll model's static rollover threshold comes first) or ``friction``
    (a linear tyre reaching mu Fz). Method: continuation in a_y along the
    branch from the linear start (tangent predictor, Newton corrector, step
    halving), then Newton on the fold system (r = 0, det J = 0) for the exact
    fold, or a root of 1 - max utilisation for linear tyres.
    """
    f = _limit_functions(vehicle.tyre_setup(), vehicle.n_axles)
    p = vehicle.params()
    pa = [ca.DM(v) for v in _args(p)]  # converted once, not at each of the ~150 calls below
    a_lift = _lift_acceleration(vehicle)
    a_top = min(a_lift, _peak_acceleration(vehicle))
    linear = vehicle.tyre_setup().all_linear
    if linear and not vehicle.tyre_setup().has_friction:
        return {"lateral_acceleration": a_lift, "reason": _lift_reason(vehicle) if np.isfinite(a_lift) else "none"}

    def corrected(z: np.ndarray, a: float) -> np.ndarray | None:
        for _ in range(40):
            r, J = (np.array(v, float) for v in f["rJ"](z, a, *pa, radius))
            if np.max(np.abs(r)) < 1e-13:
                return z
            try:
                z = z - np.linalg.solve(J, r.ravel())
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(z)):
                return None
        return z if np.max(np.abs(np.array(f["rJ"](z, a, *pa, radius)[0]))) < 1e-11 else None

    def ok(z: np.ndarray | None, a: float) -> bool:
        if z is None:
            return False
        margin, util = (float(v) for v in f["check"](z, a, *pa, radius))
        return margin > 0 and (not linear or util <= 1.0)

    a = min(0.05, 0.5 * a_top)
    V = np.sqrt(a * radius)
    d0, b0, _ = (float(v) for v in linear_start(p, vehicle.tyre_setup(), "fixed_path", radius, V))
    z = corrected(np.array([b0, d0]), a)
    if z is None:  # no steady state even at the first, small a_y (a tyre that holds next to nothing)
        return {"lateral_acceleration": 0.0, "reason": "saturation"}
    h = a
    while h > 1e-7 * a:
        a_try = min(a + h, a_top * (1 - 1e-9))
        with np.errstate(all="ignore"):
            z_try = corrected(z + (a_try - a) * np.array(f["tangent"](z, a, *pa, radius)).ravel(), a_try)
        if z_try is not None and ok(z_try, a_try):
            a, z = a_try, z_try
            if a >= a_top * (1 - 1e-9) and a_top == a_lift:
                return {"lateral_acceleration": float(a_lift), "reason": _lift_reason(vehicle)}
            h *= 1.5
        else:
            h /= 2
    if linear:  # utilisation reaches 1 between a and a + 2h
        from scipy.optimize import brentq  # lazy: scipy.optimize costs 0.57 s at start-up

        def excess(a_: float) -> float:
            z_ = corrected(z, a_)
            return 1.0 if z_ is None else float(f["check"](z_, a_, *pa, radius)[1]) - 1.0  # no steady state: past the limit
        return {"lateral_acceleration": brentq(excess, a, a + 4 * h, xtol=1e-12), "reason": "friction"}
    w = np.append(z, a)
    for _ in range(30):  # Newton on the fold system
        g, G = (np.array(v, float) for v in f["fold"](w, *pa, radius))
        if np.max(np.abs(g)) < 1e-12:
            break
        try:
            w = w - np.linalg.solve(G, g.ravel())
        except np.linalg.LinAlgError:
            break
    if np.max(np.abs(np.array(f["fold"](w, *pa, radius)[0]))) < 1e-10 and a - 1e-6 <= w[2] <= a + 10 * h + 1e-6:
        return {"lateral_acceleration": float(w[2]), "reason": "saturation"}
    return {"lateral_acceleration": float(a), "reason": "saturation"}


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def _limit_functions(setup: ax.TyreSetup, n: int) -> dict[str, ca.Function]:
    p, pargs = _symbols(n)
    z, a_y, R = ca.SX.sym("z", 2), ca.SX.sym("a_y"), ca.SX.sym("R")
    weight = p.mass * GRAVITY
    c_lin = ax.small_slip_stiffness(p, setup)
    if setup.exact:
        state = kinematics.balance(p, setup, z[0], z[1], 1 / R, a_y)
        r, alpha = state["r"], state["alpha"]
        r_lin = kinematics.balance(p, setup, z[0], z[1], 1 / R, a_y, stiffness=c_lin)["r"]
    else:
        alpha = z[0] + p.x / R - p.steer * z[1]
        F = ax.axle_forces(p, setup, alpha, a_y)
        r = ca.vertcat((ca.sum1(F) - p.mass * a_y) / weight, ca.sum1(p.x * F) / weight)
        F_lin = -c_lin * alpha
        r_lin = ca.vertcat((ca.sum1(F_lin) - p.mass * a_y) / weight, ca.sum1(p.x * F_lin) / weight)
    J = ca.jacobian(r, z)
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    J_lin = ca.jacobian(r_lin, z)
    det_lin = J_lin[0, 0] * J_lin[1, 1] - J_lin[0, 1] * J_lin[1, 0]
    u_out, u_in = ax.tyre_utilisation(p, setup, alpha, a_y)
    util = ca.mmax(ca.vertcat(u_out, u_in))
    w = ca.vertcat(z, a_y)
    g = ca.vertcat(r, det / det_lin)
    ins = [z, a_y] + pargs + [R]
    return {
        "rJ": ca.Function("rJ", ins, [r, J]),
        "tangent": ca.Function("tangent", ins, [-ca.solve(J, ca.jacobian(r, a_y))]),
        "check": ca.Function("check", ins, [det / det_lin, util]),
        "fold": ca.Function("fold", [w] + pargs + [R], [ca.substitute(g, ca.vertcat(z, a_y), w),
                                                       ca.substitute(ca.jacobian(g, w), ca.vertcat(z, a_y), w)]),
    }


def _lift_acceleration(vehicle: Vehicle) -> float:
    """a_y [m/s^2] at which the first inner side unloads (inf without load transfer); with the roll
    model, the static rollover threshold (the last inner wheel's lift, ``models.roll.rollover``)."""
    if vehicle.cg_height <= 0:
        return float("inf")
    setup = vehicle.tyre_setup()
    if setup.roll is not None:
        return float(roll_model.rollover([a.load for a in vehicle.axles], vehicle.mass, setup.roll).lateral_acceleration)
    loads = np.array([a.load for a in vehicle.axles])
    share = np.array(setup.roll_share) if setup.roll_share is not None else loads / loads.sum()
    per_ay = share * vehicle.mass * vehicle.cg_height / np.array(setup.track_width)
    return float(np.min(loads / 2 / per_ay))


def _lift_reason(vehicle: Vehicle) -> str:
    """The reason of a limit at ``_lift_acceleration``: ``rollover`` with the roll model, else ``wheel_lift``."""
    return "rollover" if vehicle.tyre_setup().roll is not None else "wheel_lift"


def _peak_acceleration(vehicle: Vehicle) -> float:
    """sum of the axles' peak forces without load transfer over M, times 1.5 [m/s^2] (an upper bound)."""
    total = 0.0
    for axle, tyre in zip(vehicle.axles, vehicle.tyre_setup().tyres):
        mu = tyre.friction_coefficient()
        total += (mu if mu is not None else 1.5) * axle.load
    return 1.5 * total / vehicle.mass
