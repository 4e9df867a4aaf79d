"""The search's comparison: which IPOPT run is the reported optimum, and which results agree with it.

Truth: hand-made runs, trials and grids whose relative differences and grid steps are worked out by
hand in each test.
"""
from __future__ import annotations

import math

import pytest

from optim.search._compare import AGREE, BASELINE_RUN, CoreRun, compare, reported
from optim.search._sections import DenseGrid, DenseSample, IpoptRun, SampledBest, Trial

LABELS = ["s"]


def ipopt(x: float, fun: float, success: bool = True, feasible: bool = True, trial: int | None = None) -> IpoptRun:
    return IpoptRun(name="ipopt", x=[x], fun=fun, status="Solve_Succeeded" if success else "Maximum_Iterations_Exceeded",
                    success=success, iterations=5, wall_time=0.01, message="", x0=[0.5], active_bounds=[],
                    active_constraints=[], evaluations={}, feasible=feasible, max_violation=0.0, trial=trial)


def trial(number: int, s: float, value: float) -> Trial:
    return Trial(number, "COMPLETE", {"s": s}, value, True, 0.0, None, None, None, None)


def grid(best_s: float, best_f: float, step: float = 0.01) -> DenseGrid:
    return DenseGrid(["s"], ["-"], 101, [[0.0, 1.0]], [step], [best_f], [True], 1, SampledBest({"s": best_s}, best_f))


CORE = CoreRun([0.40], 100.0, "Solve_Succeeded", True, True)


def test_the_cores_optimum_is_reported_when_nothing_beats_it_beyond_the_tolerance():
    # 100 * (1 - 0.5e-6) is better than the core's by half the tolerance: the core's is kept
    name, best = reported([(BASELINE_RUN, CORE), ("IPOPT multistart 1", ipopt(0.41, 100.0 * (1 - 0.5 * AGREE)))])
    assert name == BASELINE_RUN and best is CORE


def test_a_run_better_beyond_the_tolerance_is_reported_and_the_core_disagrees():
    best, rows, agreement = compare(LABELS, CORE, [ipopt(0.30, 99.0), ipopt(0.40, 100.0)], [], None, None)
    assert (best.source, best.design, best.objective) == ("IPOPT multistart 1", {"s": 0.30}, 99.0)
    core_row, ms_row = rows
    assert core_row.relative_difference == pytest.approx(1 / 99) and not core_row.agrees
    assert ms_row.source == "IPOPT multistart (best of 2)" and ms_row.agrees
    assert ms_row.note == "1 of 2 runs reach the optimum"  # 100 is 1/99 from 99
    assert not agreement.agree and not agreement.core_is_best
    assert agreement.issues == [f"{BASELINE_RUN} differs from the reported optimum by +0.0101 relative (Solve_Succeeded)"]


def test_infeasible_and_unconverged_runs_are_not_reported_however_low():
    best, rows, agreement = compare(LABELS, CORE, [ipopt(0.1, 50.0, feasible=False), ipopt(0.2, 60.0, success=False)], [],
                                    None, None)
    assert best.source == BASELINE_RUN and agreement.core_is_best
    ms_row = rows[1]
    # neither run is usable: the row shows the lower one, which disagrees (-50 % and infeasible)
    assert ms_row.objective == 50.0 and ms_row.status == "Solve_Succeeded, infeasible" and not ms_row.agrees
    assert ms_row.note == "0 of 2 runs reach the optimum"


def test_without_any_feasible_run_the_lowest_finite_one_is_reported():
    core = CoreRun([0.4], math.nan, "Infeasible_Problem_Detected", False, False)
    name, best = reported([(BASELINE_RUN, core), ("IPOPT multistart 1", ipopt(0.3, 80.0, feasible=False)),
                           ("IPOPT multistart 2", ipopt(0.2, 70.0, success=False))])
    assert name == "IPOPT multistart 2" and best.fun == 70.0


def test_polish_rows_name_the_trial_they_started_from():
    best, rows, _ = compare(LABELS, CORE, [], [ipopt(0.40, 100.0, trial=7), ipopt(0.45, 101.0, trial=3)], None, None)
    assert [r.source for r in rows] == [BASELINE_RUN, "IPOPT polish (best of 2), from trial 7"]
    assert best.source == BASELINE_RUN  # the polish of trial 7 ties with it


def test_a_sampled_point_disagrees_only_when_better_than_the_optimum():
    _, rows, agreement = compare(LABELS, CORE, [], [], trial(4, 0.5, 100.5), None)
    assert rows[1].source == "optuna best trial 4" and rows[1].agrees and rows[1].relative_difference == pytest.approx(0.005)
    assert agreement.agree
    _, rows, agreement = compare(LABELS, CORE, [], [], trial(4, 0.5, 99.9), None)
    assert not rows[1].agrees and not agreement.agree
    assert agreement.issues == ["optuna best trial 4 is better than the reported optimum by 0.001 relative: IPOPT missed a better design"]


def test_the_grids_best_point_must_lie_within_one_grid_step():
    _, rows, agreement = compare(LABELS, CORE, [], [], None, grid(0.405, 100.01))  # half a step away
    assert rows[1].note == "0.5 grid steps from the optimum" and rows[1].agrees and agreement.agree
    _, rows, agreement = compare(LABELS, CORE, [], [], None, grid(0.43, 100.01))  # three steps away, not better
    assert rows[1].note == "3 grid steps from the optimum (NOT within one step)" and not rows[1].agrees
    assert agreement.issues == ["the grid's best point lies 3 grid steps from the reported optimum's design"]


def test_a_dense_sample_is_a_sampled_candidate():
    sample = DenseSample(["s"], 1024, 10, SampledBest({"s": 0.41}, 100.2))
    _, rows, agreement = compare(LABELS, CORE, [], [], None, None, sample)
    assert rows[1].source == "dense Sobol sample best (1024 points)" and rows[1].kind == "sampled" and agreement.agree
    _, rows, _ = compare(LABELS, CORE, [], [], None, None, DenseSample(["s"], 1024, 0, None))
    assert len(rows) == 1  # no feasible point: no row
