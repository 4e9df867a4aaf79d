"""The paper presets carry a friction coefficient (their tyre files' PDY1): a study past it is refused
when it loads, an optimum keeps a margin below it, and a sweep's rows past it say why they fail."""
from __future__ import annotations

import math

import numpy as np
import pytest

from models import nonlinear
from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from optim.core._evaluate import evaluate_design
from optim.pipeline import load_study, solve
from optim.problem import FRICTION_MARGIN, build_problem
from optim.sweep._model import SweepModel
from tests.optim.studies import write_study

G = 9.81
PDY1 = {"heavy_passenger_vehicle": 0.73957, "light_commercial_vehicle": 1.0}  # models/tyres/data/*.tir, LMUY = 1


@pytest.mark.parametrize("make", [heavy_passenger_vehicle, light_commercial_vehicle])
def test_every_axle_of_the_paper_presets_has_its_files_pdy1(make):
    v = make()
    assert [a.tyre.mu for a in v.axles] == [PDY1[v.name]] * len(v.axles)


def test_two_axle_limit_is_mu_g():
    """Two axles, no load transfer: statics fix F_i = M a_y * (share of F_N,i), so every axle's
    utilisation is a_y / (mu g) and the limit is mu g exactly, on any circle."""
    for radius in (50.0, 100.0, 400.0):
        lim = nonlinear.friction_limit(light_commercial_vehicle(), radius)["lateral_acceleration"]
        assert lim == pytest.approx(PDY1["light_commercial_vehicle"] * G, rel=1e-6)


def test_four_axle_limit_is_below_mu_g():
    """sum F_i = M a_y and |F_i| <= mu F_N,i give a_y <= mu g; statically indeterminate axles share
    unevenly, so the four-axle vehicle holds less."""
    lim = nonlinear.friction_limit(heavy_passenger_vehicle(), 100.0)["lateral_acceleration"]
    assert 6.0 < lim <= PDY1["heavy_passenger_vehicle"] * G
    assert lim < (100 / 3.6) ** 2 / 100.0  # so 100 km/h on 100 m (7.7 m/s^2) has no steady state


@pytest.mark.parametrize("preset,speeds,index,asks", [
    ("heavy_passenger_vehicle", "[20, 40, 60, 80, 100]", 4, "100 km/h on a 100 m circle asks 7.7 m/s^2"),
    ("light_commercial_vehicle", "[20, 60, 120]", 2, "120 km/h on a 100 m circle asks 11 m/s^2"),  # > mu g = 9.8
])
def test_paper_presets_past_the_limit_are_refused_at_load(tmp_path, capsys, preset, speeds, index, asks):
    from optim.cli import run_main

    path = write_study(tmp_path, f"study: past\nvehicle: {{preset: {preset}}}\n"
                           f"maneuver: {{kind: fixed_path, radius: 100.0, speeds_kmh: {speeds}}}\n")
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out)]) == 2  # the CLI's exit code (a real process's: tests/optim/test_run.py)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert f"maneuver.speeds_kmh[{index}]: {asks}; this vehicle holds at most" in lines[0]
    assert not out.exists()


def test_an_optimum_near_the_limit_keeps_the_friction_margin(tmp_path):
    """At 98.2 % of the baseline's friction limit the kinematic (unconstrained) optimum uses more than
    1 - margin of a tyre's friction: IPOPT must land on the margin, where a brute-force scan of the
    steer gain finds the best design that keeps it."""
    radius = 150.0
    lim = nonlinear.friction_limit(heavy_passenger_vehicle(), radius)["lateral_acceleration"]
    kmh = round(math.sqrt(0.982 * lim * radius) * 3.6, 2)
    study = load_study(write_study(tmp_path, f"""
study: near_limit
vehicle: {{preset: heavy_passenger_vehicle}}
maneuver: {{kind: fixed_path, radius: {radius}, speeds_kmh: [{kmh}]}}
design:
  variables:
    - {{name: steer, axle: front2, bounds: [0.0, 1.2]}}
objective: {{measure: total}}
"""))
    res = solve(study)
    opt = res.optimum
    u_opt = opt.evaluation.extra["friction_utilisation"][0]
    assert opt.solver.success
    assert u_opt == pytest.approx(1 - FRICTION_MARGIN, abs=1e-6)  # the constraint is active, with its margin

    problem = build_problem(study)
    grid = np.linspace(0.0, 1.2, 481)
    # the scan evaluates the design's outputs at every grid point at once (no solver)
    u = np.array(problem.outputs_function().map(len(grid)).call({"d": grid[None, :]})["friction_utilisation"]).ravel()
    obj = np.array(problem.objective_function().map(len(grid))(grid[None, :])).ravel()
    assert u[0] == evaluate_design(problem, [grid[0]])["friction_utilisation"][0]  # what results.json reports
    assert u[np.argmin(obj)] > 1 - FRICTION_MARGIN  # unconstrained, the best design would eat the margin
    ok = u <= 1 - FRICTION_MARGIN
    assert ok.any() and not ok.all()
    best = np.flatnonzero(ok)[np.argmin(obj[ok])]
    assert opt.design["steer[front2]"] == pytest.approx(grid[best], abs=grid[1] - grid[0])
    assert opt.evaluation.objective <= obj[best] + 1e-9 * obj[best]


def test_a_sweep_past_the_limit_gives_rows_without_steady_state_and_a_reason(tmp_path):
    study = load_study(write_study(tmp_path, """
study: sweep_past
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
"""))
    model = SweepModel.from_study(study, [200.0, 100.0], backend="casadi")
    rows = model.rows(0, np.array([[0.5], [0.6937]]))
    past = (rows["speed"] ** 2 / rows["radius"]) > PDY1["heavy_passenger_vehicle"] * G  # independent: a_y > mu g
    assert past.sum() == 2  # 100 km/h on 100 m, both designs
    assert not rows["steady_state"][past].any() and rows["steady_state"][~past].all()
    assert all(r == "friction" for r in np.asarray(rows["steady_state_reason"])[past])
    assert all(not r for r in np.asarray(rows["steady_state_reason"])[~past])
    assert not rows["feasible"][past].any()
