"""The core's optimum (``optim.core._optimize``): what lies past the bounds it sits on, against a scan."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from optim.core._optimize import beyond_bounds, solve_local
from optim.pipeline import load_study
from optim.problem import build_problem

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def study():
    return load_study(ROOT / "studies" / "heavy_passenger_vehicle.yaml")  # its optimum sits on the bound s2 = 1


def scan(problem, lo, hi, points=281, refine=201):
    """The objective over [lo, hi] of the one variable, feasible designs only (numbers, per point): a scan every
    (hi - lo) / 280, then ``refine`` points over the best point's two steps (a step of 5e-5 here, finer than one
    scan of 4001 points, with an eighth of the evaluations)."""

    def best(grid):
        ok = [problem.check([g]) for g in grid]
        values = np.array([f if feasible else np.inf for f, _, _, feasible in ok])
        k = int(np.argmin(values))
        return k, grid[k], values[k]

    grid = np.linspace(lo, hi, points)
    k, _, _ = best(grid)
    _, x, f = best(np.linspace(grid[max(k - 1, 0)], grid[min(k + 1, points - 1)], refine))
    return x, f


def test_past_the_bound_it_finds_the_scan_optimum_of_the_wider_range(study):
    problem = build_problem(study)
    result = solve_local(problem)
    assert [a.side for a in result.active_bounds] == ["upper"]  # the premise: on the bound
    past = beyond_bounds(problem, result)
    assert past.bounds == {"steer[front2]": [0.3, 1.7]}  # moved out by the range, 1.0 + 0.7
    wide = build_problem(replace(study, variables=(replace(study.variables[0], bounds=(0.3, 1.7)),)))
    x, f = scan(wide, 0.3, 1.7)
    assert past.design["steer[front2]"] == pytest.approx(x, abs=1e-3)
    assert past.objective == pytest.approx(f, rel=1e-4) and past.objective <= f * (1 + 1e-9)  # a kink: two axles balance
    assert past.objective < result.fun and past.on_bound == []
    f0 = problem.objective_at(problem.baseline)
    assert past.objective_change_percent == pytest.approx(100 * (past.objective / f0 - 1), rel=1e-12)


def test_nothing_is_reported_for_an_interior_optimum(study):
    wide = replace(study, variables=(replace(study.variables[0], bounds=(0.3, 1.7)),))
    problem = build_problem(wide)
    result = solve_local(problem)
    assert result.success and not result.active_bounds
    assert beyond_bounds(problem, result) is None


def test_a_positive_quantity_keeps_its_sign_past_a_lower_bound(study):
    """Lt's lower bound moves down by its range, but to no less than half of itself."""
    layout = load_study(ROOT / "studies" / "heavy_passenger_vehicle_layout.yaml")
    problem = build_problem(layout)
    result = solve_local(problem)
    lt = next(a for a in result.active_bounds if a.variable == "Lt")
    past = beyond_bounds(problem, result)
    assert past.bounds["Lt"][0] == pytest.approx(max(lt.bound - np.ptp(next(v.bounds for v in layout.variables if v.label == "Lt")),
                                                     0.5 * lt.bound))
    assert past.bounds["Lt"][0] > 0
