"""Studies with the static roll model: roll results per speed and the rollover block against the
textbook formula, the srt constraint metric, and every bad roll input as one line (exit 2, nothing written)."""
from __future__ import annotations

import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from models.presets import truck_8x4_laden
from models.roll import rollover, srt_expression
from models.vehicle import GRAVITY as g
from optim import StudyError
from optim.pipeline import load_study, run
from tests.optim.placeholder_figures import placeholder_figures

ROOT = Path(__file__).resolve().parents[2]

STUDY = """study: roll_check
vehicle:
  preset: truck_8x4_laden
{vehicle}maneuver:
  kind: fixed_path
  radius: 200.0
  speeds_kmh: [40, 80]
design:
  variables:
    - {{name: {variable}, axle: front2, bounds: [{bounds}]}}
  constraints:
    - {{metric: srt, min: 0.35}}
objective:
  measure: total
"""


def study(tmp_path, vehicle="", variable="steer", bounds="0.3, 1.0"):
    path = tmp_path / "s.yaml"
    path.write_text(STUDY.format(vehicle=vehicle, variable=variable, bounds=bounds))
    return path


def textbook_roll(vehicle, a_y):
    """phi and each axle's transfer before any lift, written out: m_s h' a_y / (sum K - m_s g h')."""
    axles = vehicle.axles
    m_u = np.array([a.unsprung_mass for a in axles])
    h_u = np.array([a.tyre.saturating.dimensions.unloaded_radius for a in axles])
    h_r = np.array([a.roll_centre_height for a in axles])
    K = np.array([a.roll_stiffness for a in axles])
    T = np.array([a.track_width for a in axles])
    m_si = np.array([a.load for a in axles]) / g - m_u
    m_s = m_si.sum()
    h_s = (vehicle.mass * vehicle.cg_height - m_u @ h_u) / m_s
    h1 = h_s - m_si @ h_r / m_s
    phi = m_s * h1 * a_y / (K.sum() - m_s * g * h1)
    return phi, (K * phi + a_y * (m_si * h_r + m_u * h_u)) / T


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """The roll study run once; its figures are placeholders (what roll_load_transfer.png shows is checked in
    tests/optim/reporting/test_plots.py and on the main study's PNGs): the run still asks for each figure by
    name, writes it and builds report.html beside it."""
    folder = tmp_path_factory.mktemp("roll")
    out = folder / "out"
    with placeholder_figures():
        run(load_study(study(folder)), out)
    return json.loads((out / "results.json").read_text()), (out / "report.md").read_text(), out


def test_roll_results_per_speed_are_the_textbook_ones(solved):
    res, _, _ = solved
    v = truck_8x4_laden()
    for case in (res["baseline"], res["optimum"]):
        for j, a_y in enumerate(case["lateral_acceleration"]):
            phi, transfer = textbook_roll(v, a_y)
            assert case["roll_angle"][j] == pytest.approx(phi, rel=1e-10)
            np.testing.assert_allclose(case["axle_load_transfer"][j], transfer, rtol=1e-10)
            # the tyre loads carry it: outer - inner = 2 dFz over each side's tyres
            loads = case["tyre_loads"][j]
            for i, a in enumerate(v.axles):
                assert (loads[i]["outer"] - loads[i]["inner"]) * a.tyres / 2 == pytest.approx(2 * transfer[i], rel=1e-10)


def test_rollover_block_and_which_limit_binds(solved):
    res, report, out = solved
    v = truck_8x4_laden()
    r = rollover([a.load for a in v.axles], v.mass, v.roll_setup())
    block = res["baseline"]["rollover"]
    assert block["srt"] == pytest.approx(r.lateral_acceleration / g, rel=1e-12)
    assert block["roll_angle_at_srt"] == pytest.approx(r.roll_angle, rel=1e-12)
    assert block["srt"] >= 0.35
    # linear tyres with mu 0.74: the truck rolls over (0.50 g) before its tyres saturate
    assert block["binding"] == "rollover" and set(res["baseline"]["friction_limit_reason"]) == {"rollover"}
    assert res["baseline"]["friction_limit_lateral_acceleration"][0] == pytest.approx(r.lateral_acceleration, rel=1e-3)
    assert res["optimum"]["rollover"]["binding"] == "rollover"
    assert "## Roll and rollover" in report and f"**{block['srt']:.3f} g**" in report
    assert (out / "roll_load_transfer.png").is_file()
    assert "fig-roll_load_transfer" in (out / "report.html").read_text()
    assert any(c["label"] == "srt" for c in res["constraints"])


def test_srt_metric_and_its_derivatives_follow_the_loads():
    v = truck_8x4_laden()
    roll = v.roll_setup()
    loads = np.array([a.load for a in v.axles])
    load = ca.SX.sym("load", 4)
    expr = srt_expression(load, v.mass, roll)
    f = ca.Function("srt", [load], [expr, ca.jacobian(expr, load)])
    for moved in (loads + np.array([2000.0, -1000.0, 500.0, -1500.0]), loads + np.array([-3e4, -3e4, 3e4, 3e4])):
        # the tandem's tie broken, and the steered axles lifting first: other orders than the preset's
        assert float(f(moved)[0]) == pytest.approx(rollover(moved, v.mass, roll).lateral_acceleration, rel=1e-12)
    loads = loads + np.array([2000.0, -1000.0, 500.0, -1500.0])  # away from a tie
    grad = np.array(f(loads)[1]).ravel()
    for k in range(4):
        step = np.zeros(4)
        step[k] = 1.0
        fd = (rollover(loads + step, v.mass, roll).lateral_acceleration
              - rollover(loads - step, v.mass, roll).lateral_acceleration) / 2
        assert grad[k] == pytest.approx(fd, rel=1e-5, abs=1e-12)


