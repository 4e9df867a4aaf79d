"""``optim.problem.problem_of``: one problem per study content, kind and measure in its owner
(``optim.runtime._caches.Caches``), never per object identity."""
from __future__ import annotations

import copy

from optim import Caches, pipeline
from optim.problem import problem_of, study_key

STUDY = {
    "study": "cache",
    "vehicle": {"preset": "heavy_passenger_vehicle"},
    "maneuver": {"kind": "fixed_path", "radius": 200.0, "steer_deg": 1.0, "speeds_kmh": [20, 60]},
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
    "objective": {"measure": "max_axle"},
}


def test_two_loads_of_one_study_share_its_problem():
    a, b = pipeline.load_study(STUDY), pipeline.load_study(copy.deepcopy(STUDY))
    assert a is not b and study_key(a) == study_key(b)
    owner = Caches()
    assert problem_of(a, caches=owner) is problem_of(b, caches=owner)
    assert problem_of(a, "fixed_path", "max_axle", owner) is problem_of(a, caches=owner)  # its own kind and measure, named
    assert problem_of(a, "step_steer", caches=owner) is not problem_of(a, caches=owner)


def test_a_changed_study_gets_its_own_problem():
    a = pipeline.load_study(STUDY)
    changed = copy.deepcopy(STUDY)
    changed["maneuver"]["radius"] = 150.0
    b = pipeline.load_study(changed)
    assert study_key(a) != study_key(b)
    owner = Caches()
    pa, pb = problem_of(a, caches=owner), problem_of(b, caches=owner)
    assert pa is not pb and pa.study.maneuver.value == 200.0 and pb.study.maneuver.value == 150.0
