"""``optim.pipeline``: every block validated at once, stages in dependency order, one run fingerprint.

References: the messages a user would read for hand-made bad studies; the objective function
evaluated separately along the scanned line; the resume refusals of the sweep's chunk store and of
the search's optuna storage, for a change of each block in turn.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from optim import StudyError, pipeline
from optim.core._optimize import optimum_section, solve_local
from optim.problem import build_problem
from optim.results import StageResult
from optim.runtime._fingerprint import fingerprint
from optim.search import _storage as storage
from optim.solvers import OptimizeResult
from optim.stages.registry import Registry
from optim.sweep._store import ChunkStore

BAD = """\
study: bad
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 100.0, speeds_kmh: [20, 60]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [1.0, 0.3]}
    - {name: cornering_stiffness, axle: rear9, bounds: [1.0e5, 3.0e5]}
bound: {steerable: [front1, front2, middle]}
sweep: {method: grid}
"""


def test_every_problem_in_every_block_is_reported_at_once(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(BAD)
    with pytest.raises(StudyError) as info:
        pipeline.load_study(path)
    text = "\n".join(info.value.messages)
    assert f"{path}:6: design.variables[0]: bounds [1.0, 0.3] are inverted" in text  # the schema
    assert f"{path}:7: design.variables[1].axle: no axle 'rear9' (axles: front1, front2, rear1, rear2)" in text  # the vehicle
    assert f"{path}:8: bound.steerable[2]: no axle 'middle'" in text  # a stage block
    assert f"{path}:9: sweep: method grid needs points or levels" in text
    assert len(info.value.messages) == 4


def test_the_figure_process_imports_while_the_study_validates_and_bad_input_ends_it(monkeypatch, tmp_path):
    """The figure process is forked before the study is validated: matplotlib's import then runs on the second core
    while this process validates the study and readies its stages, when that core has nothing else to do. A study
    that fails validation ends it unused, reaped, and the run writes nothing."""
    import multiprocessing

    from optim.reporting import _figures

    seen = []
    real = pipeline._as_study

    def validating(study):
        (renderer,) = _figures._ACTIVE
        seen.extend(renderer.pool._processes.values())
        return real(study)

    monkeypatch.setattr(pipeline, "_as_study", validating)
    path = tmp_path / "bad.yaml"
    path.write_text(BAD)
    with pytest.raises(StudyError):
        pipeline.run(path, tmp_path / "out")
    (proc,) = seen
    assert proc.exitcode is not None and proc not in multiprocessing.active_children()
    assert not (tmp_path / "out").exists() and not _figures._ACTIVE


def test_a_dict_names_dict_and_the_dotted_key():
    with pytest.raises(StudyError) as info:
        pipeline.load_study({"study": "d", "vehicle": {"preset": "heavy_passenger_vehicle"},
                             "maneuver": {"kind": "fixed_path", "radius": -5.0, "speeds_kmh": [20]},
                             "objective": {"axles": ["front1", "nose"]}})
    radius, axle = sorted(info.value.messages)
    assert radius.startswith("<dict>: maneuver.radius: -5 m lies outside")
    assert axle == "<dict>: objective.axles[1]: no axle 'nose' (axles: front1, front2, rear1, rear2)"


def test_the_pipeline_has_no_import_circle():
    """optim.study is loaded without any stage (the circle study -> stages -> study is gone)."""
    import subprocess
    import sys

    code = "import sys, optim.study; print(any(m.startswith('optim.stages') for m in sys.modules))"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "False"


STUDY = {
    "study": "deps",
    "vehicle": {"preset": "heavy_passenger_vehicle"},
    "maneuver": {"kind": "fixed_path", "radius": 100.0, "steer_deg": 1.0, "speeds_kmh": [20, 60]},
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
    "objective": {"measure": "max_axle"},
    "compare": {"kinds": ["fixed_path"], "measures": ["max_axle"]},
}


def fake_stage(key, run, finds_optimum=False, static_figures=False, web_figures=None):
    """A stage of the ``Stage`` protocol with no block that applies to every study and runs ``run(study, core, ctx)``."""
    class Fake:
        block, section, resumable = None, dict, ()

        @staticmethod
        def applies(study):
            return True

        @staticmethod
        def check(study):
            return []

        @staticmethod
        def start(study, out, options, caches):
            return None

    fake = Fake()
    fake.key, fake.run, fake.finds_optimum, fake.static_figures, fake.web_figures = (
        key, run, finds_optimum, static_figures, web_figures or {})
    return fake


def test_an_optimum_found_by_a_stage_is_what_scan_and_compare_follow(tmp_path):
    """A stage that returns an optimum (the search) replaces the core's; scan and compare are computed after it."""
    study = pipeline.load_study(STUDY)
    problem = build_problem(study)
    x = [0.45]  # a design off the optimum, standing for one a search returned
    adopted = optimum_section(problem, OptimizeResult("fake", x, float(problem.objective_function()(x)), "given", True, 0, 0.0),
                              found_by="a stage")

    def run(study, core, ctx):
        assert core.optimum.found_by is None and core.scan is None  # it sees the core's optimum, nothing derived yet
        return StageResult("fake", data={}, optimum=adopted)

    core, stages = pipeline.compute(study, tmp_path, pipeline.run_options(), stages=Registry([fake_stage("fake", run, finds_optimum=True)]))
    assert core.optimum is adopted and list(stages) == ["fake"]
    f = problem.objective_function()
    assert core.scan.objective == pytest.approx([float(f([g])) for g in core.scan.grid], rel=1e-12)
    k = int(np.argmin(np.abs(np.array(core.scan.grid) - 0.45)))
    assert core.scan.grid[k] == pytest.approx(0.45, abs=0.7 / 200)  # the scan passes through the adopted design
    best = solve_local(problem)
    assert core.compare[0].objective == pytest.approx(best.fun, rel=1e-9)  # compare solved again (from it, too)
    assert core.to_dict()["optimum"]["found_by"] == "a stage"


