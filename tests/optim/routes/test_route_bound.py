"""The convex bound over a duty cycle (``optim.analyses.bound._engine.route_bound``): below every fixed linkage, exact by hand."""
import warnings

import casadi as ca
import numpy as np
import pytest
import yaml

from models.vehicle import VehicleParams
from optim.analyses.bound._engine import route_bound, steerable_axles
from optim.core._design import design_function
from optim.pipeline import load_study
from optim.routes import _duty as duty
from optim.routes import _loadcases as loadcases
from optim.routes._checks import routes_of

BASE = {"study": "bound_route", "vehicle": {"preset": "heavy_passenger_vehicle"},
        "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [40.0]},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [-1.0, 3.0]}]}}
ROUTES = [{"name": "town", "share": 0.6, "segments": [{"length": 60.0, "radius": 25.0, "speed_kmh": 15.0},
                                                       {"length": 40.0, "straight": True, "speed_kmh": 30.0},
                                                       {"length": 30.0, "radius": -15.0, "speed_kmh": 0.0}]},
          {"name": "road", "share": 0.4, "segments": [{"length": 200.0, "radius": -150.0, "speed_kmh": 50.0},
                                                       {"length": 100.0, "radius": 400.0, "speed_kmh": 70.0}]}]
CASES = [{"name": "full", "share": 0.5},
         {"name": "part", "share": 0.5, "payload": {"mass": 4000.0, "x": -2.5, "yaw_inertia": 8000.0}}]


def setup(tmp_path, routes=ROUTES, cases=CASES, aggregate="expected", base=BASE):
    path = tmp_path / "s.yaml"
    routes = [{**r, "step": 5.0} for r in routes]
    path.write_text(yaml.safe_dump({**base, "route": {"routes": routes, "load_cases": cases,
                                                      "objective": {"aggregate": aggregate}, "global_check": 0}}))
    study = load_study(path)
    block = study.block("route")
    return study, block, routes_of(block, study.folder), loadcases.resolve(block, study.vehicle)[0]


def vehicles_at(study, cases, x):
    out = []
    for lc in cases:
        xs, C, s, load = design_function(lc.vehicle, study.variables)(np.asarray(x, float))
        b = lc.vehicle.params()
        out.append((lc.name, lc.share, VehicleParams(x=xs, cornering_stiffness=C, steer=s, load=load, mass=b.mass,
                                                     yaw_inertia=b.yaw_inertia, reference_load=b.reference_load)))
    return out


def bound_by_hand(vehicles, routes, steerable):
    """Expected total: separable by station, each an equality-constrained least squares solved through its KKT system."""
    total = 0.0
    share_sum = sum(r.share for r in routes)
    for _, share, p in vehicles:
        x, C, F = (np.array(ca.evalf(getattr(p, k))).ravel() for k in ("x", "cornering_stiffness", "load"))
        M, F0 = float(p.mass), float(p.reference_load)
        c = C * F / F0
        n, m = len(x), 1 + len(steerable)
        G = np.zeros((n, m))
        G[:, 0] = 1
        for j, i in enumerate(steerable):
            G[i, 1 + j] = -1
        A = np.vstack([C @ G, (x * C) @ G])
        for r in routes:
            for k, V, ds in zip(r.curvature, r.speed, r.ds):
                a0 = x * k
                b = -np.array([C @ a0 + M * V**2 * k, (x * C) @ a0])
                H = 2 * G.T @ np.diag(c) @ G
                g = 2 * G.T @ (c * a0)
                kkt = np.block([[H, A.T], [A, np.zeros((2, 2))]])
                z = np.linalg.lstsq(kkt, np.concatenate([-g, b]), rcond=None)[0][:m]
                alpha = G @ z + a0
                total += share * r.share / share_sum * ds / r.distance * float(c @ alpha**2)
    return total


def test_expected_total_bound_is_the_per_station_least_squares_by_hand(tmp_path):
    study, block, routes, cases = setup(tmp_path)
    steer = steerable_axles(study.vehicle, study.variables)
    vehicles = vehicles_at(study, cases, [0.5])
    res = route_bound(vehicles, routes, steer, "total", "expected", range(4))
    assert res.status == "optimal" and res.equilibrium_residual < 1e-8
    assert res.fun == pytest.approx(bound_by_hand(vehicles, routes, steer), rel=1e-6)  # the solver holds 1e-7


@pytest.mark.parametrize("measure,aggregate", [("total", "expected"), ("max_axle", "expected"),
                                               ("total", "worst"), ("max_axle", "worst")])
def test_bound_is_below_the_ipopt_optimum_of_the_duty_cycle(tmp_path, measure, aggregate):
    study, block, routes, cases = setup(tmp_path, aggregate=aggregate)
    prob = duty.build(study, routes, cases, block, measure, study.objective.axles)
    sol = duty.solve(prob, study.solver)
    assert sol["success"]
    steer = steerable_axles(study.vehicle, study.variables)
    res = route_bound(vehicles_at(study, cases, sol["x"]), routes, steer, measure, aggregate, study.objective.axles)
    assert res.status == "optimal"
    assert res.fun <= sol["objective"] * (1 + 1e-6)
    if measure == "max_axle":  # the steering that suits each station beats the one fixed relation
        assert res.fun < sol["objective"] * (1 - 1e-4)


def test_one_station_bound_equals_the_fixed_linkage_optimum(tmp_path):
    """At one station a free front2 steer gain spans the free steering of front1 and front2: no gap."""
    one = [{"name": "one", "segments": [{"length": 5.0, "radius": 40.0, "speed_kmh": 30.0}]}]  # one step long
    study, block, routes, cases = setup(tmp_path, routes=one, cases=[{"name": "full"}])
    assert routes[0].n == 1
    prob = duty.build(study, routes, cases, block, "max_axle", study.objective.axles)
    sol = duty.solve(prob, study.solver)
    lo, hi = study.variables[0].bounds
    assert sol["success"] and lo < sol["x"][0] < hi
    res = route_bound(vehicles_at(study, cases, sol["x"]), routes, steerable_axles(study.vehicle, study.variables),
                      "max_axle", "expected", study.objective.axles)
    assert res.fun == pytest.approx(sol["objective"], rel=1e-6)


def test_a_route_bound_stopped_at_its_time_limit_is_no_bound_and_a_generous_one_changes_nothing(tmp_path):
    from optim.analyses.bound._engine import TimeLimit

    study, block, routes, cases = setup(tmp_path, aggregate="worst")  # a cone program: the solver iterates
    steer = steerable_axles(study.vehicle, study.variables)
    vehicles = vehicles_at(study, cases, [0.5])
    free = route_bound(vehicles, routes, steer, "max_axle", "worst", range(4))
    with pytest.raises(TimeLimit):
        route_bound(vehicles, routes, steer, "max_axle", "worst", range(4), time_limit=0.0)
    assert route_bound(vehicles, routes, steer, "max_axle", "worst", range(4), time_limit=3600.0) == free


VAN = {**BASE, "vehicle": {"preset": "light_commercial_vehicle"},
       "design": {"variables": [{"name": "cornering_stiffness", "axle": "rear", "bounds": [1.0e5, 2.0e5]}]}}


def test_with_one_steered_axle_the_balances_fix_the_steering_and_the_bound_needs_no_solver(tmp_path):
    """A van steers its front axle only: at each station the force and moment balances fix (beta, delta), so the
    program's one feasible point is its optimum, found without the interior-point solver (which stalled at
    "inaccurate" on it, with cvxpy's warning on the terminal): the KKT solution by hand, to rounding."""
    study, block, routes, cases = setup(tmp_path, cases=[{"name": "full"}], base=VAN)
    steer = steerable_axles(study.vehicle, study.variables)
    assert steer == [0]
    vehicles = vehicles_at(study, cases, [155600.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = route_bound(vehicles, routes, steer, "total", "expected", range(2))
    assert (res.status, res.solver) == ("optimal", "closed form") and res.equilibrium_residual < 1e-12
    assert res.fun == pytest.approx(bound_by_hand(vehicles, routes, steer), rel=1e-12)


def test_a_route_without_lateral_demand_is_bounded_at_zero_slip_without_a_solver(tmp_path):
    """No curvature and no crossfall: zero slip on every axle meets both balances and is each axle's least wear."""
    straight = [{"name": "straight", "segments": [{"length": 300.0, "straight": True, "speed_kmh": 50.0}]}]
    study, block, routes, cases = setup(tmp_path, routes=straight, aggregate="worst")
    steer = steerable_axles(study.vehicle, study.variables)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = route_bound(vehicles_at(study, cases, [0.5]), routes, steer, "max_axle", "worst", range(4))
    assert (res.fun, res.solver, res.equilibrium_residual) == (0.0, "closed form", 0.0)
    assert all(w == [0.0] * 4 for w in res.axle_wear.values())
