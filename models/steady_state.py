"""Steady-state outputs of the N-axle model as one casadi Function, for any tyre model.

``outputs(p, kind, value, speed, abrasion, distance, setup)`` gives, for one
speed, the steering input, side slip, yaw rate, lateral acceleration, the
per-axle slip angles, lateral forces and wear, the tyre loads and the friction
utilisation. ``setup`` (``models.axles.TyreSetup``: tyre models, tyres per
axle, load transfer) is a constant of the graph; None is the paper's linear
model without load transfer. ``model_function`` wraps ``outputs`` in a
``casadi.Function`` of the vehicle's numbers, so callers evaluate it, call it
on symbols (exact derivatives) or ``map`` it over designs and speeds.

Linear tyres on the small-angle kinematics: the closed-form steady state of ``models.single_track`` (exact;
load transfer does not change a linear axle's force). Any saturating tyre: the
steady state solves ``r(z) = 0`` (``models.nonlinear``) by Newton's method
unrolled in the graph, so its derivatives are those of the implicit function
theorem up to the size of the residual (which is an output).

Wear, the friction-work form of seed Eq. 11::

    W_i = Ab * S * (-F_i * alpha_i) * F_N,i / F_N0

which for a linear tyre is exactly ``Ab * C_i * alpha_i^2 * S * F_N,i / F_N0``.
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from models import axles as ax
from models import kinematics, nonlinear
from models._types import Expr, Scalar
from models.maneuvers import KINDS
from models.single_track import slip_angles, stability_margin
from models.tyres import Linear
from models.vehicle import VehicleParams
from models.wear import friction_work_wear, wear_index

if TYPE_CHECKING:
    from models.vehicle import Vehicle

OUTPUTS = (
    "steer",
    "beta",
    "yaw_rate",
    "lateral_acceleration",
    "slip_angles",
    "lateral_forces",
    "wear",
    "stability_margin",
    "tyre_loads_outer",
    "tyre_loads_inner",
    "friction_work_outer",
    "friction_work_inner",
    "axle_utilisation",
    "friction_utilisation",
    "local_stiffness",
    "residual",
    "existence_margin",
    "lift_margin",
    "longitudinal_forces",
    "longitudinal_work",
    "scrub_work",
    "wheel_slip_angles",  # per wheel station (models.kinematics.wheel_stations); per axle on the single track
    "wheel_lateral_forces",
    "wheel_wear",
)
PER_AXLE = ("slip_angles", "lateral_forces", "wear", "tyre_loads_outer", "tyre_loads_inner", "friction_work_outer",
            "friction_work_inner", "axle_utilisation", "local_stiffness", "longitudinal_forces", "longitudinal_work",
            "scrub_work", "wheel_slip_angles", "wheel_lateral_forces", "wheel_wear")  # the wheel_* rows: per wheel on the two-track model
PARAM_INPUTS = ("x", "cornering_stiffness", "steer", "load", "mass", "yaw_inertia", "reference_load")
INPUTS = PARAM_INPUTS + ("speed", "value", "abrasion", "distance")


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def linear_setup(n_axles: int) -> ax.TyreSetup:
    """The paper's model: linear tyres (stiffness from p), two per axle, no load transfer."""
    return ax.TyreSetup(tyres=(Linear(0.5),) * n_axles, n_tyres=(2,) * n_axles, track_width=(1.0,) * n_axles,
                        reference_stiffness=(1.0,) * n_axles, roll_share=None, cg_height=0.0)


def outputs(p: VehicleParams, kind: str, value: Scalar, speed: Scalar, abrasion: Scalar = 1.0, distance: Scalar = 1.0,
            setup: ax.TyreSetup | None = None, schedule: str = "robust") -> dict[str, Expr]:
    """Steady-state outputs at speed V [m/s] (SI units; see module docstring); ``schedule`` of the
    Newton iteration (``models.nonlinear.SCHEDULES``)."""
    setup = setup or linear_setup(p.x.shape[0])
    if setup.closed_form:
        delta, beta, yaw_rate = KINDS[kind].steady_state(p, speed, value)
        return outputs_at(p, kind, value, speed, delta, beta, yaw_rate, abrasion, distance, setup)
    delta, beta, yaw_rate = nonlinear.solve(p, setup, kind, value, speed, schedule)  # the fast schedule: solve_fast
    out = outputs_at(p, kind, value, speed, delta, beta, yaw_rate, abrasion, distance, setup)
    if kind == "step_steer":
        # Under a fixed input the branch that grows from the linear steady state keeps the linear yaw
        # rate's sign (a_y = 0 is no equilibrium while the input turns the vehicle). Past its fold the
        # homotopy can land on another root, turning the other way: that is no steady state of this
        # branch, so the convergence check (residual) fails there.
        yaw_linear = nonlinear.linear_start(p, setup, kind, value, speed)[2]
        out["residual"] = ca.if_else(yaw_rate * yaw_linear > 0, out["residual"], ca.fmax(out["residual"], 1.0))
    return out


