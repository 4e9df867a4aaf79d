"""Study files with tyres: what loads, and every bad input as one line naming the key (exit 2, nothing written)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from optim import StudyError
from optim.pipeline import load_study

ROOT = Path(__file__).resolve().parents[2]
TRUCK_TIR = ROOT / "models" / "tyres" / "data" / "truck_315_80R22_5.tir"

BASE = """study: t
vehicle:
  mass: 20000.0
  yaw_inertia: 2.0e5
  cg_height: {cg}
  axles:
    - {{name: front, x: 2.5, load: {lf}, steer: 1.0, tyres: 2, track_width: 2.04, {front}}}
    - {{name: rear, x: -1.5, load: {lr}, tyres: {n_rear}, track_width: 1.82, {rear}}}
maneuver:
  kind: fixed_path
  radius: 100.0
  speeds_kmh: [{speeds}]
"""


def study_text(cg=1.2, front="tyre: {file: truck.tir}", rear="tyre: {file: truck.tir}", n_rear=4, speeds="20, 50"):
    lf, lr = 20000.0 * 9.81 * 1.5 / 4.0, 20000.0 * 9.81 * 2.5 / 4.0
    return BASE.format(cg=cg, lf=lf, lr=lr, front=front, rear=rear, n_rear=n_rear, speeds=speeds)


def write(tmp_path, text, tir=None):
    (tmp_path / "truck.tir").write_text(tir if tir is not None else TRUCK_TIR.read_text())
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return path


def test_a_study_with_tyre_files_loads_and_records_the_file(tmp_path):
    st = load_study(write(tmp_path, study_text()))
    d = st.vehicle.to_dict()
    assert d["cg_height"] == 1.2
    assert d["axles"][1]["tyres"] == 4 and d["axles"][1]["track_width"] == 1.82
    assert d["axles"][0]["tyre"]["model"] == "magic_formula" and d["axles"][0]["tyre"]["file"] == "truck.tir"
    assert len(d["axles"][0]["tyre"]["sha256"]) == 64
    # the stiffness comes from the file at the static load: 2 tyres * C(F_N/2)
    tyre = st.vehicle.axles[0].tyre
    assert st.vehicle.axles[0].cornering_stiffness == pytest.approx(2 * float(tyre.cornering_stiffness(st.vehicle.axles[0].load / 2)))


def _errors(tmp_path, text, **kw):
    with pytest.raises(StudyError) as exc:
        load_study(write(tmp_path, text, **kw))
    return str(exc.value)


@pytest.mark.parametrize("change, key", [
    (dict(front="tyre: {file: missing.tir}"), "vehicle.axles[0].tyre.file"),
    (dict(front="tyre: {file: truck.tir}, cornering_stiffness: 3.0e5"), "vehicle.axles[0]"),
    (dict(n_rear=3), "vehicle.axles[1].tyres"),
    (dict(n_rear=0), "vehicle.axles[1].tyres"),
    (dict(cg=-0.5), "vehicle.cg_height"),
    (dict(front="tyre: {file: truck.tir}, roll_stiffness_share: 0.7", rear="tyre: {file: truck.tir}, roll_stiffness_share: 0.5"),
     "roll_stiffness_share sums to 1.2"),
    (dict(speeds="20, 100"), "maneuver.speeds_kmh[1]"),  # 7.7 m/s^2: past the wheel-lift / friction limit
])
def test_bad_inputs_name_their_key(tmp_path, change, key):
    msg = _errors(tmp_path, study_text(**change))
    assert key in msg
    assert "Traceback" not in msg


def test_track_width_must_be_positive(tmp_path):
    assert "vehicle.axles[0].track_width" in _errors(tmp_path, study_text().replace("track_width: 2.04", "track_width: 0.0"))


def test_bad_tyre_files_name_the_coefficient(tmp_path):
    tir = TRUCK_TIR.read_text()
    assert "PDY1" in _errors(tmp_path, study_text(), tir=tir.replace("PDY1 ", "XDY1 "))
    assert "PROPERTY_FILE_FORMAT" in _errors(tmp_path, study_text(), tir=tir.replace("'PAC2002'", "'MF_61'"))


def test_refusal_past_the_friction_limit_says_what_it_asks_and_holds(tmp_path):
    msg = _errors(tmp_path, study_text(speeds="20, 40, 60, 80, 100"))
    # file:line first, then the key with its list index in brackets (7.7 = (100/3.6)^2/100)
    assert msg.startswith(f"{tmp_path / 's.yaml'}:12: maneuver.speeds_kmh[4]: 100 km/h on a 100 m circle asks 7.7 m/s^2; "
                          "this vehicle holds at most "), msg


def test_wheel_lift_is_refused(tmp_path):
    # a tall CG: the inner wheels lift before the tyres saturate
    msg = _errors(tmp_path, study_text(cg=3.0, speeds="20, 70"))
    assert "maneuver.speeds_kmh[1]" in msg and "wheel lift" in msg


def test_tyre_model_switch_runs_the_same_vehicle_on_both_models(tmp_path):
    lin = load_study(write(tmp_path, study_text().replace("  cg_height: 1.2\n", "  cg_height: 1.2\n  tyre_model: linear\n")))
    sat = load_study(write(tmp_path, study_text()))
    assert [a.cornering_stiffness for a in lin.vehicle.axles] == pytest.approx([a.cornering_stiffness for a in sat.vehicle.axles])
    assert lin.vehicle.to_dict()["axles"][0]["tyre"]["model"] == "linear"


def test_cli_exit_2_and_nothing_written(tmp_path, capsys):
    from optim.cli import run_main

    path = write(tmp_path, study_text(n_rear=3))
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out)]) == 2  # the CLI's entry, in-process (a real process's exit: test_run.py)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "vehicle.axles[1].tyres" in lines[0] and "Traceback" not in err
    assert not out.exists()


def test_a_magic_formula_study_runs_and_reports_the_friction_fields(tmp_path):
    from optim.cli import run_main

    text = study_text(speeds="30, 60, 80") + "design:\n  variables:\n    - {name: cornering_stiffness_scale, bounds: [0.8, 1.2]}\n"
    path = write(tmp_path, text)
    out = tmp_path / "out"
    assert run_main([str(path), "--out", str(out), "--no-figures"]) == 0  # the figures are not what is tested
    res = json.loads((out / "results.json").read_text())
    for section in ("baseline", "optimum"):
        b = res[section]
        assert len(b["friction_limit_lateral_acceleration"]) == 3 and all(b["steady_state"])
        assert all(0 < u < 1 for u in b["friction_utilisation"])
        assert set(b["tyre_loads"][0][0]) == {"outer", "inner"}
    assert "## Tyres" in (out / "report.md").read_text()


def test_sweep_rows_past_the_limit_say_steady_state_false_with_a_reason(tmp_path):
    from dataclasses import replace

    import numpy as np

    from optim.sweep._model import SweepModel

    text = study_text(cg=0.8, speeds="30, 60") + "design:\n  variables:\n    - {name: cornering_stiffness_scale, bounds: [0.8, 1.2]}\n"
    st = load_study(write(tmp_path, text))
    st = replace(st, maneuver=replace(st.maneuver, speeds=(30 / 3.6, 120 / 3.6)))  # 11 m/s^2 on 100 m: no steady state
    model = SweepModel.from_study(st, backend="casadi")
    rows = model.rows(0, np.array([[1.0]]))
    assert list(rows["steady_state"]) == [True, False]
    assert rows["steady_state_reason"][0] == "" and rows["steady_state_reason"][1] in ("no_solution", "fold", "wheel_lift")
    assert not rows["feasible"][1]
