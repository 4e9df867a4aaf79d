"""vehicle.kinematics in studies: its default, the IPOPT optimum on the exact kinematics against a scan of
the steady-state objective, what results and reports say, and bad input."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml

from models.presets import truck_8x4_laden
from optim.pipeline import load_study
from optim.problem import build_problem
from optim.solvers._ipopt import solve
from optim.study import Maneuver, Objective, Study, Variable
from tests.optim.studies import write_study

CIRCLE = "maneuver: {kind: fixed_path, radius: 12.0, speeds_kmh: [3, 7, 12]}\n"


@pytest.mark.parametrize("vehicle, expected", [
    ("{preset: truck_8x4_laden}", "exact"),
    ("{preset: nordic_6x2_tag}", "exact"),
    ("{preset: heavy_passenger_vehicle}", "small_angle"),  # the seed paper's idealisation
    ("{preset: light_commercial_vehicle}", "small_angle"),
    ("{preset: truck_8x4_laden, kinematics: small_angle}", "small_angle"),
    ("{preset: heavy_passenger_vehicle, kinematics: exact}", "exact"),
])
def test_default_kinematics_by_preset(tmp_path, vehicle, expected):
    study = load_study(write_study(tmp_path, f"study: k\nvehicle: {vehicle}\n" + CIRCLE))
    assert study.vehicle.kinematics == expected
    assert study.vehicle.tyre_setup().kinematics == expected


def test_paper_studies_stay_small_angle():
    from pathlib import Path

    for path in sorted((Path(__file__).resolve().parents[2] / "studies" / "paper").glob("*.yaml")):
        assert load_study(path).vehicle.kinematics == "small_angle", path.name


def exact_study(measure):
    veh = replace(truck_8x4_laden(), kinematics="exact")
    speeds = tuple(v / 3.6 for v in (3, 7, 12))
    return Study(name="t", description="", vehicle=veh, maneuver=Maneuver("fixed_path", speeds, None, 12.0),
                 objective=Objective(measure, (0, 1, 2, 3), (1.0,) * len(speeds)),
                 variables=(Variable("steer", "front2", (0.3, 1.0)),), constraints=())


@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_ipopt_on_the_exact_kinematics_matches_a_scan(measure):
    """Linear tyres on the exact kinematics: the NLP carries the steady states as variables (no closed
    form); its optimum against a scan of the unrolled-Newton objective, a separate route to the numbers."""
    pr = build_problem(exact_study(measure))
    assert pr.saturating and pr.nlp_z is not None
    res = solve(pr)
    assert res.success, res.status
    f = pr.objective_function()
    grid = np.linspace(0.3, 1.0, 1401)
    values = np.array([float(f(g)) for g in grid])
    assert res.x[0] == pytest.approx(grid[int(np.argmin(values))], abs=1e-3)
    assert res.fun <= values.min() * (1 + 1e-9)
    # and the exact optimum is not the small-angle one on this tight circle
    small = build_problem(replace(exact_study(measure), vehicle=truck_8x4_laden()))
    assert abs(solve(small).x[0] - res.x[0]) > 1e-3


def truck_numbers(vehicle, axle=lambda a: {}):
    """The laden 8x4 truck's axles as numbers of its own (``vehicle``: its other keys; ``axle(a)``: more keys of
    axle ``a``), on linear tyres without a tyre file and without its roll model and body: a run of it has no
    tyres or turning-circle stage (they need the file and the body), which the tests using it do not read."""
    v = truck_8x4_laden()
    axles = [{"name": a.name, "x": a.x, "cornering_stiffness": a.cornering_stiffness, "steer": a.steer, "load": a.load,
              "tyres": a.tyres} | axle(a) for a in v.axles]
    return yaml.safe_dump({"vehicle": {"mass": v.mass, "yaw_inertia": v.yaw_inertia, "axles": axles} | vehicle})


def test_results_and_report_name_the_kinematics_and_the_bound_says_it_does_not_apply(tmp_path):
    from optim.cli import run_main

    # the truck's default kinematics is the preset's (test_default_kinematics_by_preset): here it is given
    path = write_study(tmp_path, "study: k\n" + truck_numbers({"kinematics": "exact"}) + CIRCLE
                 + "design:\n  variables:\n    - {name: steer, axle: front2, bounds: [0.3, 1.0]}\n"
                 + "objective: {measure: total}\nbound: {}\n")
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out), "--no-figures"]) == 0  # results and report are read, not the figures
    res = json.loads((out / "results.json").read_text())
    assert res["vehicle"]["kinematics"] == "exact"
    assert res["baseline"]["kinematics"] == "exact"
    lw = np.array(res["baseline"]["longitudinal_work"])
    assert lw.shape == (3, 4) and np.all(lw[:, 2:] > 0) and np.all(lw[:, :2] == 0)  # the tandem drives
    assert res["bound"]["basis"] == {"kinematics": "small_angle", "study_kinematics": "exact", "applies": False,
                                     "reason": "the bound is the small-angle model's; the study runs on the exact kinematics"}
    report = (out / "report.md").read_text()
    assert "Kinematics `exact`" in report
    assert "does not certify the exact-kinematics optimum" in report


TWO_TRACK = """vehicle:
  preset: truck_8x4_laden
  model: two_track
  axle_overrides:
    front1: {ackermann: 1.0}
    rear1: {twin_spacing: 0.35}
    rear2: {twin_spacing: 0.35}
"""
CUSTOM = """vehicle:
  model: two_track
  mass: 1500.0
  yaw_inertia: 2500.0
  axles:
    - {name: front, x: 1.2, cornering_stiffness: 120000.0, steer: 1.0, track_width: 1.5}
    - {name: rear, x: -1.4, cornering_stiffness: 110000.0}
