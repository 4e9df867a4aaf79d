"""Convex lower bound (optim.analyses.bound._engine) against IPOPT, scipy and hand-typed equilibrium.

References: IPOPT on the fixed-linkage problem (optim.problem / solvers); at a
single speed the fixed relation sweeps the same one-dimensional set the QP
has, so both optima must agree; scipy.optimize.minimize (SLSQP) on the bound
program typed in by hand from the seed's equations (alpha_i = beta + x_i
omega/V - delta_i, sum F_i = M V omega, sum x_i F_i = 0, W_i = Ab C_i alpha_i^2
S F_N,i/F_N0).
"""
import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import minimize

from models.handling import critical_speed_value
from models.presets import heavy_passenger_vehicle
from models.vehicle import Axle, Vehicle, redistribute_loads
from optim.analyses.bound._engine import solve_bound, steerable_axles
from optim.problem import build_problem
from optim.schema import SolverSpec
from optim.solvers import _ipopt as ipopt
from optim.study import Maneuver, Objective, Study, Variable


def random_vehicle(rng, n_axles, n_steered):
    """A random N-axle vehicle in vertical and pitch equilibrium; the first n_steered axles steer."""
    mass = rng.uniform(8e3, 3e4)
    front = rng.uniform(1.0, 4.0)
    rear = -rng.uniform(1.5, 4.5)
    inner = np.sort(rng.uniform(rear + 0.3, front - 0.3, n_axles - 2))[::-1]
    x = np.concatenate([[front], inner, [rear]])
    share = rng.uniform(0.7, 1.3, n_axles)
    ref = ca.DM(share / share.sum() * mass * 9.81)
    loads = np.array(redistribute_loads(ca.DM(mass), ca.DM(x), ref)).ravel()
    assert np.all(loads > 0)
    C = rng.uniform(1.5e5, 4.5e5, n_axles)
    steer = [1.0] + list(rng.uniform(0.3, 0.9, n_steered - 1)) + [0.0] * (n_axles - n_steered)
    axles = tuple(Axle(f"a{i}", float(x[i]), float(C[i]), float(loads[i]), float(steer[i])) for i in range(n_axles))
    return Vehicle(mass=mass, yaw_inertia=rng.uniform(0.5, 1.5) * mass * (front - rear) ** 2 / 10, axles=axles)


def make_study(vehicle, speeds, measure, variables, radius=80.0, weights=None):
    weights = weights or (1.0,) * len(speeds)
    return Study(
        name="t", description="", vehicle=vehicle,
        maneuver=Maneuver("fixed_path", tuple(speeds), None, radius, 2.0, 1.5),
        objective=Objective(measure, tuple(range(vehicle.n_axles)), tuple(weights)),
        variables=tuple(variables), solver=SolverSpec(max_iter=500, tol=1e-12),
    )


def usable_speeds(vehicle, rng, k):
    v_max = min(critical_speed_value(vehicle.params()) * 0.8, 30.0)
    return tuple(np.sort(rng.uniform(3.0, v_max, k)))


def steer_variables(vehicle, rng, wide=False):
    out = []
    for a in vehicle.axles[1:]:
        if a.steer != 0:
            lo, hi = (-3.0, 3.0) if wide else (a.steer - rng.uniform(0.1, 0.5), a.steer + rng.uniform(0.1, 0.5))
            out.append(Variable("steer", a.name, (lo, hi)))
    return out


# ------------------------------------------------------------ hand-typed reference program
def hand_program(vehicle, maneuver, objective, steerable):
    """(z -> per-axle speed-weighted wear sums, equality constraints z -> residuals) typed from the seed's equations."""
    x = np.array([a.x for a in vehicle.axles])
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    F = np.array([a.load for a in vehicle.axles])
    c = maneuver.abrasion * C * maneuver.distance * F / vehicle.resolved_reference_load
    V = np.array(maneuver.speeds)
    w = np.array(objective.speed_weights)
    m = 1 + len(steerable)

    def alphas(z):
        Z = z.reshape(len(V), m)
        out = []
        for k, v in enumerate(V):
            delta = np.zeros(len(x))
            delta[steerable] = Z[k, 1:]
            out.append(Z[k, 0] + x * (v / maneuver.radius) / v - delta)
        return np.array(out)

    def sums(z):
        return ((alphas(z) ** 2) * c).T @ w

    def residual(z):
        al = alphas(z)
        Fy = -C * al
        res = []
        for k, v in enumerate(V):
            res += [(Fy[k].sum() - vehicle.mass * v**2 / maneuver.radius) / (vehicle.mass * 9.81), (x @ Fy[k]) / (vehicle.mass * 9.81)]
        return np.array(res)

    return sums, residual, alphas


