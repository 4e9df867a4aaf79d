"""The Python API (``from optim import load_study, solve, run``): the README's example runs as written,
a study built in code is searched by two worker processes, and the typed results are what
results.json holds.

References: the README's own text (extracted and executed); the files the run wrote; optuna's
storage (the trial counts); the JSON the CLI path writes for the same study. The example's figures are
drawn as placeholders (tests/optim/placeholder_figures.py): what they show is checked in tests/optim/reporting/.
"""
from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest

from optim import RunOptions, StudyError, load_study, run, solve
from optim.runtime._output import _clean
from tests.optim.placeholder_figures import PNG, placeholder_figures

ROOT = Path(__file__).resolve().parents[2]


def readme_example() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Python API"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The README's example, run in a fresh folder that sees the repository's studies."""
    folder = tmp_path_factory.mktemp("readme")
    (folder / "studies").symlink_to(ROOT / "studies")
    here = os.getcwd()
    os.chdir(folder)
    try:
        namespace = {"__name__": "__main__"}  # as when saved and run as a script
        with placeholder_figures():
            exec(compile(readme_example(), "README.md (Python API)", "exec"), namespace)  # noqa: S102 - our README
    finally:
        os.chdir(here)
    return folder, namespace


def test_the_readme_example_runs(example):
    folder, ns = example
    done = ns["done"]
    assert done.out == Path("runs/my_layout") and (folder / done.results_json).is_file()
    assert (folder / done.report).read_text().startswith("#") and "search.png" in done.figures
    assert (folder / done.figures["search.png"]).read_bytes() == PNG  # drawn by the run's figure process
    assert ns["opt"].solver.status == "Solve_Succeeded" and ns["result"].optimum is ns["opt"]


def test_a_study_from_a_dict_is_searched_by_two_workers(example):
    folder, ns = example
    res = json.loads((folder / ns["done"].results_json).read_text())
    search = ns["done"].stages["search"].data  # typed: the same names as results.json's section
    assert search.settings.workers == 2 and search.trial_counts.complete == 12
    assert search.agreement.agree == res["search"]["agreement"]["agree"] and search.best.design == res["search"]["best"]["design"]
    pids = {int(t.worker.split(":")[1]) for t in search.trials}
    # worker processes ran them: forked with the run's problem, or spawned with the Study by pickle (there is no
    # file to load)
    assert os.getpid() not in pids
    assert res["provenance"]["study_file"] is None  # no file behind it


def test_every_problem_of_a_bad_dict_is_listed():
    with pytest.raises(StudyError) as info:
        load_study({"study": "x", "vehicle": {"preset": "heavy_passenger_vehicle"},
                    "maneuver": {"kind": "fixed_path", "radius": -1.0, "speeds_kmh": [30]}, "objective": {"axles": ["nose"]}})
    radius, axle = sorted(info.value.messages)
    assert radius.startswith("<dict>: maneuver.radius: -1 m lies outside")
    assert axle == "<dict>: objective.axles[0]: no axle 'nose' (axles: front1, front2, rear1, rear2)"


def test_not_a_study():
    with pytest.raises(StudyError, match="not int"):
        solve(3)


def test_solve_to_dict_is_what_results_json_holds(tmp_path):
    spec = {"study": "plain", "vehicle": {"preset": "light_commercial_vehicle"},
            "maneuver": {"kind": "step_steer", "steer_deg": 1.0, "speeds_kmh": [20, 60]},
            "design": {"variables": [{"name": "wheelbase_scale", "bounds": [0.9, 1.1]}]},
            "compare": {"kinds": ["step_steer"], "measures": ["total"]}}
    done = run(spec, tmp_path / "out", RunOptions(seed=1, figures=False))  # the numbers, not the PNGs
    written = json.loads(done.results_json.read_text())
    mine = json.loads(json.dumps(_clean(solve(load_study(spec)).to_dict())))
    for sec in (mine, written):
        sec["optimum"]["solver"].pop("wall_time")
    assert {k: written[k] for k in mine} == mine
    assert set(written) - set(mine) == {"provenance", "tyres"}  # the tyres stage runs for every preset
