"""``maneuver: {kind: route}``: the core study on the route block's stations, and what it refuses."""
import numpy as np
import pytest
import yaml

from models.presets import heavy_passenger_vehicle
from models.route import equivalent_stations
from models.steady_state import evaluate
from optim import StudyError
from optim.cli import run_main
from optim.pipeline import load_study
from optim.problem import build_problem
from optim.routes import _duty as duty
from optim.routes import _loadcases as loadcases
from optim.routes._checks import routes_of

ROUTES = {"routes": [
    {"name": "town", "share": 0.4, "segments": [{"length": 100.0, "radius": 30.0, "speed_kmh": 20.0},
                                                 {"length": 50.0, "straight": True, "speed_kmh": 40.0},
                                                 {"length": 40.0, "radius": -12.0, "speed_kmh": 0.0},
                                                 {"length": 100.0, "radius": 80.0, "speed_kmh": 35.0}]},
    {"name": "road", "share": 0.6, "speeds": "profile",
     "segments": [{"length": 300.0, "radius": -120.0, "speed_kmh": 50.0}, {"length": 200.0, "straight": True, "speed_kmh": 70.0},
                  {"length": 150.0, "radius": 250.0, "speed_kmh": 70.0}]}],
    "global_check": 0, "multistart": 0}
STUDY = {"study": "kind_route", "vehicle": {"preset": "heavy_passenger_vehicle"}, "maneuver": {"kind": "route"},
         "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]},
                                  {"name": "steer", "axle": "rear2", "bounds": [-0.4, 0.4]}]},
         "objective": {"measure": "max_axle"}, "route": ROUTES}


def write(tmp_path, **changes):
    data = {**STUDY, **changes}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({k: v for k, v in data.items() if v is not None}, sort_keys=False))
    return path


def station_wear_by_hand(p, kappa, speed):
    """Eq. 11 wear per metre at each station: the 2 x 2 equilibrium solved with numpy, one station at a time."""
    x, C, s, F = (np.array(getattr(p, k)).ravel() for k in ("x", "cornering_stiffness", "steer", "load"))
    M, F0 = float(p.mass), float(p.reference_load)
    out = []
    for k, V in zip(kappa, speed):
        # sum_i C_i alpha_i = -M V^2 kappa (lateral), sum_i x_i C_i alpha_i = 0 (yaw), alpha_i = beta + x_i kappa - s_i delta
        A = np.array([[C.sum(), -(C * s).sum()], [(x * C).sum(), -(x * C * s).sum()]])
        rhs = np.array([-M * V**2 * k - (C * x).sum() * k, -(x * x * C).sum() * k])
        beta, delta = np.linalg.solve(A, rhs)
        alpha = beta + x * k - s * delta
        out.append(C * alpha**2 * F / F0)
    return np.array(out)  # stations x axles


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_equivalent_stations_wear_as_every_station_for_any_vehicle(seed):
    """Random stations (standstill, straights, both turning senses) on random vehicles: the equivalent stations'
    weighted Eq. 11 wear equals the per-station sum solved by hand, axle by axle."""
    rng = np.random.default_rng(seed)
    n = 400
    kappa = rng.normal(0, 0.03, n) * (rng.random(n) < 0.7)
    speed = rng.uniform(0, 22, n) * (rng.random(n) < 0.9)
    w = rng.uniform(0.5, 2.0, n)
    w /= w.sum()
    speeds, kappas, weights = equivalent_stations(kappa, speed, w)
    assert 1 <= len(speeds) <= 2 and min(weights) > 0
    assert speed[kappa != 0].min() - 1e-9 <= min(speeds) and max(speeds) <= speed[kappa != 0].max() + 1e-9
    base = heavy_passenger_vehicle()
    for _ in range(3):
        scale = rng.uniform(0.7, 1.3, 4)
        v = base.with_axles(cornering_stiffness=[a.cornering_stiffness * f for a, f in zip(base.axles, scale)],
                            steer=[1.0, rng.uniform(0.3, 1.0), 0.0, rng.uniform(-0.3, 0.3)])
        p = v.params()
        by_hand = w @ station_wear_by_hand(p, kappa, speed)
        out = evaluate(p, "route", np.array(kappas)[None, :], speeds)
        equivalent = np.array(out["wear"]) @ np.array(weights)
        np.testing.assert_allclose(equivalent, by_hand, rtol=1e-9)


