"""``maneuver: {kind: route}`` on the exact kinematics: the core solves every distinct curved station, so its
objective is the route stage's duty cycle on every station, design by design; too many stations are refused
in one line that says what to run instead."""
import casadi as ca
import numpy as np
import pytest
import yaml

from optim import StudyError
from optim.pipeline import load_study
from optim.problem import build_problem
from optim.routes import _duty as duty
from optim.routes import _kind as kind
from optim.routes import _loadcases as loadcases
from optim.routes._checks import routes_of
from tests.optim.routes.test_route_kind import STUDY

EXACT = {**STUDY, "vehicle": {"preset": "heavy_passenger_vehicle", "kinematics": "exact"}}
# The same routes with the profiled road sampled every 25 m instead of 2 m: 15 distinct curved stations instead of
# 119 (still the standstill station, both curve directions and speeds from 25 to 70 km/h varying along the
# profile), so the core's equality with the duty cycle is checked on every one of them at an eighth of the cost
# (the core's graph grows with the stations); the refusal below counts the 2 m stations.
COARSE = {**EXACT, "route": {**EXACT["route"], "routes": [EXACT["route"]["routes"][0],
                                                          {**EXACT["route"]["routes"][1], "step": 25.0}]}}


def write(tmp_path, data=EXACT):
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_distinct_stations_carry_the_weight_of_every_station_they_stand_for():
    kappa = np.array([0.1, 0.0, 0.1, -0.02, 0.1, -0.02, 0.05])
    speed = np.array([2.0, 9.0, 2.0, 10.0, 3.0, 10.0, 0.0])
    weight = np.array([1.0, 5.0, 2.0, 0.5, 4.0, 0.25, 3.0])
    speeds, curvature, weights = kind.distinct_stations(kappa, speed, weight)
    got = dict(zip(zip(curvature, speeds), weights))
    # the straight wears nothing; standstill at the equivalent stations' speed floor
    assert got == {(0.1, 2.0): 3.0, (0.1, 3.0): 4.0, (-0.02, 10.0): 0.75, (0.05, 1e-3): 3.0}


def test_core_under_kind_route_on_the_exact_kinematics_is_the_duty_cycle_on_every_station(tmp_path):
    """At random designs the core's objective equals the route stage's duty-cycle objective (every station solved
    by the route's Newton solve) to 1e-7 (the standstill station at 1e-3 m/s: 1e-8), with the same gradient, and
    the two IPOPT optima coincide."""
    study = load_study(write(tmp_path, COARSE))
    m = study.maneuver
    assert study.vehicle.kinematics == "exact" and m.route["distinct_stations"] == len(m.speeds) < m.route["stations"]
    assert min(m.speeds) == 1e-3  # the standstill station, at the equivalent stations' floor
    core = build_problem(study)
    block = study.block("route")
    cases, _ = loadcases.resolve(block, study.vehicle)
    prob = duty.build(study, routes_of(block, study.folder), cases, block, "max_axle", study.objective.axles)
    f_core, f_duty = core.objective_function(), prob.functions()[0]
    rng = np.random.default_rng(5)
    for d in rng.uniform(core.lower, core.upper, (6, 2)):
        assert float(f_core(d)) == pytest.approx(float(f_duty(d)), rel=1e-7)
    grad = ca.Function("g", [core.d], [ca.gradient(core.objective_expr, core.d)])
    h = 1e-6
    for d in rng.uniform(core.lower, core.upper, (2, 2)):
        fd = [(float(f_duty(d + h * e)) - float(f_duty(d - h * e))) / (2 * h) for e in np.eye(2)]
        np.testing.assert_allclose(np.array(grad(d)).ravel(), fd, rtol=1e-5)
    from optim.core._optimize import solve_local

    x_core = solve_local(core).x
    x_duty = duty.solve(prob, study.solver)["x"]
    np.testing.assert_allclose(x_core, x_duty, atol=1e-6)


def test_too_many_distinct_stations_are_refused_with_what_to_run_instead(tmp_path, monkeypatch):
    monkeypatch.setattr(kind, "MAX_STATIONS", 50)
    with pytest.raises(StudyError) as exc:
        load_study(write(tmp_path))
    message, = exc.value.messages
    assert "maneuver.kind" in message and "these routes have 119, more than 50" in message
    assert "kind fixed_path" in message and "vehicle.kinematics: small_angle" in message


def test_the_refusal_exits_2_and_writes_nothing(tmp_path, monkeypatch, capsys):
    from optim.cli import run_main

    monkeypatch.setattr(kind, "MAX_STATIONS", 50)
    out = tmp_path / "out"
    assert run_main([str(write(tmp_path)), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "study.yaml:" in err[0] and "more than 50" in err[0] and "Traceback" not in err[0]
    assert not out.exists()


def test_the_two_track_model_under_kind_route_is_the_duty_cycle_on_every_station(tmp_path):
    data = {**COARSE, "vehicle": {**EXACT["vehicle"], "model": "two_track"}}
    study = load_study(write(tmp_path, data))
    core = build_problem(study)
    block = study.block("route")
    cases, _ = loadcases.resolve(block, study.vehicle)
    prob = duty.build(study, routes_of(block, study.folder), cases, block, "max_axle", study.objective.axles)
    for d in np.random.default_rng(7).uniform(core.lower, core.upper, (2, 2)):
        assert float(core.objective_function()(d)) == pytest.approx(float(prob.functions()[0](d)), rel=1e-7)