"""


def test_two_track_results_per_wheel(tmp_path):
    from optim.cli import run_main

    # TWO_TRACK's vehicle (Ackermann 1 on front1, twins 0.35 m apart) as numbers: the same twelve wheels
    path = write_study(tmp_path, "study: k\n" + truck_numbers({"model": "two_track"}, lambda a: {"track_width": a.track_width} | (
        {"ackermann": 1.0} if a.name == "front1" else {}) | ({"twin_spacing": 0.35} if a.tyres == 4 else {})) + CIRCLE
                 + "design:\n  variables:\n    - {name: steer, axle: front2, bounds: [0.3, 1.0]}\n")
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out), "--no-figures"]) == 0  # results and report are read, not the figures
    res = json.loads((out / "results.json").read_text())
    assert res["vehicle"]["model"] == "two_track"
    for design in (res["baseline"], res["optimum"]):
        wheels = design["wheels"]
        assert len(wheels) == 12 and wheels[0] == {"axle": "front1", "side": "left", "tyre": "single"}
        assert wheels[4] == {"axle": "rear1", "side": "left", "tyre": "inner"}
        for key in ("wheel_slip_angles", "wheel_lateral_forces", "wheel_wear"):
            assert np.array(design[key]).shape == (3, 12), key
        # the wheels' wear sums to the axles'
        w = np.array(design["wheel_wear"])
        axle_of = [design["wheels"][k]["axle"] for k in range(12)]
        names = [a["name"] for a in res["vehicle"]["axles"]]
        summed = np.array([[w[j, [k for k in range(12) if axle_of[k] == n]].sum() for n in names] for j in range(3)])
        np.testing.assert_allclose(summed, np.array(design["wear"]), rtol=1e-12)


@pytest.mark.parametrize("text, needle", [
    ("vehicle: {preset: truck_8x4_laden, kinematics: exactly}\n" + CIRCLE, "vehicle.kinematics"),
    (TWO_TRACK.replace("ackermann: 1.0", "ackermann: 1.5") + CIRCLE, "vehicle.axle_overrides.front1.ackermann"),
    (TWO_TRACK.replace("ackermann: 1.0", "ackermann: -0.1") + CIRCLE, "vehicle.axle_overrides.front1.ackermann"),
    (TWO_TRACK.replace("rear1: {twin_spacing: 0.35}", "rear1: {twin_spacing: 1.9}") + CIRCLE,
     "vehicle.axle_overrides.rear1.twin_spacing: axle 'rear1': twin spacing 1.9 m is not narrower than its track"),
    (CUSTOM + CIRCLE, "vehicle.axles[1].track_width: axle 'rear' needs a track_width for model two_track"),
    (TWO_TRACK.replace("model: two_track", "model: two_track\n  kinematics: small_angle") + CIRCLE, "vehicle.kinematics"),
    (TWO_TRACK.replace("  model: two_track\n", "") + CIRCLE, "act on model two_track only"),
    (TWO_TRACK + CIRCLE + "design:\n  variables:\n    - {name: ackermann, axle: front1, bounds: [0.0, 1.2]}\n",
     "design.variables[0]: 1.2 - lies outside the physical range [0, 1]"),
    (TWO_TRACK + CIRCLE + "design:\n  variables:\n    - {name: ackermann, axle: rear1, bounds: [0.0, 1.0]}\n",
     "axle 'rear1' is not steered"),
    (TWO_TRACK + CIRCLE + "design:\n  variables:\n    - {name: twin_spacing, axle: rear1, bounds: [0.2, 1.9]}\n",
     "twin spacing up to 1.9 m is not narrower than the track 1.82 m"),
    ("vehicle: {preset: truck_8x4_laden}\n" + CIRCLE + "design:\n  variables:\n    - {name: ackermann, axle: front1, bounds: [0, 1]}\n",
     "acts on the two-track model only"),
])
def test_bad_kinematics_is_one_line_exit_2_nothing_written(tmp_path, capsys, text, needle):
    from optim.cli import run_main

    path = write_study(tmp_path, "study: k\n" + text)
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert needle in lines[0]
    assert not out.exists()


@pytest.mark.parametrize("variable, bounds", [("ackermann", (0.0, 1.0)), ("twin_spacing", (0.2, 0.5))])
def test_ipopt_on_two_track_design_variables_matches_a_scan(variable, bounds):
    """The Ackermann fraction of the first axle and the twin spacing of the first rear axle as design
    variables of the two-track model: IPOPT's optimum against a scan of the unrolled-Newton objective."""
    from models.presets import truck_8x4_laden

    base = truck_8x4_laden()
    axles = [replace(a, ackermann=0.5 if a.name == "front1" else 0.0, twin_spacing=0.35 if a.tyres == 4 else None)
             for a in base.axles]
    veh = replace(base, kinematics="exact", model="two_track", axles=tuple(axles))
    speeds = tuple(v / 3.6 for v in (3, 7, 12))
    axle = "front1" if variable == "ackermann" else "rear1"
    st = Study(name="t", description="", vehicle=veh, maneuver=Maneuver("fixed_path", speeds, None, 15.0),
               objective=Objective("total", (0, 1, 2, 3), (1.0,) * len(speeds)),
               variables=(Variable(variable, axle, bounds),), constraints=())
    pr = build_problem(st)
    assert pr.saturating
    res = solve(pr)
    assert res.success, res.status
    f = pr.objective_function()
    grid = np.linspace(*bounds, 301)
    values = np.array([float(f(g)) for g in grid])
    assert res.fun <= values.min() * (1 + 1e-9)
    assert res.x[0] == pytest.approx(grid[int(np.argmin(values))], abs=2 * (bounds[1] - bounds[0]) / 300)
    assert values.max() > values.min() * (1 + 1e-6)  # the variable acts on the objective
