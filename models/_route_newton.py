"""Route stations solved all at once: a fixed number of Newton steps from the linear start.

The robust station solve (``models.route.saturating_station_function``) grows each
station's steady state from the linear one through the homotopy of
``models.nonlinear`` (19 Newton steps). Most stations of a real route need far
fewer: their steady state is close to the small-angle, linear-tyre one. Here
each station takes a fixed number of Newton steps straight from that linear start
(each axle's small-slip stiffness at its static load; ``first_steps``, then
``STEPS`` where that fails the check), as one casadi Function of a station,
mapped over the stations. The graph is the robust one with another schedule:
the same residual, the same outputs, and three numbers per station for the
caller's check (``converged``):

- ``residual``: max |r| relative to M g after the last step;
- ``step``: max |dz| [rad] of the last step (quadratic convergence makes it
  about the square root of the residual before it, so a small one says the
  iteration has settled, not passed through a small residual on its way);
- ``branch``: det J at the solution over det J at the start. It is 1 at small
  slip and falls to 0 at the fold of the linear branch (the friction limit): a
  root reached with the sign of det J changed lies on another branch (a steady
  state beyond the force peak, or another root of the exact kinematics'
  trigonometry at a tight station) and is refused.

A station that fails the check is solved again by the robust homotopy
(``optim.routes._newton``); none is used unchecked.
"""
from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from models._types import Expr
from models.axles import TyreSetup, small_slip_stiffness
from models.route import (
    AXLE_INPUTS,
    PARAM_INPUTS,
    SCALAR_INPUTS,
    STATION_INPUTS,
    STATION_OUTPUTS,
    VEHICLE_INPUTS,
    _curvature_residual,
    _io_name,
    _station_fields,
    axle_longitudinal_forces,
    newton_station_function,
)
from models.single_track import curvature_steady_state
from models.vehicle import VehicleParams
from models.wear import longitudinal_friction_work

STEPS = 5  # full Newton steps from the linear start (4 leave the tightest OpenStreetMap corners to the homotopy)
# The first, cheaper schedule every station takes (``first_steps``); a station that fails the check takes
# STEPS, and then the homotopy. Its last step is a chord step through the last Newton step's Jacobian: it
# costs the residual alone, and after the quadratic convergence before it its size is the error of the
# iterate it starts from, so a small one says the iteration has settled. Linear tyres are nonlinear only
# through the exact kinematics' trigonometry: two Newton steps from the small-angle start. Saturating
# tyres: three from the linear start. (With fewer Newton steps and more chord steps, more stations
# pass with a residual just below RESIDUAL_TOL, about 1e-12, instead of 1e-14.)
FIRST_STEPS_LINEAR = (2, 1)
FIRST_STEPS = (3, 1)
RESIDUAL_TOL = 1e-11  # of M g: the outputs then agree with the homotopy's to ~1e-11 relative
STEP_TOL = 1e-7  # rad: the last Newton step of a settled iteration
BRANCH_MIN = 1e-3  # det J / det J(start): on the start's branch, not at its fold


CHECKS = ("residual", "branch", "step")


