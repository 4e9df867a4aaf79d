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

from optim.reporting._answer import route_lines, verdict_lines
from optim.routes._sections import DesignLives, DesignObjectives, DesignPoints, DutyLife

ROOT = Path(__file__).resolve().parents[3]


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
    res = json.loads((tmp_path / "results" / "my_van" / "results.json").read_text())  # the line says what the run found
    x = res["optimum"]["design"]["cg_shift"]
    b, o = res["baseline"]["objective"], res["optimum"]["objective"]
    assert got[0] == (f"answer: cg_shift = {x:.5g} (original 0): worst-axle wear {b:.6g} -> {o:.6g} N m "
                      f"({100 * (o - b) / b:+.2f} %) under fixed_path, IPOPT Solve_Succeeded")
    assert "\r" not in proc.stderr  # no progress bar's carriage returns in a log


def _life(axle: str, km: float) -> DutyLife:
    """A duty-cycle life whose first tyres to replace are ``axle``'s after ``km``."""
    return DutyLife([1000.0], [km], axle, km, [axle], [[0.5 * km, 2.0 * km]])


def test_a_route_study_leads_with_the_duty_cycle():
    duty = SimpleNamespace(
        measure="max_axle",
        designs=DesignPoints(baseline={"steer[front2]": 0.6937}, duty_optimum={"steer[front2]": 0.8703},
                             tread_life_optimum={"steer[front2]": 0.7635}, circle_optimum={"steer[front2]": 1.0}),
        objective=DesignObjectives(baseline=155.61, duty_optimum=133.33, tread_life_optimum=146.22, circle_optimum=247.32),
        duty_cycle_life=DesignLives(duty_optimum=_life("front2", 16091.2), tread_life_optimum=_life("rear2", 33096.0)))
    first, second = route_lines(duty, "out/report.md")
    assert first == ("answer: over the duty cycle, steer[front2] = 0.8703 (original 0.6937): worst-axle wear "
                     "155.61 -> 133.33 J/m (-14.32 %); first tyres to replace: front2's, after 16,091 km")
    assert second == ("steer[front2] = 0.7635 keeps the first tyres longest (33,096 km); the circle's optimum wears "
                      f"{100 * (247.32 / 133.33 - 1):.2f} % more here; report: out/report.md")


def test_a_study_that_judges_a_finding_answers_with_its_verdict():
    section = SimpleNamespace(finding="Fig. 6", verdict="holds only under the fixed-input comparison",
                              claim="A smaller steering relation\nreduces the wear of axles 2-4.\n")
    assert verdict_lines(section, "out/report.md") == [
        "answer: Fig. 6: holds only under the fixed-input comparison",
        "claim: A smaller steering relation reduces the wear of axles 2-4.; report: out/report.md"]
    assert verdict_lines(SimpleNamespace(verdict="", claim=None), "r") is None


def test_the_answer_names_a_physical_measure_and_its_unit():
    """Under tread_life the worst axle is the largest friction work per kg of one tyre's tread (by hand here),
    not the largest Eq. 11 index; a duty cycle's objective is given in the measure's unit."""
    from optim.reporting._answer import core_lines

    work, tyres, tread = [300.0, 280.0, 500.0], [2.0, 2.0, 4.0], [14.0, 10.0, 14.0]
    per_kg = [w / (n * m) for w, n, m in zip(work, tyres, tread)]  # 10.71, 14.0, 8.93: the second axle's
    core = SimpleNamespace(
        objective_spec=SimpleNamespace(measure="tread_life", tyres=tyres, tread_mass=tread),
        baseline=SimpleNamespace(objective=max(per_kg), axle_wear=[900.0, 100.0, 400.0],
                                 extra={"axle_friction_work": work}),
        optimum=None, vehicle=SimpleNamespace(axle_names=["front", "mid", "rear"]),
        maneuver=SimpleNamespace(kind="fixed_path"))
    assert core_lines(core, "r")[0] == ("answer: worst friction work per kg of tread 14 J/(m kg) under fixed_path; "
                                        "the worst axle is mid (14 J/(m kg))")
    duty = SimpleNamespace(measure="max_tyre_friction_work", designs=DesignPoints(baseline={"s": 0.7}, duty_optimum={"s": 0.8}),
                           objective=DesignObjectives(baseline=120.0, duty_optimum=100.0),
                           duty_cycle_life=DesignLives(duty_optimum=_life("mid", 5000.0)))
    assert "worst friction work per tyre 120 -> 100 J/m (-16.67 %)" in route_lines(duty, "r")[0]
