"""``optim.runtime._fingerprint``: one definition of "the same run" for the run folder, the search's journal and the sweep's chunks.

A resume that changes a key its stage declares resumable continues the run (the search keeps its
stored trials, the sweep its chunks); a resume that changes any other key of those blocks is
refused by the run folder, before anything is written. References: the stored trial and chunk
counts the resumed run reports, and a byte snapshot of the output folder around a refused resume.
"""
from __future__ import annotations

import copy
import shutil
from pathlib import Path

import pytest
import yaml

from optim import Caches, StudyError, pipeline, rundir
from optim.runtime._fingerprint import fingerprint, run_fingerprint
from optim.schema import SearchSpec, SweepSpec
from optim.stages import _search as search
from optim.stages import _sweep as sweep
from tests.optim.sweep.test_resume import VEHICLE

STUDY = {
    "study": "resume",
    # the heavy vehicle's numbers without its tyre files: what a resume keeps is tested, not the tyres (no tyres
    # stage in each of the module's ten runs)
    "vehicle": yaml.safe_load(VEHICLE.format())["vehicle"],
    "maneuver": {"kind": "fixed_path", "radius": 200.0, "speeds_kmh": [20, 60, 100]},
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
    "objective": {"measure": "max_axle"},
    "search": {"trials": 4, "sampler": "random", "multistart": 1, "polish": 0},
    "sweep": {"method": "sobol", "points": 16, "chunk_size": 8, "backend": "casadi"},
}
RESUMABLE = {  # block -> key -> a new value a resume may bring
    "search": {"trials": 6, "timeout": 600.0, "multistart": 2, "polish": 1},
    "sweep": {"best": 3, "backend": "auto", "timeout_s": 120.0},
    "solver": {"timeout_s": 600.0},  # a time limit says how long, not what
}
REFUSED = {  # block -> key -> a new value that changes what is computed
    "search": {"sampler": "tpe", "spread": "lhs", "grid_points": 5, "seed": 7},
    "sweep": {"method": "lhs", "points": 32, "levels": None, "seed": 3, "chunk_size": 4, "radii": [150.0],
              "store": "reduced", "precision": "float32", "compression": "none", "design_table": True},
}


def _changed(block, key, value):
    data = copy.deepcopy(STUDY)
    if key == "levels":  # levels belong to a grid
        data[block].update(method="grid", points=None, levels=4)
    else:
        data.setdefault(block, {})[key] = value
    return data


def test_every_key_of_the_resumable_blocks_is_covered():
    assert set(RESUMABLE["search"]) == set(search.RESUMABLE)
    assert set(RESUMABLE["sweep"]) == set(sweep.RESUMABLE)
    assert set(RESUMABLE["search"]) | set(REFUSED["search"]) == set(SearchSpec.model_fields)
    assert set(RESUMABLE["sweep"]) | set(REFUSED["sweep"]) == set(SweepSpec.model_fields)


def test_the_loaded_study_carries_its_stages_resumable_keys():
    study = pipeline.load_study(STUDY)
    assert study.resumable["search"] == search.RESUMABLE and study.resumable["sweep"] == sweep.RESUMABLE


@pytest.mark.parametrize(("block", "key"), [(b, k) for b, keys in RESUMABLE.items() for k in keys])
def test_a_resumable_key_keeps_the_fingerprint(block, key):
    a, b = pipeline.load_study(STUDY), pipeline.load_study(_changed(block, key, RESUMABLE[block][key]))
    assert fingerprint(a) == fingerprint(b)
    assert run_fingerprint(a, None) == run_fingerprint(b, None) == rundir.fingerprint(b, {"seed": None})


@pytest.mark.parametrize(("block", "key"), [(b, k) for b, keys in REFUSED.items() for k in keys])
def test_any_other_key_changes_the_fingerprint(block, key):
    a, b = pipeline.load_study(STUDY), pipeline.load_study(_changed(block, key, REFUSED[block][key]))
    assert fingerprint(a) != fingerprint(b)
    assert run_fingerprint(a, None) != run_fingerprint(b, None)


def test_the_seed_is_in_the_run_fingerprint_only():
    a = pipeline.load_study(STUDY)
    assert run_fingerprint(a, 1) != run_fingerprint(a, None)


def _snapshot(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): p.read_bytes() if p.is_file() else None for p in sorted(folder.rglob("*"))}


# one owner of the study's graphs and solvers for the module's runs: what is tested is what a resume keeps,
# and a shared solver solves as a fresh one does (tests/optim/solvers/test_ipopt_reuse.py)
OWNER = Caches()


@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    out = tmp_path_factory.mktemp("resume") / "out"
    pipeline.run(STUDY, out, figures=False, progress=False, caches=OWNER)
    return out


@pytest.mark.parametrize(("block", "key"), [(b, k) for b, keys in RESUMABLE.items() for k in keys])
def test_a_resume_that_changes_a_resumable_key_continues_the_run(complete, tmp_path, block, key):
    out = tmp_path / "out"
    shutil.copytree(complete, out)
    result = pipeline.run(_changed(block, key, RESUMABLE[block][key]), out, figures=False, progress=False, resume=True,
                          caches=OWNER)
    found = result.results["search"]["resume"]
    assert found["resumed"] and found["stored_trials"] == STUDY["search"]["trials"]  # the stored trials kept
    assert result.results["sweep"]["chunks_resumed"] == 2 and result.results["sweep"]["chunks_computed"] == 0
    assert rundir.state(out)[0] == "complete"


@pytest.mark.parametrize(("block", "key"), [(b, k) for b, keys in REFUSED.items() for k in keys])
def test_a_resume_that_changes_any_other_key_is_refused_before_anything_is_written(complete, tmp_path, block, key):
    out = tmp_path / "out"
    shutil.copytree(complete, out)
    before = _snapshot(out)
    with pytest.raises(StudyError, match="--resume: the run in .* was made from a different study"):
        pipeline.run(_changed(block, key, REFUSED[block][key]), out, figures=False, progress=False, resume=True)
    assert _snapshot(out) == before


def test_the_time_limits_of_the_sensitivity_and_the_bound_are_no_part_of_the_fingerprint():
    base = {**copy.deepcopy(STUDY), "sensitivity": {"one_at_a_time": None}, "bound": {}}
    timed = copy.deepcopy(base)
    timed["sensitivity"]["timeout_s"] = 5.0
    timed["bound"]["timeout_s"] = 5.0
    assert fingerprint(pipeline.load_study(base)) == fingerprint(pipeline.load_study(timed))