FULL = {
    **STUDY,
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}],
               "constraints": [{"metric": "understeer_gradient", "max_rel_change": 0.25}]},
    "solver": {"max_iter": 500},
    "sensitivity": {"local": True},
    "bound": {},
    "pareto": {"handling": "understeer_gradient_change", "trials": 20},
    "variants": {"claim": "c", "items": [{"name": "v", "modify": [{"name": "Ld", "scale": 1.1}]}]},
    "transient": {"speeds_kmh": [60]},
    "sweep": {"method": "lhs", "points": 16},
    "search": {"trials": 10},
}
CHANGES = {  # block -> one change of it that changes results
    "vehicle": ("vehicle", "yaw_inertia", 2.0e5),
    "maneuver": ("maneuver", "radius", 50.0),
    "design": ("design", "variables", [{"name": "steer", "axle": "front2", "bounds": [0.3, 0.9]}]),
    "constraints": ("design", "constraints", []),
    "objective": ("objective", "measure", "total"),
    "solver": ("solver", "tol", 1e-8),
    "compare": ("compare", "measures", ["total"]),
    "sensitivity": ("sensitivity", "local", False),
    "bound": ("bound", "steerable", ["front1", "front2", "rear1"]),
    "pareto": ("pareto", "sampler", "motpe"),
    "variants": ("variants", "radius", 80.0),
    "transient": ("transient", "duration", 2.0),
    "sweep": ("sweep", "seed", 3),
    "search": ("search", "sampler", "random"),
}


def test_every_block_is_in_the_fingerprint():
    assert set(CHANGES) >= set(k for k in FULL if k not in ("study",)) | {"constraints"}


@pytest.mark.parametrize("what", list(CHANGES))
def test_resume_refuses_a_change_of_each_block(tmp_path, what):
    block, key, value = CHANGES[what]
    changed = copy.deepcopy(FULL)
    changed[block][key] = value
    a, b = pipeline.load_study(FULL), pipeline.load_study(changed)
    assert fingerprint(a) != fingerprint(b)
    # the sweep's chunks
    ChunkStore(tmp_path / "sweep", 16, 8, 2, fingerprint(a)).open(resume=False)
    with pytest.raises(ValueError, match="different sweep"):
        ChunkStore(tmp_path / "sweep", 16, 8, 2, fingerprint(b)).open(resume=True)
    # the search's trials
    import optuna

    journal = str(tmp_path / "optuna.journal")
    st = optuna.create_study(study_name="deps", storage=storage.open_storage(journal))
    st.set_user_attr("fingerprint", fingerprint(a))
    assert storage.prepare(journal, "deps", True, True, fingerprint(a))["resumed"]
    with pytest.raises(StudyError, match="--resume: the stored study"):
        storage.prepare(journal, "deps", True, True, fingerprint(b))


def test_extending_a_run_keeps_the_fingerprint():
    more = copy.deepcopy(FULL)
    more["search"]["trials"] = 50  # more trials, a time limit, a longer table: the same stored work
    more["search"]["timeout"] = 60.0
    more["sweep"]["best"] = 3
    more["description"] = "another description"
    assert fingerprint(pipeline.load_study(more)) == fingerprint(pipeline.load_study(FULL))


def test_the_stages_with_static_figures_are_computed_first_and_results_keep_the_registry_order(tmp_path):
    """After the stages that may find an optimum, those whose figures report.html embeds as images (no interactive
    twin: the page waits for them) run first, then the others, in the registry's order each, so that those figures
    draw while the others compute; the results, and so results.json and the report, keep the registry's order."""
    study = pipeline.load_study(STUDY)
    ran = []

    def ran_here(key):
        def run(study, core, ctx):
            ran.append(key)
            return StageResult(key, data={})
        return run

    stages = Registry([fake_stage(k, ran_here(k), **kw) for k, kw in (("plain", {}), ("web", {"web_figures": {"w.png": None}}),
                                                                      ("later", {}), ("static", {"static_figures": True}))])
    _, results = pipeline.compute(study, tmp_path, pipeline.run_options(), stages=stages)
    assert ran == ["static", "plain", "web", "later"]
    assert list(results) == ["plain", "web", "later", "static"]


def test_results_json_is_written_while_report_html_is_built(tmp_path, monkeypatch):
    """The run writes results.json (checked finite) before it waits for report.html's process, so the page is the
    only thing left at the end; results.json is still published last (optim.rundir), after the page."""
    seen = []
    real = pipeline._Page.text

    def text(page):
        seen.append((page.out / "results.json").is_file())
        return real(page)

    monkeypatch.setattr(pipeline._Page, "text", text)
    out = pipeline.run(STUDY, tmp_path / "out", {"figures": False}).out
    assert seen == [True]
    assert (out / "results.json").is_file() and (out / "report.html").is_file()
