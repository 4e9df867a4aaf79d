"""Route stations solved all at once: a fixed number of Newton steps from the linear start.

The robust station solve (``models.route.saturating_station_function``) grows each
station's steady state from the linear one through the homotopy of
``models.nonlinear`` (19 Newton steps). Most stations of a real route need far
fewer: their steady state is close to the small-angle, linear-tyre one. Here
each station takes ``STEPS`` full Newton steps straight from that linear start
(each axle's small-slip stiffness at its static load), as one casadi Function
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
(``optim.routes.newton``); none is used unchecked.
"""
from __future__ import annotations

from functools import cache

import casadi as ca

from models.route import (
    AXLE_INPUTS,
    PARAM_INPUTS,
    SCALAR_INPUTS,
    STATION_INPUTS,
    VEHICLE_INPUTS,
    _curvature_residual,
    _io_name,
    axle_longitudinal_forces,
    newton_station_function,
)
from models.vehicle import VehicleParams
from models.wear import longitudinal_friction_work

STEPS = 5  # full Newton steps from the linear start (4 leave the tightest OpenStreetMap corners to the homotopy)
RESIDUAL_TOL = 1e-11  # of M g: the outputs then agree with the homotopy's to ~1e-11 relative
STEP_TOL = 1e-7  # rad: the last Newton step of a settled iteration
BRANCH_MIN = 1e-3  # det J / det J(start): on the start's branch, not at its fold


CHECKS = ("residual", "branch", "step")


@cache
def station_function(setup, steps: int = STEPS, outputs: tuple | None = None) -> ca.Function:
    """One station (inputs as ``models.route.stations_function``): ``steps`` Newton steps from the
    linear start; outputs ``models.route.STATION_OUTPUTS`` and CHECKS, or only ``outputs`` (names of
    these, with CHECKS; the graph then holds only what they need)."""
    f = newton_station_function(setup, (1.0,), (steps,), name=f"route_station_newton_{steps}", checks=True)
    if outputs is None:
        return f
    names = tuple(outputs) + tuple(k for k in CHECKS if k not in outputs)
    out = dict(zip(f.name_out(), f(*f.sx_in())))
    return ca.Function(f"{f.name()}_{len(names)}", f.sx_in(), [out[k] for k in names], f.name_in(), list(names))


@cache
def stations_function(setup, n_stations: int, steps: int = STEPS, parallel: str = "serial",
                      outputs: tuple | None = None) -> ca.Function:
    """``station_function`` mapped over 1 x n_stations rows (``parallel``: casadi's map mode,
    "serial" or "thread")."""
    f = station_function(setup, steps, outputs)
    return f.map(n_stations, parallel, 2) if parallel == "thread" else f.map(n_stations)


def converged(residual, branch, step):
    """Per station (numpy): the fast solve holds (small residual, settled, on the start's branch)."""
    return (residual < RESIDUAL_TOL) & (step < STEP_TOL) & (branch > BRANCH_MIN)


POLISH_STEPS = 2  # Newton steps from a converged start held constant (see ``polish_function``)
WARM_STEPS = 3  # Newton steps from a nearby design's steady state (see ``warm_function``)


@cache
def warm_function(setup, steps: int = WARM_STEPS) -> ca.Function:
    """``station_function`` (outputs beta, steer and CHECKS) from a given start (inputs ``start``: beta, delta,
    and ``keep`` = 0): for an optimiser's next design, started from the last design's steady state. Quadratic
    convergence from a start within about 1e-2 rad passes the check in three steps; ``branch`` is then det J
    over det J at the start, whose own branch was checked."""
    f = newton_station_function(setup, (1.0,), (steps,), name=f"route_station_warm_{steps}", checks=True, start=True)
    out = dict(zip(f.name_out(), f(*f.sx_in())))
    names = ("beta", "steer") + CHECKS
    return ca.Function(f"{f.name()}_{len(names)}", f.sx_in(), [out[k] for k in names], f.name_in(), list(names))