def outputs_at(p: VehicleParams, kind: str, value: Scalar, speed: Scalar, delta: Scalar, beta: Scalar, yaw_rate: Scalar,
               abrasion: Scalar = 1.0, distance: Scalar = 1.0, setup: ax.TyreSetup | None = None) -> dict[str, Expr]:
    """The outputs at a given state (delta, beta, yaw_rate) - a steady state only where ``residual`` is 0.

    An NLP that takes the state as its own variables uses ``state_function`` instead (its equations
    and only what the NLP needs).
    """
    setup = setup or linear_setup(p.x.shape[0])
    if setup.closed_form:
        residual = 0 * speed
        existence = residual + 1
    else:
        residual = nonlinear.residual_norm(p, setup, kind, value, speed, delta, beta, yaw_rate)
        existence = nonlinear.existence_margin(p, setup, kind, value, speed, delta, beta, yaw_rate)
    a_y = speed * yaw_rate
    state = _state(p, setup, kind, value, speed, delta, beta, yaw_rate)
    alpha, traction = state["alpha"], state["X"]
    if setup.two_track:
        force = state["F"]
        wheels = state["wheels"]
        wheel_wear = friction_work_wear(wheels["F"], wheels["alpha"], _per_wheel(p.load, wheels),
                                        p.reference_load, abrasion, distance)
        wear = _per_axle(wheel_wear, wheels, p.x.shape[0])
    elif setup.all_linear:
        force = -p.cornering_stiffness * alpha
        wear = wear_index(p.cornering_stiffness, alpha, p.load, p.reference_load, abrasion, distance)
    else:
        force = ax.axle_forces(p, setup, alpha, a_y)
        wear = friction_work_wear(force, alpha, p.load, p.reference_load, abrasion, distance)
    outer, inner = ax.side_loads(p, setup, a_y)
    half = ca.DM(setup.n_tyres) / 2
    f_out, f_in = ax.side_forces(p, setup, alpha, a_y)
    u_out, u_in = ax.tyre_utilisation(p, setup, alpha, a_y)
    u_axle = ca.fmax(u_out, u_in) if not setup.two_track else wheel_utilisation(p, setup, state["wheels"])
    out = {
        "steer": delta,
        "beta": beta,
        "yaw_rate": yaw_rate,
        "lateral_acceleration": a_y,
        "slip_angles": alpha,
        "lateral_forces": force,
        "wear": wear,
        "stability_margin": stability_margin(p, speed),
        "tyre_loads_outer": outer / half,
        "tyre_loads_inner": inner / half,
        "friction_work_outer": -half * f_out * alpha * distance,
        "friction_work_inner": -half * f_in * alpha * distance,
        "axle_utilisation": u_axle,
        "friction_utilisation": ca.mmax(u_axle),
        "local_stiffness": nonlinear.local_stiffness(p, setup, alpha, a_y),
        "residual": residual,
        "existence_margin": existence,
        "lift_margin": ax.lift_margin(p, setup, a_y),
        "longitudinal_forces": traction,
        "longitudinal_work": kinematics.traction_work(traction, p.load, distance) + state["scrub"] * distance,
        "scrub_work": state["scrub"] * distance,  # the twins' part of it (two-track model)
        "wheel_slip_angles": alpha,
        "wheel_lateral_forces": force,
        "wheel_wear": wear,
    }
    if setup.two_track:
        out.update(wheel_slip_angles=wheels["alpha"], wheel_lateral_forces=wheels["F"], wheel_wear=wheel_wear)
    return out


def _per_wheel(column: Expr, wheels: dict[str, Any]) -> Expr:
    """An axle column repeated for each of the axle's wheel stations."""
    return ca.vertcat(*[column[i] for i in wheels["axle"]])


def _per_axle(values: Expr, wheels: dict[str, Any], n: int) -> Expr:
    return ca.vertcat(*[sum(values[k] for k, i in enumerate(wheels["axle"]) if i == a) for a in range(n)])