Steps = int | tuple[int, int]  # k Newton steps, or (k, m): k Newton steps, then m through the k-th's Jacobian


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def station_function(setup: TyreSetup, steps: Steps = STEPS, outputs: tuple[str, ...] | None = None) -> ca.Function:
    """One station (inputs as ``models.route.stations_function``): ``steps`` Newton steps from the
    linear start (``(k, m)``: k Newton steps, then m chord steps through the k-th step's Jacobian, held);
    outputs ``models.route.STATION_OUTPUTS`` and CHECKS, or only ``outputs`` (names of these, with CHECKS;
    the graph then holds only what they need).

    The graph is written for speed and is the same mathematics as the robust station's: each 2 x 2 Newton
    system solved in closed form (Cramer's rule), the outputs, the residual and det J for the ``branch``
    check evaluated together at the solution (one pass through the residual's graph and its Jacobian), and
    the common subexpressions of the unrolled steps merged (``casadi.cse``: what does not depend on the
    iterate, such as the tyres' coefficients at their loads, is computed once, not once per step)."""
    newton_steps, chord_steps = (steps, 0) if isinstance(steps, int) else steps
    n = len(setup.tyres)
    sym = {k: ca.SX.sym(k, n) for k in VEHICLE_INPUTS[:4] + AXLE_INPUTS}
    sym.update({k: ca.SX.sym(k) for k in VEHICLE_INPUTS[4:] + SCALAR_INPUTS + STATION_INPUTS})
    p = VehicleParams(**{k: sym[k] for k in VEHICLE_INPUTS})
    kappa, speed, cross, drive = sym["curvature"], sym["speed"], sym["crossfall"], sym["drive_split"]
    lin = VehicleParams(**{**{k: sym[k] for k in VEHICLE_INPUTS}, "cornering_stiffness": small_slip_stiffness(p, setup)})
    delta0, beta0, _ = curvature_steady_state(lin, kappa, speed, cross)
    zs = ca.SX.sym("z", 2)
    given = [sym[k] for k in VEHICLE_INPUTS + AXLE_INPUTS] + [kappa, speed, cross]
    res, alpha, _, force, traction, scrub, lateral_work = _curvature_residual(p, setup, zs, kappa, speed, drive, cross)
    jac = ca.jacobian(res, zs)
    residual = ca.Function("r", [zs, *given], [res])
    newton = ca.Function("rj", [zs, *given], [res, jac])
    at_root = ca.Function("at", [zs, *given], [res, _det(jac), alpha, force, traction, scrub, lateral_work])
    z: Expr = ca.vertcat(beta0, delta0)  # the stubs type vertcat's result as Sparsity
    z_prev = z
    if chord_steps and not newton_steps:
        raise ValueError("a chord step needs a Newton step's Jacobian before it")
    det0 = held = None
    for _ in range(newton_steps):
        r, held = newton(z, *given)
        det0 = _det(held) if det0 is None else det0
        z_prev, z = z, z - _solve(held, r)
    for _ in range(chord_steps):
        assert held is not None
        z_prev, z = z, z - _solve(held, residual(z, *given))
    res, det, alpha, force, traction, scrub, lateral_work = at_root(z, *given)
    if det0 is None:  # no step taken: the branch is the start's own
        det0 = det
    out = {
        **_station_fields(p, sym, z, res, alpha, force, traction, scrub, lateral_work),
        "branch": det / det0,  # det J at the solution over det J at the start
        "step": ca.norm_inf(z - z_prev),
    }
    names = tuple(outputs) + tuple(k for k in CHECKS if k not in outputs) if outputs is not None \
        else STATION_OUTPUTS + CHECKS
    label = f"{newton_steps}" if not chord_steps else f"{newton_steps}_{chord_steps}"
    inputs = PARAM_INPUTS + STATION_INPUTS
    return ca.Function(f"route_station_newton_{label}" + ("" if outputs is None else f"_{len(names)}"),
                       [sym[k] for k in inputs], ca.cse([out[k] for k in names]), [_io_name(k) for k in inputs],
                       list(names))


def first_steps(setup: TyreSetup) -> Steps:
    """The first schedule of the setup's stations: FIRST_STEPS_LINEAR on linear tyres, else FIRST_STEPS."""
    return FIRST_STEPS_LINEAR if setup.all_linear else FIRST_STEPS


def _det(J: ca.SX) -> ca.SX:
    return J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]


def _solve(J: ca.SX, r: ca.SX) -> ca.SX:
    """J^-1 r of the 2 x 2 system in closed form (casadi's generic ``solve`` builds a QR factorisation)."""
    return ca.vertcat(J[1, 1] * r[0] - J[0, 1] * r[1], J[0, 0] * r[1] - J[1, 0] * r[0]) / _det(J)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def stations_function(setup: TyreSetup, n_stations: int, steps: Steps = STEPS, parallel: str = "serial",
                      outputs: tuple[str, ...] | None = None) -> ca.Function:
    """``station_function`` mapped over 1 x n_stations rows (``parallel``: casadi's map mode,
    "serial" or "thread")."""
    f = station_function(setup, steps, outputs)
    return f.map(n_stations, parallel, 2) if parallel == "thread" else f.map(n_stations)


