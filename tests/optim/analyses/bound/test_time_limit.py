"""``bound.timeout_s``: the convex solver's time limit. Reached, the stage reports no bound (an
unconverged iterate bounds nothing) and says it stopped; a generous one changes nothing.

The clock is injected (each reading one second later), so the stage's limit is spent before the
solver starts and the solver stops at its first iteration."""
import json

import pytest

from optim import run
from optim.analyses.bound._engine import TimeLimit, solve_bound
from optim.cli import run_main
from optim.pipeline import load_study
from optim.runtime import _deadline as deadline
from tests.optim.clock import Ticking
from tests.optim.sweep.test_resume import VEHICLE

STUDY = """
study: bound_limit
""" + VEHICLE.replace("{{", "{").replace("}}", "}") + """\
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 40, 60, 80, 100]}
objective: {measure: max_axle}
bound: {steerable: [front1, front2]LIMIT}
"""


def _study(tmp_path, limit=None):
    path = tmp_path / f"s-{limit}.yaml"
    path.write_text(STUDY.replace("LIMIT", f", timeout_s: {limit}" if limit is not None else ""))
    return path


def _results(folder):
    def refuse(name):
        raise AssertionError(f"{name} in results.json")
    return json.loads((folder / "results.json").read_text(), parse_constant=refuse)


def test_the_cone_program_stops_at_a_spent_limit_and_a_generous_one_gives_the_same_bound(tmp_path):
    study = load_study(_study(tmp_path))
    free = solve_bound(study.vehicle, study.maneuver, study.objective)
    assert free.status == "optimal"
    with pytest.raises(TimeLimit):
        solve_bound(study.vehicle, study.maneuver, study.objective, time_limit=0.0)
    assert solve_bound(study.vehicle, study.maneuver, study.objective, time_limit=3600.0) == free


def test_a_run_whose_bound_stops_at_its_limit_says_so_and_gives_no_number(tmp_path, monkeypatch):
    options = {"figures": False, "progress": False}
    monkeypatch.setattr(deadline, "now", Ticking())
    run(_study(tmp_path, 1.0), tmp_path / "out", options)
    res = _results(tmp_path / "out")
    assert res["bound"] == {"measure": "max_axle", "status": "stopped at its time limit", "solver": "CLARABEL",
                            "stopped": {"timeout_s": 1.0, "done": 0, "total": 1, "unit": "convex programs"}}
    report = (tmp_path / "out" / "report.md").read_text()
    assert "**Stopped at its time limit** (`timeout_s: 1`): the solver finished 0 of 1 convex programs" in report
    assert "no bound is reported" in report


def test_a_generous_limit_changes_no_byte_of_the_results_but_timings(tmp_path):
    options = {"figures": False, "progress": False}
    run(_study(tmp_path), tmp_path / "a", options)
    run(_study(tmp_path, 86400), tmp_path / "b", options)
    a, b = _results(tmp_path / "a"), _results(tmp_path / "b")
    assert a["bound"] == b["bound"]
    assert {k: v for k, v in a.items() if k != "provenance"} == {k: v for k, v in b.items() if k != "provenance"}


@pytest.mark.parametrize("value", ["0", "-3", "never"])
def test_a_bad_limit_is_one_line_naming_file_line_and_key(tmp_path, capsys, value):
    path = _study(tmp_path, value)
    line = 1 + next(i for i, t in enumerate(path.read_text().splitlines()) if "timeout_s" in t)
    assert run_main([str(path), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}:{line}: bound.timeout_s: "), lines
    assert not (tmp_path / "out").exists()