def test_load_transfer_rigid_is_the_rigid_body(tmp_path):
    path = tmp_path / "rigid.yaml"
    path.write_text(STUDY.format(vehicle="  load_transfer: rigid\n", variable="steer", bounds="0.3, 1.0")
                    .replace("  constraints:\n    - {metric: srt, min: 0.35}\n", ""))
    v = load_study(path).vehicle
    assert v.roll_setup() is None and v.tyre_setup().roll is None
    from models.axles import side_loads

    loads = np.array([a.load for a in v.axles])
    T = np.array([a.track_width for a in v.axles])
    outer = np.array(side_loads(v.params(), v.tyre_setup(), 2.0)[0]).ravel()
    np.testing.assert_allclose(outer, loads / 2 + loads / loads.sum() * v.mass * 2.0 * v.cg_height / T, rtol=1e-14)


OVERRIDE = "  axle_overrides:\n    {axle}: {{{key}: {value}}}\n"


@pytest.mark.parametrize("vehicle, variable, needle", [
    (OVERRIDE.format(axle="rear1", key="roll_stiffness", value="0.0"), "steer", "vehicle.axle_overrides.rear1.roll_stiffness"),
    (OVERRIDE.format(axle="rear1", key="roll_stiffness", value="-2.0e5"), "steer", "vehicle.axle_overrides.rear1.roll_stiffness"),
    (OVERRIDE.format(axle="front1", key="roll_centre_height", value="1.9"), "steer", "roll centre 1.9 m is not below the sprung mass's CG"),
    (OVERRIDE.format(axle="rear2", key="unsprung_mass", value="9000.0"), "steer", "unsprung_mass 9000 kg must be >= 0 and below the axle's load"),
    ("  load_transfer: rigid\n", "steer", "srt needs the static roll model"),
    (OVERRIDE.format(axle="rear2", key="roll_stiffness_share", value="0.25"), "steer", "roll_stiffness_share is the rigid body's split"),
], ids=["zero-stiffness", "negative-stiffness", "roll-centre-above-cg", "unsprung-above-load", "srt-without-roll",
        "share-with-roll"])
def test_bad_roll_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, vehicle, variable, needle):
    from optim.cli import run_main

    path = study(tmp_path, vehicle, variable, "0.3, 1.0")
    with pytest.raises(StudyError) as exc:
        load_study(path)
    assert needle in str(exc.value)
    if variable == "steer" and "unsprung" in needle:  # once through the command line: exit 2, one line, no folder
        out = tmp_path / "out"
        code = run_main([str(path), "--out", str(out)])
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and lines[0].startswith("error: ") and str(path) in lines[0]
        assert "vehicle.axle_overrides.rear2.unsprung_mass" in lines[0] and "Traceback" not in err
        assert not out.exists()


def test_roll_stiffness_variant_moves_the_transfer_as_the_textbook_says():
    from optim.stages._variants import modified_vehicle

    base = truck_8x4_laden()
    mods = [{"name": "roll_stiffness", "axle": n, "value": k}
            for n, k in (("front1", 6.0e5), ("front2", 6.0e5), ("rear1", 5.0e5), ("rear2", 5.0e5))]
    v = modified_vehicle(base, mods)
    assert [a.roll_stiffness for a in v.axles] == [6.0e5, 6.0e5, 5.0e5, 5.0e5]
    assert v.roll_setup().roll_stiffness == (6.0e5, 6.0e5, 5.0e5, 5.0e5)
    from models.roll import state_function

    a_y = 2.5
    t = np.array(state_function(v.roll_setup())([a.load for a in v.axles], v.mass, a_y)[0]).ravel()
    np.testing.assert_allclose(t, textbook_roll(v, a_y)[1], rtol=1e-10)
    t0 = textbook_roll(base, a_y)[1]
    assert np.all(t[:2] > t0[:2]) and np.all(t[2:] < t0[2:])  # the stiffer front takes more


@pytest.fixture(scope="module")
def split_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("split") / "out"
    run(load_study(ROOT / "studies" / "truck_8x4_roll.yaml"), out, figures=False, progress=False)  # only its results are read
    return json.loads((out / "results.json").read_text())["variants"]


def test_the_roll_split_study_moves_wear_only_with_load_sensitive_tyres(split_study):
    models = split_study["tyre_models"]
    assert models["magic_formula"]["verdict"].startswith("holds")
    # a linear tyre's force does not depend on its load: the split changes no wear at all
    for case in models["linear"]["cases"].values():
        assert all(abs(c) < 1e-9 for c in case["fixed_path"]["axle_wear_change_percent"])
