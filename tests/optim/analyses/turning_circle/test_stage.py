"""The turning circle as a result (stage ``turning_circle``) and as a constraint IPOPT keeps (against a scan)."""
import json
from pathlib import Path

import numpy as np
import pytest

from models.turning import swept_width_of, turning_circle_of
from optim import Caches, StudyError
from optim.core._design import vehicle_at
from optim.pipeline import load_study, run, solve

ROOT = Path(__file__).resolve().parents[4]
LIMIT = 13.0
STUDY = {"study": "turn", "vehicle": {"preset": "truck_8x4_laden"},
         "maneuver": {"kind": "step_steer", "steer_deg": 1.0, "speeds_kmh": [20.0, 40.0, 60.0]},
         "design": {"variables": [{"name": "wheelbase_scale", "bounds": [0.7, 1.4]}],
                    "constraints": [{"metric": "turning_circle", "max": LIMIT}]}}


def test_ipopt_keeps_the_turning_circle_within_its_limit_and_matches_the_scan():
    """Under one steering input a longer truck wears less, and turns wider: the constraint decides the optimum."""
    study = load_study(STUDY)
    owner = Caches()  # the scan evaluates the graph IPOPT solved on: built once
    res = solve(study, owner)
    w_opt = res.optimum.design["wheelbase_scale"]
    scale = np.linspace(0.7, 1.4, 281)
    from optim.problem import build_problem

    prob = build_problem(study, caches=owner)
    import casadi as ca

    objective = ca.Function("f", [prob.d], [prob.outputs["objective"]])
    wear = np.array([float(objective(w)) for w in scale])
    circles = np.array([turning_circle_of(vehicle_at(study.vehicle, study.variables, [w])).wall_to_wall_radius for w in scale])
    assert np.argmin(wear) == len(scale) - 1 and circles[-1] > LIMIT  # unconstrained: the longest, infeasible
    feasible = circles <= LIMIT
    best = np.argmin(np.where(feasible, wear, np.inf))
    tc_opt = turning_circle_of(vehicle_at(study.vehicle, study.variables, [w_opt])).wall_to_wall_radius
    assert tc_opt == pytest.approx(LIMIT, abs=1e-6)  # on the constraint
    assert res.optimum.objective <= wear[best] + 1e-9 * wear[best]
    assert abs(w_opt - scale[best]) <= scale[1] - scale[0]


def test_the_turning_circle_constraint_holds_where_the_second_axles_lock_limits():
    """studies/truck_8x4_turning_circle.yaml: the max-axle optimum of front2's gain lies past the ratio of the
    locks (28.37/39.0), where front2's lock sets full lock; IPOPT ends on the 12.5 m circle, as the scan does."""
    import casadi as ca

    from optim.problem import build_problem

    study = load_study(ROOT / "studies" / "truck_8x4_turning_circle.yaml")
    owner = Caches()  # the scan evaluates the graph IPOPT solved on: built once
    res = solve(study, owner)
    assert res.optimum.solver.status == "Solve_Succeeded"
    s2 = res.optimum.design["steer[front2]"]
    assert s2 > 28.37 / 39.0
    prob = build_problem(study, caches=owner)
    objective = ca.Function("f", [prob.d], [prob.outputs["objective"]])
    gains = np.linspace(0.3, 1.0, 351)
    wear = np.array([float(objective(g)) for g in gains])
    steer = [a.steer for a in study.vehicle.axles]
    k = study.vehicle.index("front2")

    def front2_at(gain):  # the vehicle with front2's gain typed over its axles
        return study.vehicle.with_axles(steer=steer[:k] + [gain] + steer[k + 1:])

    circles = np.array([turning_circle_of(front2_at(g)).wall_to_wall_radius for g in gains])
    best = np.argmin(np.where(circles <= 12.5, wear, np.inf))
    assert np.argmin(wear) > best and circles[np.argmin(wear)] > 12.5  # the constraint decides
    assert abs(s2 - gains[best]) <= gains[1] - gains[0]
    assert res.optimum.objective <= wear[best] * (1 + 1e-9)
    assert turning_circle_of(vehicle_at(study.vehicle, study.variables, [s2])).wall_to_wall_radius == pytest.approx(12.5, abs=1e-6)


def test_a_geometry_metric_needs_a_body_and_a_lock():
    data = dict(STUDY, vehicle={"preset": "heavy_passenger_vehicle"})  # the paper's preset: no body
    with pytest.raises(StudyError, match=r"design.constraints\[0\].metric: turning_circle needs the vehicle's body"):
        load_study(data)


def test_results_give_the_turning_circle_the_eu_check_and_the_swept_path(tmp_path):
    data = {"study": "turn", "vehicle": {"preset": "nordic_6x2_tag"},
            "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [30.0]}}
    run(data, out=tmp_path / "out", figures=False)
    res = json.loads((tmp_path / "out" / "results.json").read_text())["turning_circle"]
    study = load_study(data)
    tc = turning_circle_of(study.vehicle)
    for key in ("kerb_to_kerb_radius", "wall_to_wall_radius", "inner_radius"):
        assert res[key] == pytest.approx(getattr(tc, key), rel=1e-12)
    assert res["eu_96_53"]["passes"] is True and res["eu_96_53"]["inner_radius_at_12_5m"] >= 5.3
    assert res["swept_path"]["swept_width"] == pytest.approx(swept_width_of(study.vehicle), rel=1e-12)
    report = (tmp_path / "out" / "report.md").read_text()
    assert "## Turning circle and low-speed swept path" in report


def test_a_vehicle_without_a_body_reports_no_turning_circle(tmp_path):
    data = {"study": "paper_like", "vehicle": {"preset": "light_commercial_vehicle"},
            "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [30.0]}}
    run(data, out=tmp_path / "out", figures=False)
    assert "turning_circle" not in json.loads((tmp_path / "out" / "results.json").read_text())