@cache
def polish_function(setup, steps: int = POLISH_STEPS) -> ca.Function:
    """One station from a given start (a last input ``start``: beta, delta) by ``steps`` Newton steps.

    For exact derivatives through the solve at the price of two steps: with a start z0 that solves the
    station at the design p0 and is held constant (no derivative), the error of k Newton steps is
    O(|p - p0|^(2^k)); two steps make the value, gradient and Hessian in p those of the implicit
    function z(p) at p0 (to O(residual of z0)), as ``casadi.rootfinder``'s implicit-function-theorem
    derivatives are, without the linear solves of its nested sensitivities. ``keep`` = 1 takes no step
    (a start that is no steady state keeps its values, and its residual)."""
    return newton_station_function(setup, (1.0,), (steps,), name=f"route_station_polish_{steps}", start=True)


@cache
def gradient_polish_function(setup) -> ca.Function:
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


@cache
def weighted_polish_function(setup) -> ca.Function:
    """``gradient_polish_function`` with a last input ``ds`` [m], the station's step: outputs lateral_work,
    longitudinal_work and wear times ds [J] (a route's totals are their sums) and residual."""
    f = gradient_polish_function(setup)
    sym = f.sx_in() + [ca.SX.sym("ds")]
    out = f(*sym[:-1])
    return ca.Function(f"{f.name()}_ds", sym, [v * sym[-1] for v in out[:3]] + [out[3]], f.name_in() + ["ds"],
                       f.name_out())


@cache
def jacobian_function(setup) -> ca.Function:
    """(z, inputs of ``station_function``...) -> d residual / dz (2 x 2) at z."""
    f = residual_function(setup)
    sym = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return ca.Function("route_station_jacobian", sym, [ca.jacobian(f(*sym), sym[0])], f.name_in(), ["jacobian"])


@cache
def residual_function(setup) -> ca.Function:
    """(z = (beta, delta), inputs of ``station_function``...) -> the station's equilibrium residual (2, relative
    to M g), whose root is the steady state: for casadi's rootfinder (first input the unknown)."""
    f = station_function(setup)
    sym = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    named = dict(zip(f.name_in(), sym))
    p = VehicleParams(**{k: named["steer_gain" if k == "steer" else k] for k in VEHICLE_INPUTS})
    z = ca.SX.sym("z", 2)
    r = _curvature_residual(p, setup, z, named["curvature"], named["speed"], named["drive_split"], named["crossfall"])[0]
    return ca.Function("route_station_residual", [z, *sym], [r], ["z", *f.name_in()], ["r"])


@cache
def straight_function(n_axles: int, n: int) -> ca.Function:
    """Stations on a flat straight (curvature and crossfall 0; inputs as ``stations_function``): the steady
    state is zero slip in every model, so only the route's tractive force acts; outputs
    ``longitudinal_forces`` and ``longitudinal_work`` (n_axles x n), as the Newton stations compute them."""
    sym = {k: ca.MX.sym(k, n_axles) for k in VEHICLE_INPUTS[:4] + AXLE_INPUTS}
    sym.update({k: ca.MX.sym(k) for k in VEHICLE_INPUTS[4:] + SCALAR_INPUTS})
    sym.update({k: ca.MX.sym(k, 1, n) for k in STATION_INPUTS})
    p = VehicleParams(**{k: sym[k] for k in VEHICLE_INPUTS})
    fx = axle_longitudinal_forces(p, sym["acceleration"], sym["drive_split"], sym["brake_split"],
                                  sym["rolling_resistance"], sym["grade"])
    slip = ca.mtimes(ca.diag(1.0 / sym["longitudinal_stiffness"]), fx)
    names = PARAM_INPUTS + STATION_INPUTS
    return ca.Function(f"route_straight_{n_axles}_{n}", [sym[k] for k in names],
                       [fx, longitudinal_friction_work(fx, slip, 1.0)], [_io_name(k) for k in names],
                       ["longitudinal_forces", "longitudinal_work"])
