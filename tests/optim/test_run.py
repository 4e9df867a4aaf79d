"""What a run writes for a good study (the shared run of the main study, tests/conftest.py),
and that bad input to ``python -m optim.run`` exits non-zero and writes nothing."""
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from optim.runtime import _output as output

ROOT = Path(__file__).resolve().parents[2]


def run_cli(*args, cwd=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "optim.run", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd or ROOT, env=env, timeout=300)


@pytest.fixture(scope="module")
def heavy(main_run):
    return main_run, json.loads((main_run / "results.json").read_text())


def test_writes_results_report_plots_and_provenance(heavy):
    out, _ = heavy
    for name in ("results.json", "report.md", "wear_vs_speed.png", "objective_scan.png", "study_resolved.json"):
        assert (out / name).is_file(), name
    prov = json.loads((out / "study_resolved.json").read_text())["provenance"]
    assert len(prov["study_sha256"]) == 64 and "casadi" in prov["packages"]
    assert not list(out.glob(".*.tmp"))


def test_results_json_layout_and_units(heavy):
    _, res = heavy
    assert res["study"] == "heavy_passenger_vehicle"
    assert set(res["vehicle"]) >= {"mass", "yaw_inertia", "reference_load", "axles"}
    assert set(res["vehicle"]["axles"][0]) >= {"name", "x", "cornering_stiffness", "load", "steer"}
    speeds = res["maneuver"]["speeds"]
    assert speeds[0] == pytest.approx(20 / 3.6)  # m/s, not km/h
    n_axles = len(res["vehicle"]["axles"])
    for block in ("baseline", "optimum"):
        b = res[block]
        for key in ("steer", "beta", "yaw_rate"):
            assert len(b[key]) == len(speeds)
        for key in ("slip_angles", "lateral_forces", "wear"):
            assert len(b[key]) == len(speeds) and len(b[key][0]) == n_axles
        assert isinstance(b["objective"], float)
        h = b["handling"]
        # an understeering vehicle (K > 0, so C1 < 0) has no critical speed: JSON null, never the string 'inf'
        assert h["understeer_gradient"] > 0 and h["critical_speed"] is None
        assert h["characteristic_speed"] == pytest.approx((h["equivalent_wheelbase"] / h["understeer_gradient"]) ** 0.5)
    opt = res["optimum"]
    assert set(opt["solver"]) >= {"name", "status", "iterations", "wall_time"}
    assert opt["solver"]["status"] == "Solve_Succeeded"
    assert "steer[front2]" in opt["design"]
    assert opt["vehicle"]["axles"][1]["steer"] == pytest.approx(opt["design"]["steer[front2]"])
    # fixed_path: every speed drives the study's circle, omega = V / R
    assert res["baseline"]["yaw_rate"] == pytest.approx([v / res["maneuver"]["radius"] for v in speeds])


def test_report_reads_without_json(heavy):
    out, res = heavy
    text = (out / "report.md").read_text()
    for needle in ("## Vehicle", "## Optimum", "## Handling", "understeer_gradient", "step_steer", "fixed_path", "max_axle"):
        assert needle in text
    assert f"{res['optimum']['design']['steer[front2]']:.4f}" in text


def test_bad_study_exits_nonzero_with_lines_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = (ROOT / "studies" / "heavy_passenger_vehicle.yaml").read_text()
    text = re.sub(r"radius: [0-9.]+", "radius: -5", text)
    bad.write_text(re.sub(r"bounds: \[([0-9.]+), ([0-9.]+)\]", r"bounds: [\2, \1]", text))
    out = tmp_path / "out"
    proc = run_cli(bad, "--out", out)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) >= 2 and all(line.startswith("error: ") for line in lines)
    assert "Traceback" not in proc.stderr
    assert "maneuver.radius" in proc.stderr and "inverted" in proc.stderr
    assert not out.exists()


def test_missing_file_is_a_clear_error(tmp_path, capsys):
    from optim.cli import run_main  # the same entry as the process above, in-process

    assert run_main([str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert "no such study file" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_keeps_old_file_when_interrupted(tmp_path, monkeypatch):
    target = tmp_path / "results.json"
    target.write_text('{"old": true}')

    def boom(*_):
        raise KeyboardInterrupt

    monkeypatch.setattr(output.os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        output.write_json(target, {"new": True})
    assert json.loads(target.read_text()) == {"old": True}
    assert not list(tmp_path.glob(".*.tmp"))
