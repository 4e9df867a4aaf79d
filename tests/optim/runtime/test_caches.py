"""``optim.runtime._caches.Caches``: the owner of a run's graphs, problems and solvers, keyed by content.

A run's core and stages build on one owner; runs given the same owner share what their studies share
(one nlpsol for two studies of one structure), two owners share nothing, and no module keeps a cache
of its own: a run changes no module-level dict, list or set of the engine.
"""
from __future__ import annotations

import copy
import sys

import pytest

from optim import pipeline
from optim.problem import problem_of
from optim.runtime._caches import Caches, Store
from optim.solvers import _ipopt as ipopt
from tests.optim.test_problem_cache import STUDY


def study_with(**maneuver):
    spec = copy.deepcopy(STUDY)
    spec["maneuver"].update(maneuver)
    return spec


def solvers_of(problem) -> set:
    """The nlpsols a problem solved on (its own references to its owner's)."""
    return {id(entry.solver) for entry in problem.__dict__.get("_solvers", {}).values()}


def test_a_store_builds_once_per_key_and_empties_at_its_limit():
    built = []
    store = Store(limit=2)
    assert store.get(("a",), lambda: built.append("a") or "A") == "A"
    assert store.get(("a",), lambda: built.append("again") or "B") == "A"  # stored: not built again
    store.get(("b",), lambda: "B")
    store.get(("c",), lambda: "C")  # past the limit: emptied, then stored
    assert built == ["a"] and list(store.items) == [("c",)]
    assert store.get(([1],), lambda: "unhashable") == "unhashable" and len(store) == 1  # built, not stored


def test_two_studies_of_one_structure_share_one_nlpsol_through_their_owner(tmp_path):
    owner = Caches()
    a = pipeline.run(STUDY, tmp_path / "a", figures=False, progress=False, caches=owner)
    solvers, graphs = len(owner.solvers), len(owner.graphs)  # the core's, and the tyres stage's other tyre model's
    b = pipeline.run(study_with(radius=150.0), tmp_path / "b", figures=False, progress=False, caches=owner)
    assert a.core.optimum.design != b.core.optimum.design  # the numbers differ ...
    pa, pb = (problem_of(pipeline.load_study(s), caches=owner) for s in (STUDY, study_with(radius=150.0)))
    assert pa is not pb and pa.study.maneuver.value == 200.0 and pb.study.maneuver.value == 150.0
    assert len(solvers_of(pa)) == 1 and solvers_of(pa) == solvers_of(pb)  # ... one nlpsol solved both
    assert (len(owner.solvers), len(owner.graphs)) == (solvers, graphs)  # the second run built none of its own


def test_two_owners_share_nothing():
    study = pipeline.load_study(STUDY)
    first, second = Caches(), Caches()
    pa, pb = problem_of(study, caches=first), problem_of(study, caches=second)
    assert pa is problem_of(study, caches=first) and pa is not pb
    for problem in (pa, pb):
        assert ipopt.solve(problem, None, study.solver).success
    assert len(first.solvers) == len(second.solvers) == 1 and solvers_of(pa).isdisjoint(solvers_of(pb))
    assert pa.graph is not pb.graph
    assert problem_of(study) is not problem_of(study)  # without an owner: a problem of its own each time
    first.clear()
    assert not (first.graphs or first.problems or first.solvers) and len(second.solvers) == 1


def engine_state() -> dict:
    """Every module-level dict, list and set of the engine's loaded modules: (module, name) -> its size and keys."""
    out = {}
    for name, module in list(sys.modules.items()):
        if module is None or name.split(".")[0] not in ("optim", "models"):
            continue
        for key, value in vars(module).items():
            if key.startswith("__") or type(value) not in (dict, list, set):
                continue
            out[(name, key)] = (len(value), sorted(map(repr, value)) if isinstance(value, (dict, set)) else None)
    return out


@pytest.mark.parametrize("caches", [None, "own"])
def test_a_run_changes_no_module_level_container(tmp_path, caches):
    pipeline.run(STUDY, tmp_path / "warm", figures=False, progress=False)  # every module the run needs imported
    before = engine_state()
    other = study_with(radius=120.0, speeds_kmh=[30, 50, 70])  # another content and structure
    pipeline.run(other, tmp_path / "run", figures=False, progress=False, caches=Caches() if caches else None)
    after = engine_state()
    changed = sorted(".".join(k) for k in set(before) | set(after) if before.get(k) != after.get(k))
    assert changed == []
