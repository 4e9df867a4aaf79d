"""``optim.sweep._worker.WorkerState``: a sweep process's one state, its kernels keyed by content.

Two sweeps of different models computed one after the other in one process each get their own kernels,
and the second's reduction is the one a fresh state computes; a sweep of equal content builds nothing again.
"""
from __future__ import annotations

import numpy as np
import pytest

from optim.pipeline import load_study
from optim.sweep import _reduce as reduce
from optim.sweep import _worker as worker
from optim.sweep._compiled import compiler
from optim.sweep._fused import FusedReducer

STUDY = """
study: worker_state
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [30, 80]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.5]}
objective: {measure: max_axle}
sweep: {method: sobol, store: reduced, points: 300, seed: 5, chunk_size: 100, best: 4, radii: RADII}
"""


def study_of(tmp_path, name, radii):
    path = tmp_path / f"{name}.yaml"
    path.write_text(STUDY.replace("RADII", str(radii)))
    return load_study(path)


def reduced(study, folder):
    return reduce.run_reduced(study, study.block("sweep"), folder, workers=0, progress=False)[1]


def same(a, b):
    assert a.counts == b.counts
    np.testing.assert_array_equal(a.best_index, b.best_index)
    np.testing.assert_array_equal(a.best_objective, b.best_objective)
    for x, y in zip(a.heat, b.heat):
        np.testing.assert_array_equal(x, y)


@pytest.fixture
def builds(monkeypatch):
    """Every fused reducer built (the compiled route's kernel), counted."""
    made = []

    def counted(*args, **kw):
        made.append(args)
        return FusedReducer(*args, **kw)

    monkeypatch.setattr(reduce, "FusedReducer", counted)
    return made


def test_two_sweeps_of_different_models_keep_their_own_kernels(tmp_path, builds):
    first, second = study_of(tmp_path, "a", [120.0, 200.0]), study_of(tmp_path, "b", [80.0, 300.0])
    state = worker.start()
    reduced(first, tmp_path / "a")
    got = reduced(second, tmp_path / "b")
    if compiler():  # the compiled route (backend auto)
        # one kernel each over its three chunks (once per process, not per chunk); the second did not take the first's
        assert len(builds) == 2 and len(state.fused) == 2
    worker.start()  # a fresh state: what a fresh process computes
    same(got, reduced(second, tmp_path / "b-fresh"))
    assert got.counts["designs"] == 300


def test_a_sweep_of_equal_content_builds_nothing_again(tmp_path, builds):
    study = study_of(tmp_path, "a", [120.0, 200.0])
    state = worker.start()
    before = reduced(study, tmp_path / "a")
    sizes = {name: len(getattr(state, name)) for name in ("models", "writers", "fused", "passes", "engines")}
    made = len(builds)
    again = reduced(study_of(tmp_path, "copy", [120.0, 200.0]), tmp_path / "copy")  # another file, the same content
    assert len(builds) == made and {name: len(getattr(state, name)) for name in sizes} == sizes
    same(before, again)


def test_a_process_without_an_initializer_makes_its_state_on_first_use():
    worker._STATE = None
    made = worker.state()
    assert isinstance(made, worker.WorkerState) and worker.state() is made
    assert worker.start() is not made