def converged(residual: np.ndarray, branch: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Per station (numpy): the fast solve holds (small residual, settled, on the start's branch; a NaN
    fails every comparison)."""
    return (residual < RESIDUAL_TOL) & (step < STEP_TOL) & (branch > BRANCH_MIN)


POLISH_STEPS = 2  # Newton steps from a converged start held constant (see ``polish_function``)
WARM_STEPS = 3  # Newton steps from a nearby design's steady state (see ``warm_function``)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def warm_function(setup: TyreSetup, steps: int = WARM_STEPS) -> ca.Function:
    """``station_function`` (outputs beta, steer and CHECKS) from a given start (inputs ``start``: beta, delta,
    and ``keep`` = 0): for an optimiser's next design, started from the last design's steady state. Quadratic
    convergence from a start within about 1e-2 rad passes the check in three steps; ``branch`` is then det J
    over det J at the start, whose own branch was checked."""
    f = newton_station_function(setup, (1.0,), (steps,), name=f"route_station_warm_{steps}", checks=True, start=True)
    out = dict(zip(f.name_out(), f(*f.sx_in())))
    names = ("beta", "steer") + CHECKS
    return ca.Function(f"{f.name()}_{len(names)}", f.sx_in(), [out[k] for k in names], f.name_in(), list(names))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def polish_function(setup: TyreSetup, steps: int = POLISH_STEPS) -> ca.Function:
    """One station from a given start (a last input ``start``: beta, delta) by ``steps`` Newton steps.

    For exact derivatives through the solve at the price of two steps: with a start z0 that solves the
    station at the design p0 and is held constant (no derivative), the error of k Newton steps is
    O(|p - p0|^(2^k)); two steps make the value, gradient and Hessian in p those of the implicit
    function z(p) at p0 (to O(residual of z0)), as ``casadi.rootfinder``'s implicit-function-theorem
    derivatives are, without the linear solves of its nested sensitivities. ``keep`` = 1 takes no step
    (a start that is no steady state keeps its values, and its residual)."""
    return newton_station_function(setup, (1.0,), (steps,), name=f"route_station_polish_{steps}", start=True)


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def gradient_polish_function(setup: TyreSetup) -> ca.Function:
    """``polish_function`` (outputs lateral_work, longitudinal_work, wear and residual) with one Newton step
    whose Jacobian is a last input ``jacobian`` (2 x 2), given as
    numbers at the start (``jacobian_function``). At a start z0 that solves the station at p0 the step's
    derivative in p is -J^-1 dr/dp, the implicit function's: the value and gradient are exact, with first
    derivatives of the residual only (a step through its own Jacobian also differentiates J, times r = 0)."""
    f = newton_station_function(setup, (1.0,), (1,), name="route_station_polish_gradient", start=True,
                                frozen_jacobian=True)
    out = dict(zip(f.name_out(), f(*f.sx_in())))
    names = ("lateral_work", "longitudinal_work", "wear", "residual")  # what a route's totals need: casadi's
    # derivative of a mapped Function takes every output's sensitivity
    return ca.Function(f"{f.name()}_totals", f.sx_in(), [out[k] for k in names], f.name_in(), list(names))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def weighted_polish_function(setup: TyreSetup) -> ca.Function:
    """``gradient_polish_function`` with a last input ``ds`` [m], the station's step: outputs lateral_work,
    longitudinal_work and wear times ds [J] (a route's totals are their sums) and residual."""
    f = gradient_polish_function(setup)
    sym = f.sx_in() + [ca.SX.sym("ds")]
    out = f(*sym[:-1])
    return ca.Function(f"{f.name()}_ds", sym, [v * sym[-1] for v in out[:3]] + [out[3]], f.name_in() + ["ds"],
                       f.name_out())


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def jacobian_function(setup: TyreSetup) -> ca.Function:
    """(z, inputs of ``station_function``...) -> d residual / dz (2 x 2) at z."""
    f = residual_function(setup)
    sym = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return ca.Function("route_station_jacobian", sym, [ca.jacobian(f(*sym), sym[0])], f.name_in(), ["jacobian"])


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def residual_function(setup: TyreSetup) -> ca.Function:
    """(z = (beta, delta), inputs of ``station_function``...) -> the station's equilibrium residual (2, relative
    to M g), whose root is the steady state: for casadi's rootfinder (first input the unknown)."""
    f = station_function(setup)
    sym = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    named = dict(zip(f.name_in(), sym))
    p = VehicleParams(**{k: named["steer_gain" if k == "steer" else k] for k in VEHICLE_INPUTS})
    z = ca.SX.sym("z", 2)
    r = _curvature_residual(p, setup, z, named["curvature"], named["speed"], named["drive_split"], named["crossfall"])[0]
    return ca.Function("route_station_residual", [z, *sym], [r], ["z", *f.name_in()], ["r"])


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def straight_station_function(n_axles: int) -> ca.Function:
    """One station on a flat straight (curvature and crossfall 0; inputs as ``station_function``): the steady
    state is zero slip in every model, so only the route's tractive force acts; outputs
    ``longitudinal_forces`` and ``longitudinal_work`` (n_axles), as the Newton stations compute them."""
    sym = {k: ca.SX.sym(k, n_axles) for k in VEHICLE_INPUTS[:4] + AXLE_INPUTS}
    sym.update({k: ca.SX.sym(k) for k in VEHICLE_INPUTS[4:] + SCALAR_INPUTS + STATION_INPUTS})
    p = VehicleParams(**{k: sym[k] for k in VEHICLE_INPUTS})
    fx = axle_longitudinal_forces(p, sym["acceleration"], sym["drive_split"], sym["brake_split"],
                                  sym["rolling_resistance"], sym["grade"])
    names = PARAM_INPUTS + STATION_INPUTS
    return ca.Function(f"route_straight_{n_axles}", [sym[k] for k in names],
                       [fx, longitudinal_friction_work(fx, fx / sym["longitudinal_stiffness"], 1.0)],
                       [_io_name(k) for k in names], ["longitudinal_forces", "longitudinal_work"])


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def straight_function(n_axles: int, n: int) -> ca.Function:
    """``straight_station_function`` mapped over 1 x n stations, the vehicle's inputs shared (given once)."""
    f = straight_station_function(n_axles)
    return f.map(f"{f.name()}_{n}", "serial", n, list(range(len(PARAM_INPUTS))), [])
