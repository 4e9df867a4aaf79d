"""The duty-cycle convex bound under the physical measures (friction work, per axle, per tyre, per kg of
tread): the per-station least squares by hand with the longitudinal work summed by hand, a brute-force
scan of the one free steering direction at one station, and below the IPOPT optimum of the fixed linkage."""
import casadi as ca
import numpy as np
import pytest
import yaml

from models.vehicle import GRAVITY
from optim.analyses.bound._engine import route_bound, steerable_axles
from optim.objectives import axle_scale
from optim.pipeline import load_study
from optim.routes import _duty as duty
from optim.routes import _loadcases as loadcases
from optim.routes._bound import bound_basis, duty_bound, longitudinal_per_m
from optim.routes._checks import routes_of
from tests.optim.routes.test_route_bound import vehicles_at

BASE = {"study": "bound_route_measures", "vehicle": {"preset": "heavy_passenger_vehicle"},
        "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [40.0]},
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [-1.0, 3.0]}]}}
ROUTES = [{"name": "town", "share": 0.6, "speeds": "profile", "segments": [{"length": 60.0, "radius": 25.0, "speed_kmh": 15.0},
                                                       {"length": 40.0, "straight": True, "speed_kmh": 30.0, "crossfall": 0.03},
                                                       {"length": 30.0, "radius": -15.0, "speed_kmh": 5.0}]},
          {"name": "road", "share": 0.4, "segments": [{"length": 200.0, "radius": -150.0, "speed_kmh": 50.0, "grade": 0.02},
                                                       {"length": 100.0, "radius": 400.0, "speed_kmh": 70.0}]}]
CASES = [{"name": "full", "share": 0.5},
         {"name": "part", "share": 0.5, "payload": {"mass": 4000.0, "x": -2.5, "yaw_inertia": 8000.0}}]
# unequal tread per axle, so that tread_life weighs the axles otherwise than per tyre
TYRES = {"tread_depth": [0.012, 0.009, 0.014, 0.011], "density": 1150.0}
ONE = [{"name": "one", "segments": [{"length": 5.0, "radius": 40.0, "speed_kmh": 30.0}]}]  # one station


def setup(tmp_path, routes=ROUTES, cases=CASES, aggregate="expected"):
    path = tmp_path / "s.yaml"
    routes = [{**r, "step": 5.0} for r in routes]
    path.write_text(yaml.safe_dump({**BASE, "route": {"routes": routes, "load_cases": cases, "tyres": TYRES,
                                                      "objective": {"aggregate": aggregate}, "global_check": 0}}))
    study = load_study(path)
    block = study.block("route")
    return study, block, routes_of(block, study.folder), loadcases.resolve(block, study.vehicle)[0]


@pytest.fixture(scope="module")
def duty_cycle(tmp_path_factory):
    return setup(tmp_path_factory.mktemp("duty"))


@pytest.fixture(scope="module")
def one_station(tmp_path_factory):
    return setup(tmp_path_factory.mktemp("one"), routes=ONE, cases=[{"name": "full"}])


def numbers(p):
    return [np.array(ca.evalf(getattr(p, k))).ravel() for k in ("x", "cornering_stiffness", "load")] + [float(p.mass)]


def longitudinal_by_hand(study, block, routes, p):
    """Per axle F_x,i^2 / C_x,i per metre: M a + c_r M g + M g sin(atan grade) shared by the unsteered axles
    when driving, by the static loads when braking, C_x,i = slip stiffness per load times the load."""
    x, C, load, M = numbers(p)
    lon = block.longitudinal
    steered = np.array([a.steer != 0 for a in study.vehicle.axles])
    drive, brake = (~steered) / (~steered).sum(), load / load.sum()
    Cx = lon.slip_stiffness_per_load * load
    share_sum = sum(r.share for r in routes)
    work = np.zeros(len(x))
    for r in routes:
        F = M * r.acceleration + lon.rolling_resistance * M * GRAVITY + M * GRAVITY * np.sin(np.arctan(r.grade))
        Fx = np.outer(np.maximum(F, 0), drive) + np.outer(np.minimum(F, 0), brake)
        work += r.share / share_sum / r.distance * ((Fx**2 / Cx) * r.ds[:, None]).sum(axis=0)
    return work