def scipy_bound(vehicle, maneuver, objective, measure, steerable, z0):
    """SLSQP on the hand-typed program, in units of 10 mrad (well scaled for SLSQP)."""
    sums0, residual0, _ = hand_program(vehicle, maneuver, objective, steerable)
    unit = 1e-2
    def sums(u):
        return sums0(u * unit)
    def residual(u):
        return residual0(u * unit)
    u0 = z0 / unit
    chosen = list(objective.axles)
    scale = float(sums(u0)[chosen].sum())
    opts = {"ftol": 1e-13, "maxiter": 5000}
    if measure == "total":
        r = minimize(lambda u: sums(u)[chosen].sum() / scale, u0, constraints=[{"type": "eq", "fun": residual}],
                     method="SLSQP", options=opts)
        return r.fun * scale, r
    t0 = float(sums(u0)[chosen].max()) / scale
    cons = [{"type": "eq", "fun": lambda y: residual(y[:-1])},
            {"type": "ineq", "fun": lambda y: y[-1] - sums(y[:-1])[chosen] / scale}]
    r = minimize(lambda y: y[-1], np.append(u0, t0), constraints=cons, method="SLSQP", options=opts)
    return r.x[-1] * scale, r


def baseline_z(vehicle, maneuver, steerable):
    """The vehicle's own fixed linkage as a point of the bound program (from the model's steady state)."""
    from models.steady_state import evaluate

    out = evaluate(vehicle.params(), "fixed_path", maneuver.radius, maneuver.speeds)
    delta, beta = np.array(out["steer"]).ravel(), np.array(out["beta"]).ravel()
    s = np.array([a.steer for a in vehicle.axles])
    return np.column_stack([beta] + [delta * s[i] for i in steerable]).ravel()


# ------------------------------------------------------------ tests
@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_bound_is_below_ipopt_optimum_for_random_vehicles(seed, measure):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(3, 6))
    vehicle = random_vehicle(rng, n, int(rng.integers(2, min(n, 3) + 1)))
    study = make_study(vehicle, usable_speeds(vehicle, rng, 4), measure, steer_variables(vehicle, rng))
    problem = build_problem(study)
    res = ipopt.solve(problem, options=study.solver)
    assert res.success, res.status
    bound = solve_bound(vehicle, study.maneuver, study.objective, steerable=steerable_axles(vehicle, study.variables))
    assert bound.status == "optimal"
    assert bound.fun <= res.fun * (1 + 1e-9)
    # and below every fixed relation inside the bounds (a spread of designs, not only the optimum)
    f = problem.objective_function()
    for d in rng.uniform(problem.lower, problem.upper, (20, len(problem.lower))):
        assert bound.fun <= float(f(d)) * (1 + 1e-9)


@pytest.mark.parametrize("measure", ["total", "max_axle"])
@pytest.mark.parametrize("case", ["heavy", 0, 1, 2])
def test_single_speed_fixed_relation_optimum_equals_bound(measure, case):
    """At one speed the QP keeps (number of steered axles - 1) free directions, as many as the fixed relation has."""
    if case == "heavy":
        vehicle, speeds = heavy_passenger_vehicle(), (50 / 3.6,)
        variables = [Variable("steer", "front2", (-3.0, 3.0))]
    else:
        rng = np.random.default_rng(7 + case)
        n = int(rng.integers(3, 6))
        vehicle = random_vehicle(rng, n, int(rng.integers(2, min(n, 3) + 1)))
        speeds = usable_speeds(vehicle, rng, 1)
        variables = steer_variables(vehicle, rng, wide=True)
    study = make_study(vehicle, speeds, measure, variables)
    res = ipopt.solve(build_problem(study), options=study.solver)
    assert res.success, res.status
    assert not res.active_bounds  # the optimum is interior, so nothing but the linkage restricts it
    bound = solve_bound(vehicle, study.maneuver, study.objective)
    assert bound.fun == pytest.approx(res.fun, rel=1e-6)
    # and the ideal relation is the optimum's fixed relation where the minimiser is unique (total: strictly
    # convex; max_axle: strictly convex along one free direction, with more its optimal set may be a segment)
    if measure == "max_axle" and len(variables) > 1:
        return
    for var, s in zip(variables, res.x):
        assert bound.steer_ratio[var.axle][0] == pytest.approx(s, rel=1e-5, abs=1e-6)


@pytest.mark.parametrize("measure", ["total", "max_axle"])
@pytest.mark.parametrize("seed", range(3))
def test_bound_solution_satisfies_equilibrium_and_slip_kinematics(measure, seed):
    rng = np.random.default_rng(300 + seed)
    vehicle = random_vehicle(rng, int(rng.integers(3, 6)), 2)
    study = make_study(vehicle, usable_speeds(vehicle, rng, 3), measure, [])
    b = solve_bound(vehicle, study.maneuver, study.objective)
    x = np.array([a.x for a in vehicle.axles])
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    R = study.maneuver.radius
    for k, v in enumerate(study.maneuver.speeds):
        alpha = np.array(b.slip_angles[k])
        delta = np.array(b.delta[k])
        np.testing.assert_allclose(alpha, b.beta[k] + x * (v / R) / v - delta, rtol=0, atol=1e-12)
        Fy = -C * alpha
        assert Fy.sum() == pytest.approx(vehicle.mass * v**2 / R, rel=1e-7)  # centripetal force
        assert abs(x @ Fy) <= 1e-7 * vehicle.mass * v**2 / R * np.ptp(x)  # no yaw moment
        assert np.all(delta[2:] == 0.0)  # unsteered axles do not steer
    # wear by hand from the slip angles
    Fn = np.array([a.load for a in vehicle.axles])
    W = study.maneuver.abrasion * C * np.array(b.slip_angles) ** 2 * study.maneuver.distance * Fn / vehicle.resolved_reference_load
    np.testing.assert_allclose(b.wear, W, rtol=1e-12)