def wheel_utilisation(p: VehicleParams, setup: ax.TyreSetup, wheels: dict[str, Any]) -> Expr:
    """Per axle, the two-track model's friction use: a saturating tyre's largest |Fy| / peak over the
    axle's tyres; a linear tyre's (no force moves to its loaded side) the axle's force over mu F_N."""
    rows = []
    for a, tyre in enumerate(setup.tyres):
        ks = [k for k, i in enumerate(wheels["axle"]) if i == a]
        if tyre.friction_coefficient() is None:
            rows.append(0 * p.load[a])
        elif isinstance(tyre, Linear):
            rows.append(ca.fabs(sum(wheels["F"][k] for k in ks)) / tyre.peak_force(p.load[a]))
        else:
            fz = [wheels["fz"][k] for k in ks]
            rows.append(ca.mmax(ca.vertcat(*[ca.fabs(wheels["F"][k] / wheels["count"][k]) / tyre.peak_force(f)
                                             for k, f in zip(ks, fz)])))
    return ca.vertcat(*rows)


def _state(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar, delta: Scalar, beta: Scalar,
           yaw_rate: Scalar) -> dict[str, Any]:
    """Per-axle slip angles ``alpha``, traction ``X`` and twin scrub ``scrub`` (both 0 on the small-angle model),
    and on the two-track model its ``wheels``."""
    if not setup.exact:
        return {"alpha": slip_angles(p, speed, delta, beta, yaw_rate), "X": 0 * p.x, "scrub": 0 * p.x}
    return _exact_state(p, setup, kind, value, speed, delta, beta, yaw_rate)


def _exact_state(p: VehicleParams, setup: ax.TyreSetup, kind: str, value: Scalar, speed: Scalar, delta: Scalar, beta: Scalar,
                 yaw_rate: Scalar) -> dict[str, Any]:
    z = nonlinear.unknowns(kind, delta, beta, yaw_rate)
    kappa = nonlinear.curvature(kind, z, 1.0, speed, value)
    return kinematics.balance(p, setup, beta, delta, kappa, speed * yaw_rate)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def model_function(n_axles_or_setup: int | ax.TyreSetup, kind: str, schedule: str = "robust") -> ca.Function:
    """casadi Function ``(x, C, s, F_N, M, I, F_N0, V, value, Ab, S) -> OUTPUTS`` for one speed.

    Give the number of axles (the paper's linear model) or a ``TyreSetup``.
    """
    setup = n_axles_or_setup if isinstance(n_axles_or_setup, ax.TyreSetup) else linear_setup(n_axles_or_setup)
    n_axles = len(setup.tyres)
    sym, p = _symbols(setup)
    out = outputs(p, kind, sym["value"], sym["speed"], sym["abrasion"], sym["distance"], setup, schedule)
    names = inputs_of(setup)
    return ca.Function(
        f"steady_state_{kind}_{n_axles}",
        [sym[k] for k in names],
        [out[k] for k in OUTPUTS],
        [("steer_gain" if k == "steer" else k) for k in names],  # "steer" names the output
        list(OUTPUTS),
    )


def inputs_of(setup: ax.TyreSetup | None) -> tuple[str, ...]:
    """INPUTS, and after them the setup's design columns (two-track: ackermann, twin_spacing; roll: roll_stiffness)."""
    return INPUTS + nonlinear.design_fields(setup)


def _symbols(setup: ax.TyreSetup) -> tuple[dict[str, ca.SX], VehicleParams]:
    n_axles = len(setup.tyres)
    extra = nonlinear.design_fields(setup)
    sym = {name: ca.SX.sym(name, n_axles) for name in PARAM_INPUTS[:4] + extra}
    sym.update({name: ca.SX.sym(name) for name in PARAM_INPUTS[4:] + INPUTS[len(PARAM_INPUTS):]})
    p = VehicleParams(**{k: sym[k] for k in PARAM_INPUTS + extra})
    return sym, p


def two_track_args(p: VehicleParams, setup: ax.TyreSetup) -> list[Expr]:
    """``p``'s design columns of the setup (``nonlinear.design_fields``: the setup's where it has none)."""
    return nonlinear._args(p, setup)[len(PARAM_INPUTS):]


def evaluate(p: VehicleParams, kind: str, value: Scalar, speeds: Sequence[float], abrasion: Scalar = 1.0, distance: Scalar = 1.0,
             setup: ax.TyreSetup | None = None, schedule: str | tuple[str, ...] = "robust") -> dict[str, Expr]:
    """Outputs at each of ``speeds``, horizontally stacked over the speeds (``schedule``: see ``outputs``;
    a tuple: one per speed, ``nonlinear.graded_schedule``).

    Scalar outputs come back as 1 x n_speeds and per-axle outputs as
    n_axles x n_speeds casadi matrices (DM for numeric ``p``, SX for symbolic).
    """
    n = p.x.shape[0]
    args = [getattr(p, k) for k in PARAM_INPUTS]
    extra = two_track_args(p, setup or linear_setup(n))
    if isinstance(schedule, str):
        res = model_function(setup or n, kind, schedule).map(len(speeds))(*args, ca.DM(list(speeds)).T, value, abrasion,
                                                                            distance, *extra)
        return dict(zip(OUTPUTS, res))
    shape: tuple[int, ...] = getattr(value, "shape", ())
    per_speed = len(shape) == 2 and shape[1] == len(speeds) > 1  # one value per speed (a route's stations)
    cols = [model_function(setup or n, kind, s)(*args, V, value[:, k] if per_speed else value, abrasion, distance, *extra)
            for k, (V, s) in enumerate(zip(speeds, schedule, strict=True))]
    return {name: ca.horzcat(*[c[i] for c in cols]) for i, name in enumerate(OUTPUTS)}


