"""The route stage's typed results read back from what results.json holds, written by hand here: the same
fields in the same order, a stopped bound as a stopped bound, and values per design without the designs
a run has not got."""
from __future__ import annotations

import pytest

from optim.routes._sections import DesignObjectives, DesignPoints, DutyBound, DutyBoundStopped, RouteDutyCycle, Verdict
from optim.runtime._deadline import Stopped

STOPPED = {"measure": "max_axle", "status": "stopped at its time limit", "solver": "CLARABEL", "design": "duty_optimum",
           "objective": 157.7, "stopped": {"timeout_s": 0.5, "done": 0, "total": 1, "unit": "convex programs"}}
BOUND = {"measure": "total", "aggregate": "expected", "status": "optimal", "fun": 132.9, "steerable": ["front2", "rear2"],
         "axle_wear": {"full": [1.0, 2.0]}, "equilibrium_residual": 7e-16, "stations": 1590, "solver": "CLARABEL",
         "design": "baseline", "objective": 157.7, "gap_percent": 18.6,
         "basis": {"tyre_model": "linear", "kinematics": "small_angle", "measure": "total", "measure_basis": "index",
                   "applies": True}, "longitudinal_work": False}


def test_a_stopped_bound_reads_back_as_one():
    got = DutyBound.from_dict(STOPPED)
    assert isinstance(got, DutyBoundStopped) and got.stopped == Stopped(0.5, 0, 1, "convex programs")
    assert got.to_dict() == STOPPED and list(got.to_dict()) == list(STOPPED)


def test_a_bound_reads_back_with_its_basis_typed_and_its_order_kept():
    got = DutyBound.from_dict(BOUND)
    assert isinstance(got, DutyBound) and got.basis.applies is True and got.basis.reason is None
    assert got.to_dict() == BOUND and list(got.to_dict()) == list(BOUND)  # no reason, no kinematics: left out
    exact = {**BOUND, "kinematics": "small_angle", "study_kinematics": "exact", "applies": False}
    assert list(DutyBound.from_dict(exact).to_dict()) == list(exact)


def test_values_per_design_leave_out_the_designs_a_run_has_not_got():
    objective = DesignObjectives(baseline=164.1, duty_optimum=157.7)
    assert objective.to_dict() == {"baseline": 164.1, "duty_optimum": 157.7}
    assert list(objective.items()) == [("baseline", 164.1), ("duty_optimum", 157.7)] and objective.names() == ["baseline", "duty_optimum"]
    designs = DesignPoints.from_dict({"baseline": {"steer[front2]": 0.69}, "circle_optimum": {"steer[front2]": 1.0}})
    assert designs.tread_life_optimum is None and designs.circle_optimum == {"steer[front2]": 1.0}


def test_a_verdict_without_the_circle_has_only_the_duty_cycle_s_fields():
    v = Verdict.from_dict({"duty_worst_axle": "rear2", "duty_wear_per_m_baseline": [1.0, 3.0]})
    assert v.circle_worst_axle is None and v.to_dict() == {"duty_worst_axle": "rear2", "duty_wear_per_m_baseline": [1.0, 3.0]}


def test_an_unknown_field_is_refused():
    with pytest.raises(ValueError, match="RouteDutyCycle has no field bogus"):
        RouteDutyCycle.from_dict({"bogus": 1})
