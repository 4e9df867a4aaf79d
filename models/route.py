"""Wear along a route: each station a steady state on its local curvature at its local speed.

A route is a sequence of stations k with arc-length step ``ds_k`` [m],
curvature ``kappa_k`` [1/m] (signed, 0 = straight), speed ``V_k`` [m/s] and
longitudinal acceleration ``a_k`` [m/s^2]. At each station the vehicle is in
the fixed-path steady state of ``models.single_track.steady_state_path``,
written here in curvature instead of radius: with yaw rate omega = V kappa the
two equilibrium equations are::

    C0 beta - D0 delta = (C1 + M V^2) kappa ... (times -1)
    C1 beta - D1 delta = C2 kappa               ... (times -1)

so beta, delta and the slip angles ``alpha_i = beta + x_i kappa - s_i delta``
are finite at V = 0 (pure kinematics: a tandem scrubs at walking pace) and
zero on a flat straight (kappa = 0): no station is dropped or special-cased.

Crossfall c (signed fraction, positive where the road falls to the right, so
that gravity pulls the vehicle to the right, phi = atan c) adds the lateral
component of gravity in the road plane: the tyres carry
``M (V^2 kappa cos phi + g sin phi)``, which vanishes in a bend banked into the
turn at its balance speed V^2 kappa = -g c, and is M g sin phi on a straight
(shared by the axles as the yaw moment balance says; gravity acts at the CG).
Grade (signed fraction, positive uphill, theta = atan grade) adds M g sin theta
to the longitudinal force. The lateral load transfer (rigid body or roll model, ``models.axles``)
follows the side force in the road plane, M (V^2 kappa cos phi + g sin phi) at the CG height, so on
a straight the downhill wheels carry more. The axle loads (each axle's sides summed) stay the
static ones: the normal load M (g cos phi - V^2 kappa sin phi) differs from M g by 1 - cos phi on a
straight (0.03 % at c = 0.025, 1.1 % at the largest accepted c = 0.15) and by about (a_y/g) sin phi
in a bend (2.4 % at 4 m/s^2 on a 6 % bank), which is not modelled.

Per station and axle, per metre driven (S = 1 m):

- ``lateral_work`` = F_y alpha = C alpha^2 [J/m] (the friction work of the
  seed's Eq. 9 with the linear tyre);
- ``wear`` = the seed's Eq. 11 index, C alpha^2 F_N/F_N0 [J/m with Ab = 1];
- ``longitudinal_work`` = F_x,i beta_x,i (Eq. 5) [J/m]: the tractive force
  M a + rolling resistance is shared over the axles by the drive split when
  positive and by the brake split when negative; the slip ratio is
  F_x,i / C_x,i with the axle's longitudinal slip stiffness C_x,i [N].

``stations_function`` is one casadi Function of N stations written as vector
operations on 1 x N rows (MX: no per-station loop in Python or in casadi's
virtual machine); ``route_function`` integrates its outputs over distance, so
a route's totals have exact derivatives in the vehicle's numbers.
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models import axles as ax
from models import kinematics, nonlinear
from models._types import Expr, Scalar
from models.single_track import crossfall_terms, curvature_steady_state
from models.vehicle import GRAVITY, VehicleParams
from models.wear import longitudinal_friction_work, wear_index

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

VEHICLE_INPUTS = ("x", "cornering_stiffness", "steer", "load", "mass", "yaw_inertia", "reference_load")
AXLE_INPUTS = ("longitudinal_stiffness", "drive_split", "brake_split")  # per axle
SCALAR_INPUTS = ("rolling_resistance",)  # coefficient [-]
STATION_INPUTS = ("curvature", "speed", "acceleration", "crossfall", "grade")
STATION_OUTPUTS = ("steer", "beta", "slip_angles", "lateral_forces", "longitudinal_forces",
                   "lateral_work", "longitudinal_work", "wear")
TOTALS = ("lateral_work", "longitudinal_work", "wear")  # per axle, integrated over distance [J]


def _outer(column: Expr, row: Expr) -> Expr:
    """column (n x 1) times row (1 x N): n x N (casadi has no broadcasting)."""
    return ca.mtimes(column, row)


def axle_longitudinal_forces(p: VehicleParams, acceleration: Expr, drive_split: Expr, brake_split: Expr, rolling_resistance: Scalar,
                             grade: Scalar = 0.0) -> Expr:
    """Per-axle longitudinal tyre force [N]: (M a + c_r M g + M g sin theta) split by drive or brake shares."""
    total = p.mass * acceleration + rolling_resistance * p.mass * GRAVITY + p.mass * GRAVITY * crossfall_terms(grade)[1]
    return _outer(drive_split, ca.fmax(total, 0)) + _outer(brake_split, ca.fmin(total, 0))


def station_outputs(p: VehicleParams, curvature: Expr, speed: Expr, acceleration: Expr, longitudinal_stiffness: Expr,
                    drive_split: Expr, brake_split: Expr, rolling_resistance: Scalar = 0.0, crossfall: Scalar = 0.0,
                    grade: Scalar = 0.0) -> dict[str, Expr]:
    """STATION_OUTPUTS at stations given as 1 x N rows (per-axle outputs n_axles x N)."""
    delta, beta, alpha = curvature_steady_state(p, curvature, speed, crossfall)
    fx = axle_longitudinal_forces(p, acceleration, drive_split, brake_split, rolling_resistance, grade)
    C = ca.diag(p.cornering_stiffness)
    slip_x = ca.mtimes(ca.diag(1.0 / longitudinal_stiffness), fx)  # linear slip stiffness
    return {
        "steer": delta,
        "beta": beta,
        "slip_angles": alpha,
        "lateral_forces": -ca.mtimes(C, alpha),
        "longitudinal_forces": fx,
        "lateral_work": ca.mtimes(C, alpha**2),
        "longitudinal_work": longitudinal_friction_work(fx, slip_x, 1.0),
        "wear": ca.mtimes(ca.diag(wear_index(p.cornering_stiffness, 1.0, p.load, p.reference_load)), alpha**2),
    }


PARAM_INPUTS = VEHICLE_INPUTS + AXLE_INPUTS + SCALAR_INPUTS


def _curvature_residual(p: VehicleParams, setup: ax.TyreSetup, z: Expr, kappa: Scalar, speed: Scalar, drive: Expr | None = None,
                        crossfall: Scalar = 0.0) -> tuple[Expr, Expr, Scalar, Expr, Expr, Expr, Expr]:
    """Equilibrium residual of a station solved by Newton (saturating tyres or the exact kinematics),
    unknowns z = (beta, delta), relative to M g; (residual, alpha, a_y, lateral force, cornering traction,
    twin scrub work per metre, lateral friction work per metre).

    As ``models.nonlinear`` writes it for a fixed path, in curvature form (yaw
    rate V kappa): finite at V = 0 and zero slip at kappa = 0 on a flat road. The exact kinematics
    (``models.kinematics``) shares the traction that holds the turn by ``drive`` (per axle). A
    crossfall c adds its weight's share to what the tyres hold: M (a_y cos(phi) + g sin(phi)), and the
    lateral load transfer follows that side force (at the CG height, gravity's share included).
    """
    a_y = speed**2 * kappa
    cos, sin = crossfall_terms(crossfall)
    demand = a_y * cos + GRAVITY * sin
    if setup.exact:
        b = kinematics.balance(p, setup, z[0], z[1], kappa, a_y, drive, demand=demand)
        return b["r"], b["alpha"], a_y, b["F"], b["X"], b["scrub"], b["lateral_work"]
    alpha = z[0] + p.x * kappa - p.steer * z[1]
    force = ax.axle_forces(p, setup, alpha, demand)  # the load transfer of the side force in the road plane
    weight = p.mass * GRAVITY
    r = ca.vertcat((ca.sum1(force) - p.mass * demand) / weight, ca.sum1(p.x * force) / weight)
    return r, alpha, a_y, force, 0 * p.x, 0 * p.x, -force * alpha


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def saturating_station_function(setup: ax.TyreSetup) -> ca.Function:
    """One station with the tyres of ``setup`` (``models.axles.TyreSetup``): Newton on the equilibrium.

    The homotopy of ``models.nonlinear`` (curvature scaled through its
    ``STAGES``, its Newton steps unrolled in the graph) starts from the linear
    steady state with each axle's small-slip stiffness, so the solution stays on
    the linear branch below the force peak; ``residual`` (max |r|, relative to
    M g) is an output for the caller's convergence check.
    """
    return newton_station_function(setup, nonlinear.STAGES, nonlinear.ITERATIONS)


def newton_station_function(setup: ax.TyreSetup, stages: Sequence[float], iterations: Sequence[int],
                            name: str = "route_station_saturating", checks: bool = False, start: bool = False,
                            frozen_jacobian: bool = False) -> ca.Function:
    """``saturating_station_function`` with the homotopy schedule given: Newton steps ``iterations[j]``
    at curvature and crossfall scaled by ``stages[j]`` (``(1.0,), (k,)``: k steps straight from the
    linear start, no homotopy). ``checks`` adds the outputs ``branch`` (det J at the solution over
    det J at the start: > 0 on the start's branch, 0 at a fold) and ``step`` (max |dz| of the last step).
    ``start``: the iteration starts from an input ``start`` (beta, delta) instead of the linear state,
    and a last input ``keep`` (1: no step taken, the outputs at the start). ``frozen_jacobian`` (with ``start``):
    the steps take the Jacobian of the residual from a further last input ``jacobian`` (2 x 2), held as given."""
    n = len(setup.tyres)
    sym = {k: ca.SX.sym(k, n) for k in VEHICLE_INPUTS[:4] + AXLE_INPUTS}
    sym.update({k: ca.SX.sym(k) for k in VEHICLE_INPUTS[4:] + SCALAR_INPUTS + STATION_INPUTS})
    p = VehicleParams(**{k: sym[k] for k in VEHICLE_INPUTS})
    kappa, speed, cross = sym["curvature"], sym["speed"], sym["crossfall"]
    lin = VehicleParams(**{**{k: sym[k] for k in VEHICLE_INPUTS}, "cornering_stiffness": ax.small_slip_stiffness(p, setup)})
    delta0, beta0, _ = curvature_steady_state(lin, kappa, speed, cross)
    zs, ks, cs = ca.SX.sym("z", 2), ca.SX.sym("k"), ca.SX.sym("c")
    drive = sym["drive_split"]
    r = _curvature_residual(p, setup, zs, ks, speed, drive, cs)[0]
    J = ca.jacobian(r, zs)
    J_given = ca.SX.sym("jacobian", 2, 2)
    newton = ca.Function("newton", [zs, ks, cs, J_given] + [sym[k] for k in VEHICLE_INPUTS] + [speed, drive],
                         [zs - ca.solve(J_given if frozen_jacobian else J, r)])
    det = ca.Function("det", [zs, ks, cs] + [sym[k] for k in VEHICLE_INPUTS] + [speed, drive], [ca.det(J)])
    # the homotopy also for linear tyres on the exact kinematics: at a tight station Newton straight from
    # the small-angle state can land on another root of the trigonometry (a steady state of another branch)
    z_start, keep = ca.SX.sym("start", 2), ca.SX.sym("keep")
    z0: Expr = z_start if start else ca.vertcat(beta0, delta0)
    z = z0 * stages[0]
    t_prev = stages[0]
    det0 = det(z / stages[0], kappa, cross, *[sym[k] for k in VEHICLE_INPUTS], speed, drive)
    z_prev = z
    for t, steps in zip(stages, iterations):
        z = z * (t / t_prev)
        t_prev = t
        for _ in range(steps):
            z_prev = z
            z = newton(z, t * kappa, t * cross, J_given, *[sym[k] for k in VEHICLE_INPUTS], speed, drive)
            if start:
                z = ca.if_else(keep, z_prev, z)
    res, alpha, _, force, traction, scrub, lateral_work = _curvature_residual(p, setup, z, kappa, speed, drive, cross)
    out = {
        **_station_fields(p, sym, z, res, alpha, force, traction, scrub, lateral_work),
        "branch": det(z, kappa, cross, *[sym[k] for k in VEHICLE_INPUTS], speed, drive) / det0,
        "step": ca.norm_inf(z - z_prev),
    }
    names = PARAM_INPUTS + STATION_INPUTS
    outs = STATION_OUTPUTS + ("residual",) + (("branch", "step") if checks else ())
    extra = ([z_start, keep] if start else []) + ([J_given] if frozen_jacobian else [])
    return ca.Function(name, [sym[k] for k in names] + extra, [out[k] for k in outs],
                       [_io_name(k) for k in names] + (["start", "keep"] if start else [])
                       + (["jacobian"] if frozen_jacobian else []), list(outs))


def _station_fields(p: VehicleParams, sym: dict, z: Expr, res: Expr, alpha: Expr, force: Expr, traction: Expr,
                    scrub: Expr, lateral_work: Expr) -> dict:
    """A station's outputs at its solved state ``z`` = (beta, steer), from the curvature residual's parts: the
    fields every station solver gives (``STATION_OUTPUTS`` and the residual)."""
    # the traction that holds the turn (exact kinematics) adds to the route's own tractive force
    fx = traction + axle_longitudinal_forces(p, sym["acceleration"], sym["drive_split"], sym["brake_split"],
                                             sym["rolling_resistance"], sym["grade"])
    return {
        "steer": z[1], "beta": z[0], "slip_angles": alpha, "lateral_forces": force, "longitudinal_forces": fx,
        "lateral_work": lateral_work,
        # the twins' scrub (two-track model) is longitudinal friction work too
        "longitudinal_work": longitudinal_friction_work(fx, fx / sym["longitudinal_stiffness"], 1.0) + scrub,
        "wear": lateral_work * p.load / p.reference_load,  # Eq. 11, friction-work form, S = 1 m
        "residual": ca.norm_inf(res),
    }


def _saturating(setup: ax.TyreSetup | None) -> bool:
    """Stations solved by Newton: saturating tyres or the exact kinematics (else the closed form)."""
    return setup is not None and not setup.closed_form


def _io_name(k: str) -> str:
    return "steer_gain" if k == "steer" else k  # "steer" names the output


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def stations_function(n_axles: int, n_stations: int = 1, setup: ax.TyreSetup | None = None) -> ca.Function:
    """casadi Function (PARAM_INPUTS..., curvature, speed, acceleration, crossfall, grade) -> STATION_OUTPUTS.

    Station inputs are 1 x n_stations rows, per-axle outputs n_axles x n_stations.
    Linear tyres: vector operations on whole rows (MX), no per-station loop in
    Python or casadi. Saturating tyres (``setup``): the Newton station function
    mapped over the stations (it adds the output ``residual``).
    """
    if setup is not None and _saturating(setup):
        return saturating_station_function(setup).map(n_stations)
    sym = {k: ca.MX.sym(k, n_axles) for k in VEHICLE_INPUTS[:4] + AXLE_INPUTS}
    sym.update({k: ca.MX.sym(k) for k in VEHICLE_INPUTS[4:] + SCALAR_INPUTS})
    sym.update({k: ca.MX.sym(k, 1, n_stations) for k in STATION_INPUTS})
    p = VehicleParams(**{k: sym[k] for k in VEHICLE_INPUTS})
    out = station_outputs(p, sym["curvature"], sym["speed"], sym["acceleration"],
                          sym["longitudinal_stiffness"], sym["drive_split"], sym["brake_split"],
                          sym["rolling_resistance"], sym["crossfall"], sym["grade"])
    names = PARAM_INPUTS + STATION_INPUTS
    return ca.Function(f"route_stations_{n_axles}_{n_stations}", [sym[k] for k in names],
                       [out[k] for k in STATION_OUTPUTS], [_io_name(k) for k in names], list(STATION_OUTPUTS))


@cache  # pure memo: a casadi graph of its arguments' content (setup, counts); few per process
def route_function(n_axles: int, n_stations: int, setup: ax.TyreSetup | None = None) -> ca.Function:
    """(PARAM_INPUTS..., curvature, speed, acceleration, crossfall, grade, ds) -> per-axle TOTALS over the route [J].

    Station inputs and ``ds`` are 1 x n rows; each total is ``sum_k value_k ds_k``
    (a station's value holds over its step ``ds_k``). The same physics as
    ``station_outputs``, summed without forming the per-axle n x N matrices
    that the sums do not need (squares are summed against ds first). With
    saturating tyres (``setup``) the mapped Newton stations are summed, and the
    largest station residual is a fourth output.
    """
    if setup is not None and _saturating(setup):
        return _saturating_route_function(setup, n_stations)
    f = stations_function(n_axles, 1)
    names = PARAM_INPUTS + STATION_INPUTS
    sym = {k: ca.MX.sym(k, f.sparsity_in(i)) for i, k in enumerate(PARAM_INPUTS)}
    sym.update({k: ca.MX.sym(k, 1, n_stations) for k in STATION_INPUTS + ("ds",)})
    p = VehicleParams(**{k: sym[k] for k in VEHICLE_INPUTS})
    _, _, alpha = curvature_steady_state(p, sym["curvature"], sym["speed"], sym["crossfall"])
    alpha2_ds = ca.mtimes(alpha**2, sym["ds"].T)  # sum_k alpha_ik^2 ds_k
    lateral = p.cornering_stiffness * alpha2_ds
    wear = wear_index(p.cornering_stiffness, 1.0, p.load, p.reference_load) * alpha2_ds
    total = (p.mass * sym["acceleration"] + sym["rolling_resistance"] * p.mass * GRAVITY
             + p.mass * GRAVITY * crossfall_terms(sym["grade"])[1])
    drive2 = ca.mtimes(ca.fmax(total, 0) ** 2, sym["ds"].T)
    brake2 = ca.mtimes(ca.fmin(total, 0) ** 2, sym["ds"].T)
    # F_x,i^2 / C_x,i summed: the drive and brake parts never act at the same station
    longitudinal = (sym["drive_split"] ** 2 * drive2 + sym["brake_split"] ** 2 * brake2) / sym["longitudinal_stiffness"]
    totals = {"lateral_work": lateral, "longitudinal_work": longitudinal, "wear": wear}
    inputs = names + ("ds",)
    return ca.Function(f"route_{n_axles}_{n_stations}", [sym[k] for k in inputs], [totals[k] for k in TOTALS],
                       [_io_name(k) for k in inputs], list(TOTALS))


def _saturating_route_function(setup: ax.TyreSetup, n_stations: int) -> ca.Function:
    f = stations_function(len(setup.tyres), n_stations, setup)
    names = PARAM_INPUTS + STATION_INPUTS
    sym = [ca.MX.sym(k, f.sparsity_in(i)) for i, k in enumerate(names)]
    ds = ca.MX.sym("ds", 1, n_stations)
    res = dict(zip(STATION_OUTPUTS + ("residual",), f(*sym)))
    outs = [ca.mtimes(res[k], ds.T) for k in TOTALS] + [ca.mmax(res["residual"])]
    return ca.Function(f"route_saturating_{n_stations}", sym + [ds], outs,
                       [_io_name(k) for k in names] + ["ds"], list(TOTALS) + ["residual"])


def param_args(p: VehicleParams, longitudinal_stiffness: Expr, drive_split: Expr, brake_split: Expr,
               rolling_resistance: Scalar = 0.0) -> list[Expr]:
    """Arguments PARAM_INPUTS in order (casadi or numbers)."""
    return [getattr(p, k) for k in VEHICLE_INPUTS] + [longitudinal_stiffness, drive_split, brake_split, rolling_resistance]


def stations_from_segments(lengths: ArrayLike, curvatures: ArrayLike, speeds: ArrayLike,
                           step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stations at the midpoints of steps of at most ``step`` [m] along constant-curvature segments.

    Returns numpy arrays (s, ds, curvature, speed): s the station's arc length
    [m] from the start, ds its step [m]; speeds are per segment (accelerations
    come from a speed profile, not from here).
    """
    lengths = np.asarray(lengths, float)
    counts = np.maximum(1, np.ceil(lengths / step).astype(int))
    seg = np.repeat(np.arange(len(lengths)), counts)
    ds = (lengths / counts)[seg]
    start = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    within = np.arange(len(seg)) - np.repeat(np.cumsum(counts) - counts, counts)
    s = start[seg] + (within + 0.5) * ds
    return s, ds, np.asarray(curvatures, float)[seg], np.asarray(speeds, float)[seg]


V_FLOOR = 1e-3  # m/s: an equivalent station at standstill is put here (the kinds divide the yaw rate by V)


def equivalent_stations(curvature: ArrayLike, speed: ArrayLike,
                        weight: ArrayLike) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """Stations with the same Eq. 11 wear as a whole route, for linear tyres: (speeds, curvatures, weights).

    With linear tyres every slip angle of the curvature-form steady state is kappa times an affine
    function of u = V^2 (``curvature_steady_state``: the determinant C1 D0 - C0 D1 does not depend on
    V), so a station's wear is kappa^2 times a quadratic q(u) whatever the vehicle's numbers. The
    route's wear ``sum_k w_k kappa_k^2 q(u_k)`` therefore needs only the moments of the measure
    ``w_k kappa_k^2`` in u up to the second: two Gauss nodes of that measure (exact up to degree 3)
    reproduce it exactly for every vehicle and design. They lie inside [min u, max u] of the curved
    stations, so they are speeds the route drives; each is given the curvature of the route's rms on
    curves, capped so that its lateral acceleration V^2 kappa stays within the route's largest,
    and the weight that restores the measure. One station only when the curved stations share one
    speed. ``weight``: the stations' share of the distance (sum 1 per metre driven).
    """
    kappa, u, w = (np.asarray(a, float) for a in (curvature, np.square(speed), weight))
    curved = kappa != 0
    m = w * kappa**2
    total = m.sum()
    if not total > 0:
        return (), (), ()
    q = m / total
    mean = float(q @ u)
    var = float(q @ (u - mean) ** 2)
    a_max = float(np.max(u[curved] * np.abs(kappa[curved])))
    k_rms = float(np.sqrt(total / w[curved].sum()))
    if var <= 1e-12 * max(mean, 1.0) ** 2:
        nodes, probs = np.array([mean]), np.array([1.0])
    else:
        sigma = np.sqrt(var)
        gamma = float(q @ ((u - mean) / sigma) ** 3)
        root = np.sqrt(gamma**2 + 4.0)
        t = np.array([(gamma - root) / 2, (gamma + root) / 2])  # roots of t^2 - gamma t - 1: orthogonal to 1 and t
        probs = np.array([t[1], -t[0]]) / (t[1] - t[0])
        nodes = np.clip(mean + sigma * t, u[curved].min(), u[curved].max())
    speeds = np.maximum(np.sqrt(nodes), V_FLOOR)
    kappas = np.minimum(k_rms, a_max / speeds**2)
    weights = probs * total / kappas**2
    return tuple(speeds.tolist()), tuple(kappas.tolist()), tuple(weights.tolist())
