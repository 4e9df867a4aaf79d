"""The graphs of one study under several objective measures share their outputs' expressions (built once),
and give, bit for bit, what a graph built alone gives: the comparison rows cost one model evaluation per
maneuver kind, not one per measure."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from optim import Caches, pipeline, problem
from optim.objectives import MEASURES

STUDY = {
    "study": "shared_outputs",
    "vehicle": {"preset": "heavy_passenger_vehicle_unequal"},  # exact kinematics and a roll model: the costly graph
    "maneuver": {"kind": "fixed_path", "radius": 200.0, "steer_deg": 1.0, "speeds_kmh": [30, 80]},
    "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
    "objective": {"measure": "max_axle"},
}


def _at(graph, study):
    out = graph(study.vehicle.params(), study.maneuver.value, study.maneuver.abrasion, study.maneuver.distance)
    return {k: np.array(v, float) for k, v in out.items()}


@pytest.mark.parametrize("measure", ["total", "friction_work", "tread_life"])
def test_a_measures_graph_is_the_graph_built_alone(measure):
    study = pipeline.load_study(STUDY)
    alone = _at(problem.Graph.build(study, "fixed_path", measure, caches=Caches()), study)
    owner = Caches()
    first = problem.Graph.build(study, "fixed_path", "max_axle", caches=owner)
    shared = problem.Graph.build(study, "fixed_path", measure, caches=owner)
    assert shared is not first and shared.measure == measure
    got = _at(shared, study)
    assert set(got) == set(alone)
    for key in alone:
        assert np.array_equal(got[key], alone[key], equal_nan=True), key
    # the objective is the measure of the outputs (the measure's own definition, applied to numbers)
    expected = float(MEASURES[measure].value(problem.measured_sums(measure, {k: ca.DM(v) for k, v in got.items()},
                                                                  study.objective)))
    assert got["objective"].item() == pytest.approx(expected, rel=1e-12)
    assert got["objective"].item() != pytest.approx(_at(first, study)["objective"].item(), rel=1e-6)


def test_the_outputs_are_built_once_per_kind():
    study = pipeline.load_study(STUDY)
    owner = Caches()
    for measure in ("total", "max_axle", "friction_work"):
        problem.Graph.build(study, "fixed_path", measure, caches=owner)
    problem.Graph.build(study, "step_steer", "total", caches=owner)
    assert sum(1 for key in owner.graphs.items if key[0] == "outputs") == 2