@pytest.mark.parametrize("measure", ["total", "max_axle"])
@pytest.mark.parametrize("seed", range(3))
def test_bound_matches_scipy_slsqp_on_hand_typed_program(measure, seed):
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(3, 6))
    vehicle = random_vehicle(rng, n, int(rng.integers(2, min(n, 3) + 1)))
    weights = tuple(rng.uniform(0.2, 2.0, 3))
    study = make_study(vehicle, usable_speeds(vehicle, rng, 3), measure, [], weights=weights)
    steerable = steerable_axles(vehicle)
    b = solve_bound(vehicle, study.maneuver, study.objective, steerable=steerable)
    ref, r = scipy_bound(vehicle, study.maneuver, study.objective, measure, steerable, baseline_z(vehicle, study.maneuver, steerable))
    assert r.success, r.message
    assert b.fun == pytest.approx(ref, rel=1e-5)
    sums, residual, _ = hand_program(vehicle, study.maneuver, study.objective, steerable)
    z = np.column_stack([b.beta] + [np.array(b.delta)[:, i] for i in steerable]).ravel()
    np.testing.assert_allclose(sums(z), b.axle_wear, rtol=1e-9)
    assert np.abs(residual(z)).max() < 1e-9
    # the steering itself: unique for total (strictly convex) and here for max_axle (the active axles' slip
    # angles fix it); SLSQP resolves the low-weight speeds of max_axle less sharply (measured: <= 5e-5)
    u = (r.x if measure == "total" else r.x[:-1]) * 1e-2
    Zs = u.reshape(len(study.maneuver.speeds), -1)
    np.testing.assert_allclose(np.array(b.delta)[:, steerable], Zs[:, 1:], rtol=1e-4 if measure == "total" else 1e-3)


def test_total_bound_speeds_are_independent():
    """For ``total`` the program separates by speed: solving the speeds one by one adds up to the joint bound."""
    vehicle = heavy_passenger_vehicle()
    speeds = (20 / 3.6, 60 / 3.6, 90 / 3.6)
    weights = (1.0, 0.5, 2.0)
    joint = solve_bound(vehicle, make_study(vehicle, speeds, "total", [], weights=weights).maneuver,
                        make_study(vehicle, speeds, "total", [], weights=weights).objective)
    parts = sum(w * solve_bound(vehicle, make_study(vehicle, (v,), "total", []).maneuver,
                                make_study(vehicle, (v,), "total", []).objective).fun for v, w in zip(speeds, weights))
    assert joint.fun == pytest.approx(parts, rel=1e-7)


@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_two_axles_closed_form_and_undetermined_steering(measure):
    """Two axles: force and moment balance fix F_f = M V^2/R * b/L, F_r = M V^2/R * a/L, so the slip angles and
    wear are the same for any steering; the ideal relation is reported as not determined."""
    from models.presets import light_commercial_vehicle

    vehicle = light_commercial_vehicle()
    speeds = (10.0, 20.0)
    study = make_study(vehicle, speeds, measure, [], weights=(1.0, 0.7))
    b = solve_bound(vehicle, study.maneuver, study.objective, steerable=[0, 1])
    (f, r) = vehicle.axles
    L = f.x - r.x
    sums = np.zeros(2)
    for v, wk in zip(speeds, (1.0, 0.7)):
        Fy = vehicle.mass * v**2 / study.maneuver.radius * np.array([-r.x / L, f.x / L])
        alpha = Fy / np.array([f.cornering_stiffness, r.cornering_stiffness])
        Fn = np.array([f.load, r.load])
        sums += wk * study.maneuver.abrasion * np.array([f.cornering_stiffness, r.cornering_stiffness]) * alpha**2 \
            * study.maneuver.distance * Fn / vehicle.resolved_reference_load
    assert b.fun == pytest.approx(sums.sum() if measure == "total" else sums.max(), rel=1e-8)
    assert b.steer_determined == [False, False]
    assert all(math.isnan(s) for s in b.steer_ratio["rear"])


def test_zero_weight_speed_has_no_ideal_relation():
    vehicle = heavy_passenger_vehicle()
    study = make_study(vehicle, (10.0, 20.0), "total", [], weights=(0.0, 1.0))
    b = solve_bound(vehicle, study.maneuver, study.objective)
    assert b.steer_determined == [False, True]
    assert math.isnan(b.steer_ratio["front2"][0]) and np.isfinite(b.steer_ratio["front2"][1])