STATE_OUTPUTS = ("wear", "friction_work", "equations", "existence_margin", "lift_margin", "axle_utilisation")


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def state_function(setup: ax.TyreSetup, kind: str) -> ca.Function:
    """casadi Function ``(z, x, C, s, F_N, M, I, F_N0, V, value, Ab, S) -> STATE_OUTPUTS`` at the state z
    of a saturating-tyre vehicle: what an NLP with the steady states as variables needs (its
    objective, equilibrium equations and friction constraints), as ``outputs_at`` gives them."""
    n_axles = len(setup.tyres)
    sym, p = _symbols(setup)
    z = ca.SX.sym("z", 2)
    V, value = sym["speed"], sym["value"]
    delta, beta, yaw = nonlinear.states(kind, z, 1.0, V, value)
    state = _state(p, setup, kind, value, V, delta, beta, yaw)
    alpha = state["alpha"]
    if setup.two_track:
        w = state["wheels"]
        wear = _per_axle(friction_work_wear(w["F"], w["alpha"], _per_wheel(p.load, w), p.reference_load, sym["abrasion"],
                                            sym["distance"]), w, n_axles)
        utilisation = wheel_utilisation(p, setup, w)
        lateral_work = _per_axle(-w["F"] * w["alpha"], w, n_axles)
    else:
        force = ax.axle_forces(p, setup, alpha, V * yaw)
        wear = friction_work_wear(force, alpha, p.load, p.reference_load, sym["abrasion"], sym["distance"])
        lateral_work = -force * alpha
        utilisation = (ca.fmax(*ax.tyre_utilisation(p, setup, alpha, V * yaw)) if setup.all_linear
                       else ca.DM.zeros(n_axles))
    out = {
        "wear": wear,
        "friction_work": lateral_work,  # per axle per metre [J/m], not load-weighted
        "equations": nonlinear.equations(p, setup, kind, value, V, delta, beta, yaw),
        "existence_margin": nonlinear.existence_margin(p, setup, kind, value, V, delta, beta, yaw),
        "lift_margin": ax.lift_margin(p, setup, V * yaw),
        # linear tyres with mu on the exact kinematics: their friction check (a saturating tyre has its fold)
        "axle_utilisation": utilisation,
    }
    # the equations, the existence margin and the wear each compute the axle forces: merged once here,
    # every NLP that maps this function over its speeds is that much smaller (and so its derivatives)
    return ca.Function(f"state_outputs_{kind}_{n_axles}", [z] + [sym[k] for k in inputs_of(setup)],
                       ca.cse([out[k] for k in STATE_OUTPUTS]))


def state_evaluate(p: VehicleParams, kind: str, value: Scalar, speeds: Sequence[float], z: Expr, abrasion: Scalar = 1.0,
                   distance: Scalar = 1.0, setup: ax.TyreSetup | None = None) -> dict[str, Expr]:
    """``state_function`` at each speed for the unknowns z (2 x n_speeds: (beta, delta) on a fixed path,
    (beta, yaw_rate) under a step steer), stacked like ``evaluate`` (per-axle wear n_axles x n_speeds)."""
    setup = setup or linear_setup(p.x.shape[0])
    f = state_function(setup, kind).map(len(speeds))
    args = [z] + [getattr(p, k) for k in PARAM_INPUTS] + [ca.DM(list(speeds)).T, value, abrasion, distance]
    return dict(zip(STATE_OUTPUTS, f(*args, *two_track_args(p, setup))))


def vehicle_outputs(vehicle: Vehicle, kind: str, value: Scalar, speeds: Sequence[float], abrasion: Scalar = 1.0,
                    distance: Scalar = 1.0) -> dict[str, np.ndarray]:
    """Numeric outputs of a ``Vehicle`` with its own tyres (a clean entry point for other callers)."""
    return {k: ca.DM(v).full() for k, v in
            evaluate(vehicle.params(), kind, value, speeds, abrasion, distance, vehicle.tyre_setup()).items()}


__all__ = ["OUTPUTS", "PER_AXLE", "evaluate", "model_function", "outputs", "outputs_at", "state_evaluate", "vehicle_outputs"]