def station_rows(p, steerable, kappa, V, crossfall):
    """alpha = G z + a0 with z = (beta, delta_steerable); A z = b the lateral and yaw balance (by hand)."""
    x, C, _, M = numbers(p)
    n, m = len(x), 1 + len(steerable)
    G = np.zeros((n, m))
    G[:, 0] = 1
    for j, i in enumerate(steerable):
        G[i, 1 + j] = -1
    a0 = x * kappa
    demand = (V**2 * kappa + GRAVITY * crossfall) / np.sqrt(1 + crossfall**2)  # V^2 kappa cos phi + g sin phi
    A = np.vstack([C @ G, (x * C) @ G])
    b = -np.array([C @ a0 + M * demand, (x * C) @ a0])
    return G, a0, A, b


def friction_work_bound_by_hand(study, block, routes, vehicles, steerable):
    """Expected friction_work: separable by station, each an equality-constrained least squares (KKT system)."""
    total = 0.0
    share_sum = sum(r.share for r in routes)
    for _, share, p in vehicles:
        _, C, _, _ = numbers(p)
        for r in routes:
            for k, V, c, ds in zip(r.curvature, r.speed, r.crossfall, r.ds):
                G, a0, A, b = station_rows(p, steerable, k, V, c)
                H, g = 2 * G.T @ np.diag(C) @ G, 2 * G.T @ (C * a0)
                kkt = np.block([[H, A.T], [A, np.zeros((2, 2))]])
                z = np.linalg.lstsq(kkt, np.concatenate([-g, b]), rcond=None)[0][: G.shape[1]]
                total += share * r.share / share_sum * ds / r.distance * float(C @ (G @ z + a0) ** 2)
        total += share * longitudinal_by_hand(study, block, routes, p).sum()
    return total


def test_friction_work_bound_is_the_least_squares_plus_the_longitudinal_work_by_hand(duty_cycle):
    study, block, routes, cases = duty_cycle
    steer = steerable_axles(study.vehicle, study.variables)
    vehicles = vehicles_at(study, cases, [0.5])
    offsets = {lc.name: longitudinal_per_m(study, routes, lc, block, [0.5]) for lc in cases}
    for (_, _, p), lc in zip(vehicles, cases):
        np.testing.assert_allclose(offsets[lc.name], longitudinal_by_hand(study, block, routes, p), rtol=1e-9)
    res = route_bound(vehicles, routes, steer, "friction_work", "expected", range(4), objective=study.objective,
                      offsets=offsets)
    assert res.status == "optimal" and res.equilibrium_residual < 1e-8
    assert res.fun == pytest.approx(friction_work_bound_by_hand(study, block, routes, vehicles, steer), rel=1e-6)


@pytest.mark.parametrize("measure", ["max_axle_friction_work", "max_tyre_friction_work", "tread_life"])
def test_one_station_max_bound_is_the_brute_force_minimum_over_the_free_steering(one_station, measure):
    """One station, front1 and front2 free: one steering direction keeps the balance; scan it, zooming in."""
    study, block, routes, cases = one_station
    steer = steerable_axles(study.vehicle, study.variables)
    (_, _, p), = vehicles_at(study, cases, [0.5])
    r = routes[0]
    _, C, _, _ = numbers(p)
    G, a0, A, b = station_rows(p, steer, r.curvature[0], r.speed[0], r.crossfall[0])
    z0 = np.linalg.lstsq(A, b, rcond=None)[0]
    direction = np.linalg.svd(A)[2][-1]  # the null space of the two balance rows
    per_tyre = np.array([a.tyres for a in study.vehicle.axles], float)
    factor = {"max_axle_friction_work": np.ones(4), "max_tyre_friction_work": 1 / per_tyre,
              "tread_life": 1 / (per_tyre * np.array(study.objective.tread_mass))}[measure]
    lon = longitudinal_by_hand(study, block, routes, p)

    def worst(t):
        alpha = (G @ (z0[:, None] + np.outer(direction, t))).T + a0  # len(t) x n
        return ((C * alpha**2 * r.ds[0] / r.distance + lon) * factor).max(axis=1)

    lo, hi = -1.0, 1.0
    for _ in range(12):
        t = np.linspace(lo, hi, 2001)
        k = int(np.argmin(worst(t)))
        lo, hi = t[max(k - 2, 0)], t[min(k + 2, t.size - 1)]
    brute = float(worst(np.array([t[k]]))[0])
    res = route_bound([("full", 1.0, p)], routes, steer, measure, "expected", range(4), objective=study.objective,
                      offsets={"full": lon})
    assert res.status == "optimal"
    assert res.fun == pytest.approx(brute, rel=1e-6)