def test_core_under_kind_route_is_the_duty_cycle_on_every_station(tmp_path):
    """The core's objective (equivalent stations) and the route stage's duty-cycle objective (every station,
    models.route.route_function) agree at every design, and so do their IPOPT optima."""
    study = load_study(write(tmp_path))
    assert study.maneuver.kind == "route" and study.maneuver.route["stations"] > 400
    core = build_problem(study)
    block = study.block("route")
    routes = routes_of(block, study.folder)
    cases, _ = loadcases.resolve(block, study.vehicle)
    prob = duty.build(study, routes, cases, block, "max_axle", study.objective.axles)
    f_core, f_duty = core.objective_function(), prob.functions()[0]
    rng = np.random.default_rng(3)
    for d in rng.uniform(core.lower, core.upper, (20, 2)):
        assert float(f_core(d)) == pytest.approx(float(f_duty(d)), rel=1e-10)
    import casadi as ca

    grad = ca.Function("g", [core.d], [ca.gradient(core.objective_expr, core.d)])
    h = 1e-6
    for d in rng.uniform(core.lower, core.upper, (4, 2)):
        fd = [(float(f_duty(d + h * e)) - float(f_duty(d - h * e))) / (2 * h) for e in np.eye(2)]
        np.testing.assert_allclose(np.array(grad(d)).ravel(), fd, rtol=1e-5)  # exact gradient against every station
    from optim.core._optimize import solve_local

    x_core = solve_local(core).x
    x_duty = duty.solve(prob, study.solver)["x"]
    np.testing.assert_allclose(x_core, x_duty, atol=1e-6)
    assert float(f_core(x_core)) == pytest.approx(float(f_duty(x_duty)), rel=1e-9)


def test_zero_weight_stations_carry_the_route_extremes(tmp_path):
    """The fastest curved station and the one of the largest lateral acceleration are core speeds with weight 0."""
    study = load_study(write(tmp_path))
    m, w = study.maneuver, study.objective.speed_weights
    routes = routes_of(study.block("route"), study.folder)
    kappa = np.concatenate([r.curvature for r in routes])
    speed = np.concatenate([r.speed for r in routes])
    curved = kappa != 0
    assert max(m.speeds) == pytest.approx(speed[curved].max())
    lateral = np.array(m.speeds) ** 2 * np.abs(m.curvature)
    assert lateral.max() == pytest.approx((speed[curved] ** 2 * np.abs(kappa[curved])).max())
    assert [x for x in w if x == 0] and sum(x > 0 for x in w) <= 2


REFUSED = [
    ({"compare": {}}, "compare: not under maneuver.kind route"),
    ({"transient": {"speeds_kmh": [30.0]}}, "transient: not under maneuver.kind route"),
    ({"sweep": {"method": "sobol", "points": 16, "radii": [100.0]}}, "sweep.radii: not under maneuver.kind route"),
    ({"objective": {"measure": "total", "speed_weights": [1.0]}}, "objective.speed_weights: not under maneuver.kind route"),
    ({"route": None}, "maneuver.kind: kind route drives the routes of the study's route block, and there is none"),
    ({"maneuver": {"kind": "route", "speeds_kmh": [30.0]}}, "remove speeds_kmh"),
    ({"vehicle": {"preset": "heavy_passenger_vehicle", "tyre_model": "magic_formula"}}, "kind route needs linear tyres"),
    ({"maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [30.0]}, "compare": {"kinds": ["route"]}},
     "compare.kinds[0]: Input should be 'step_steer' or 'fixed_path'"),
]


@pytest.mark.parametrize("changes,message", REFUSED)
def test_what_cannot_apply_to_a_route_is_refused_in_one_line(tmp_path, changes, message):
    with pytest.raises(StudyError) as exc:
        load_study(write(tmp_path, **changes))
    assert len(exc.value.messages) == 1 and message in exc.value.messages[0], exc.value.messages


def test_refusal_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert run_main([str(write(tmp_path, compare={})), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "study.yaml:" in err[0] and "compare" in err[0]
    assert not out.exists()


def test_the_stages_that_can_apply_run_on_the_route(tmp_path):
    """Sweep, search, sensitivity and bound under kind route; each checked against the duty cycle on every station."""
    from optim.pipeline import run

    path = write(tmp_path, design={"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
                 sweep={"method": "sobol", "points": 64, "backend": "casadi"}, search={"trials": 12, "multistart": 1, "polish": 0},
                 sensitivity={"one_at_a_time": [-10.0, 10.0]}, bound={})
    res = run(path, out=tmp_path / "out", figures=False).results
    opt = res["optimum"]["objective"]
    study = load_study(path)
    block = study.block("route")
    cases, _ = loadcases.resolve(block, study.vehicle)
    prob = duty.build(study, routes_of(block, study.folder), cases, block, "max_axle", study.objective.axles)
    every_station = prob.functions()[0]
    best = res["sweep"]["best"][0]
    assert best["objective"] == pytest.approx(float(every_station(best["design"]["steer[front2]"])), rel=1e-9)
    assert min(b["objective"] for b in res["sweep"]["best"]) >= opt * (1 - 1e-9)  # no sampled design beats IPOPT
    assert res["search"]["agreement"]["agree"]
    assert res["sensitivity"]["local"]["value"][0] == pytest.approx(res["baseline"]["objective"], rel=1e-12)
    assert res["bound"]["fun"] <= opt * (1 + 1e-6) and res["bound"]["stations"] == study.maneuver.route["stations"]
