"""``python -m optim.run`` ends with the answer in two lines: the optimum against the original with
the objective's change, then what it rests on and where the report is; a route study leads with
the duty cycle's optimum and its first tyres to replace.

References: the results.json the same run wrote (the numbers of the first line), and a duty-cycle
section written by hand.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from optim.answer import route_lines

VAN = """
study: my_van
vehicle:
  mass: 3500.0
  yaw_inertia: 5500.0
  axles:
    - {name: front, x: 1.5, cornering_stiffness: 160000.0, steer: 1.0}
    - {name: rear, x: -2.0, cornering_stiffness: 190000.0}
maneuver: {kind: fixed_path, radius: 100.0, speeds_kmh: [20, 40, 60]}
design:
  variables: [{name: cg_shift, bounds: [-0.4, 0.4]}]
  constraints: [{metric: understeer_gradient, min: 0.0}]
objective: {measure: max_axle}
"""


ROOT = Path(__file__).resolve().parents[2]


def readme_van() -> tuple[str, list[str]]:
    """The README's "Your own vehicle" study and the answer it shows."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Your own vehicle"):]
    study = re.search(r"```yaml\n(.*?)```", section, re.S).group(1)
    shown = re.search(r"```text\n(.*?)```", section, re.S).group(1).strip().splitlines()
    return study, shown


def test_the_readme_shows_what_its_own_vehicle_study_prints(tmp_path):
    study, shown = readme_van()
    assert len(study.strip().splitlines()) <= 16  # a study of about 15 lines
    (tmp_path / "my_van.yaml").write_text(study)
    proc = subprocess.run([sys.executable, "-m", "optim.run", "my_van.yaml", "--no-figures"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = proc.stdout.strip().splitlines()
    assert got[1] == shown[1] == "report: results/my_van/report.md"
    nums = re.compile(r"[-+]?\d+\.?\d*")
    assert nums.sub("#", got[0]) == nums.sub("#", shown[0]), f"the README's example answer changed: {got[0]}"
    for a, b in zip(map(float, nums.findall(got[0])), map(float, nums.findall(shown[0]))):
        assert a == pytest.approx(b, rel=5e-3, abs=1e-3), f"update the README's example answer to: {got[0]}"


def test_the_run_prints_its_answer_in_two_lines(tmp_path):
    (tmp_path / "my_van.yaml").write_text(VAN)
    proc = subprocess.run([sys.executable, "-m", "optim.run", "my_van.yaml", "--out", "out", "--no-figures"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          env={"PYTHONPATH": str(Path(__file__).resolve().parents[2]), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 2
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    x = res["optimum"]["design"]["cg_shift"]
    b, o = res["baseline"]["objective"], res["optimum"]["objective"]
    assert lines[0].startswith(f"answer: cg_shift = {x:.5g} (original 0): worst-axle wear {b:.6g} -> {o:.6g} N m "
                               f"({100 * (o - b) / b:+.2f} %) under fixed_path, IPOPT Solve_Succeeded")
    assert lines[1] == "report: out/report.md"  # interior optimum: nothing rests on a bound
    assert "\r" not in proc.stderr  # no progress bar's carriage returns in a log


def test_a_route_study_leads_with_the_duty_cycle():
    duty = SimpleNamespace(
        measure="max_axle",
        designs={"baseline": {"steer[front2]": 0.6937}, "duty_optimum": {"steer[front2]": 0.8703},
                 "tread_life_optimum": {"steer[front2]": 0.7635}, "circle_optimum": {"steer[front2]": 1.0}},
        objective={"baseline": 155.61, "duty_optimum": 133.33, "tread_life_optimum": 146.22, "circle_optimum": 247.32},
        duty_cycle_life={"duty_optimum": {"first_worn_axle": "front2", "first_worn_km": 16091.2},
                         "tread_life_optimum": {"first_worn_axle": "rear2", "first_worn_km": 33096.0}})
    first, second = route_lines(duty, "out/report.md")
    assert first == ("answer: over the duty cycle, steer[front2] = 0.8703 (original 0.6937): worst-axle wear "
                     "155.61 -> 133.33 J/m (-14.32 %); first tyres to replace: front2's, after 16,091 km")
    assert second == ("steer[front2] = 0.7635 keeps the first tyres longest (33,096 km); the circle's optimum wears "
                      f"{100 * (247.32 / 133.33 - 1):.2f} % more here; report: out/report.md")