def test_tread_life_weighs_each_axle_by_its_tyres_and_their_tread():
    """The factor of tread_life is 1 / (tyres x one tyre's tread mass): per tyre, then per kg."""
    from types import SimpleNamespace

    objective = SimpleNamespace(tyres=(2.0, 2.0, 4.0, 4.0), tread_mass=(10.0, 8.0, 12.0, 9.0))
    np.testing.assert_allclose(axle_scale("tread_life", objective), [1 / 20, 1 / 16, 1 / 48, 1 / 36])
    np.testing.assert_allclose(axle_scale("max_tyre_friction_work", objective), [1 / 2, 1 / 2, 1 / 4, 1 / 4])


@pytest.mark.parametrize("measure,aggregate", [("friction_work", "expected"), ("max_tyre_friction_work", "worst"),
                                               ("tread_life", "expected")])
def test_physical_bound_is_below_the_ipopt_optimum_of_the_fixed_linkage(duty_cycle, measure, aggregate):
    study, block, routes, cases = duty_cycle
    if aggregate != block.objective.aggregate:
        block = block.model_copy(update={"objective": block.objective.model_copy(update={"aggregate": aggregate})})
    prob = duty.build(study, routes, cases, block, measure, study.objective.axles)
    sol = duty.solve(prob, study.solver)
    assert sol["success"]
    out = duty_bound(study, routes, cases, block, measure, sol["x"], sol["objective"], "duty_optimum")
    assert out.status == "optimal" and out.basis.applies is True
    assert out.fun <= sol["objective"] * (1 + 1e-6)
    assert out.gap_percent >= -1e-4


def test_basis_says_where_the_bound_does_not_bound_the_objective():
    """Linear small-angle: it applies; saturating tyres or the exact kinematics: it does not, with the reason."""
    from dataclasses import replace

    from models.axles import on_tyre_model
    from models.presets import heavy_passenger_vehicle

    linear = heavy_passenger_vehicle()
    assert bound_basis(linear, "tread_life").to_dict() == {"tyre_model": "linear", "kinematics": "small_angle",
                                                           "measure": "tread_life", "measure_basis": "friction_work",
                                                           "applies": True}
    saturating = bound_basis(on_tyre_model(linear, "magic_formula"), "friction_work")
    assert saturating.applies is False and "saturate" in saturating.reason
    exact = bound_basis(replace(linear, kinematics="exact"), "max_axle")
    assert exact.applies is False and "exact kinematics" in exact.reason


def test_kind_route_bound_stage_bounds_the_core_objective_of_lateral_friction_work(tmp_path):
    """Under kind route the core's objective is the lateral friction work of its equivalent stations; the bound
    stage bounds that (no longitudinal constant), and on the equal-load preset with equal tandem stiffnesses the
    kinematic baseline already reaches it: kinematic steering minimises physical friction work."""
    from types import SimpleNamespace

    from optim.analyses.bound._stage import _route_run
    from optim.core._design import baseline_values
    from optim.problem import build_problem
    from optim.runtime._deadline import Deadline

    data = {**BASE, "maneuver": {"kind": "route"}, "objective": {"measure": "friction_work"}, "bound": {},
            "route": {"routes": [{**ROUTES[1], "share": 1.0, "step": 20.0, "segments": [{k: v for k, v in g.items() if k != "grade"}
                                                                          for g in ROUTES[1]["segments"]]}],
                      "global_check": 0, "multistart": 0}}  # kind route takes flat roads
    path = tmp_path / "k.yaml"
    path.write_text(yaml.safe_dump(data))
    study = load_study(path)
    objective = build_problem(study).objective_at(baseline_values(study.vehicle, study.variables))
    out = _route_run(study, SimpleNamespace(optimum=None, baseline=SimpleNamespace(objective=objective)), Deadline(None)).data
    assert out.longitudinal_work is False and out.basis.applies is True
    assert out.fun <= objective * (1 + 1e-6)
    assert out.fun == pytest.approx(objective, rel=1e-5)
