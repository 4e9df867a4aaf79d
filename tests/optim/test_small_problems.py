"""The smaller problems of bad input and reporting, each against an independent truth."""
import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import minimize_scalar

from models.handling import characteristic_speed_value, yaw_rate_gain
from optim.cli import run_main
from optim.pipeline import load_study
from optim.reporting._mdtext import md_text, printable
from tests.optim.test_tyre_inputs import TRUCK_TIR, study_text

ROOT = Path(__file__).resolve().parents[2]
TWO_AXLES = {"study": "two", "vehicle": {"mass": 2000.0, "yaw_inertia": 3000.0, "axles": [
    {"name": "front", "x": 1.2, "steer": 1.0, "cornering_stiffness": 60000.0},
    {"name": "rear", "x": -1.5, "cornering_stiffness": 80000.0}]},
    "maneuver": {"kind": "fixed_path", "radius": 100.0, "speeds_kmh": [30.0]}}


def test_one_bad_tyre_file_gives_its_own_errors_only(tmp_path, capsys):
    (tmp_path / "truck.tir").write_text(re.sub(r"^PKY1\s*=\s*\S+", "PKY1 = 5", TRUCK_TIR.read_text(), flags=re.M))
    (tmp_path / "s.yaml").write_text(study_text())
    assert run_main([str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 2 and all("tyre.file: tyre file 'truck.tir'" in line for line in lines)  # one per axle
    assert not any("critical speed" in line for line in lines)


@pytest.mark.parametrize("char", ["\x00", "\x07", "\x1b", "\x7f"])
def test_control_characters_in_study_text_are_refused_naming_the_key(tmp_path, capsys, char):
    data = dict(TWO_AXLES, description=f"a description{char}with a control character")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    assert run_main([str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert re.search(r"s\.yaml:\d+: description: .*control character", err), err
    assert not (tmp_path / "o").exists()


def test_no_control_character_reaches_report_md(tmp_path):
    assert printable("a\x00b\x07c\td\ne\x9b") == "abc\td\ne"
    assert md_text("bell\x07") == "bell"
    data = dict(TWO_AXLES, description="tab\there\nand a new line")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    assert run_main([str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    text = (tmp_path / "o" / "report.md").read_text()
    assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]", text)


def test_a_reversed_steer_gain_keeps_the_characteristic_speed_of_an_understeering_vehicle(tmp_path):
    """steer -1 on the only steered axle: the same vehicle, its wheel turned the other way; the yaw gain's size
    (brute force over speeds) still peaks at the characteristic speed."""
    speeds = {}
    for steer in (1.0, -1.0):
        data = json.loads(json.dumps(TWO_AXLES))
        data["vehicle"]["axles"][0]["steer"] = steer
        (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
        p = load_study(tmp_path / "s.yaml").vehicle.params()
        v_char = characteristic_speed_value(p)
        best = minimize_scalar(lambda v: -abs(float(yaw_rate_gain(p, v))), bounds=(1.0, 60.0), method="bounded",
                               options={"xatol": 1e-6})
        assert best.x == pytest.approx(v_char, rel=1e-4)
        speeds[steer] = v_char
    assert speeds[-1.0] == pytest.approx(speeds[1.0], rel=1e-12) and np.isfinite(speeds[1.0])


def test_a_slip_stiffness_of_no_tyre_is_refused(tmp_path, capsys):
    data = dict(TWO_AXLES, route={"routes": [{"name": "r", "segments": [{"length": 100.0, "radius": 50.0, "speed_kmh": 30.0}]}],
                                  "longitudinal": {"slip_stiffness_per_load": 1e-300}})
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(data))
    assert run_main([str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "route.longitudinal.slip_stiffness_per_load: " in capsys.readouterr().err
