"""Wear against handling (optim.analyses.pareto._engine): the optuna front against brute force.

References: pairwise dominance over all trials; a dense scan of the one
design variable with the understeer gradient typed in by hand
(K = -M C1 / (C0 D1 - C1 D0), Winkler 1998) and the yaw-rate gain
V / (L_eq + K V^2); its non-dominated set. The measure is max_axle: for total
the kinematic baseline relation is already wear-optimal and the front is one point.
"""
import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle
from optim.analyses.pareto._engine import FEASIBILITY_TOL, front_of, is_feasible, search, trials_of
from optim.problem import build_problem
from optim.study import Constraint, Maneuver, Objective, Study, Variable


def hpv_study(measure="max_axle", constraints=(), bounds=(0.3, 1.2)):
    v = heavy_passenger_vehicle()
    return Study(
        name="p", description="", vehicle=v,
        maneuver=Maneuver("fixed_path", (20 / 3.6, 50 / 3.6, 80 / 3.6), None, 100.0),
        objective=Objective(measure, (0, 1, 2, 3), (1.0, 1.0, 1.0)),
        variables=(Variable("steer", "front2", bounds),), constraints=tuple(constraints),
    )


def dominates(a, b):
    return all(x <= y for x, y in zip(a, b)) and any(x < y for x, y in zip(a, b))


def hand_metric(vehicle, s2, handling, speed=None):
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    x = np.array([a.x for a in vehicle.axles])
    s = np.array([a.steer for a in vehicle.axles])
    s[1] = s2
    C0, C1, C2, D0, D1 = C.sum(), C @ x, C @ x**2, C @ s, C @ (x * s)
    K = -vehicle.mass * C1 / (C0 * D1 - C1 * D0)
    if handling == "understeer_gradient_change":
        return K
    L = (C0 * C2 - C1**2) / (C0 * D1 - C1 * D0)
    return speed / (L + K * speed**2)


def scan_front(problem, handling, speed=None, points=4001):
    """Brute force: both objectives on a dense grid; indices of its non-dominated set."""
    veh = problem.study.vehicle
    grid = np.linspace(*problem.variables[0].bounds, points)
    wear = np.array(problem.objective_function().map(points)(grid[None, :])).ravel()
    m0 = hand_metric(veh, veh.axles[1].steer, handling, speed)
    change = np.array([100 * abs(hand_metric(veh, s, handling, speed) - m0) / abs(m0) for s in grid])
    order = np.lexsort((change, wear))  # by wear, then change
    keep, best_change = [], np.inf
    for i in order:
        if change[i] < best_change:
            keep.append(i)
            best_change = change[i]
    return grid, wear, change, np.array(sorted(keep))


@pytest.mark.parametrize("sampler", ["nsga2", "motpe"])
def test_front_is_non_dominated_and_not_worse_than_baseline(sampler):
    study = hpv_study(constraints=[Constraint("understeer_gradient", max_rel_change=0.1)])
    problem = build_problem(study)
    st, _ = search(problem, "understeer_gradient_change", trials=60, sampler=sampler, seed=3,
                   enqueue=[problem.baseline], progress=False)
    done = [t for t in st.trials if t.values is not None and is_feasible(t)]
    front = st.best_trials
    assert front
    for t in front:
        assert is_feasible(t)
        assert not any(dominates(o.values, t.values) for o in done)
    base = float(problem.objective_function()(problem.baseline))
    assert min(t.values[0] for t in front) <= base
    # infeasible trials (understeer gradient beyond 10 %) exist in this range and stay off the front
    assert any(t.values is not None and not is_feasible(t) for t in st.trials)
    assert all(t.values[1] <= 10.0 * (1 + FEASIBILITY_TOL) for t in front)  # within the limit, to the tolerance


@pytest.mark.parametrize("handling,speed", [("understeer_gradient_change", None), ("yaw_rate_gain_change", 60 / 3.6)])
def test_front_agrees_with_brute_force_scan(handling, speed):
    problem = build_problem(hpv_study())
    # as the stage does, the baseline is the first trial (it is the handling objective's minimiser)
    st, funcs = search(problem, handling, speed, trials=150, sampler="nsga2", seed=1, enqueue=[problem.baseline], progress=False)
    grid, wear, change, keep = scan_front(problem, handling, speed)
    h = grid[1] - grid[0]
    lo, hi = grid[keep].min(), grid[keep].max()
    # the handling objective matches the hand formula at the trials
    for t in st.trials[:10]:
        s = t.params["steer[front2]"]
        m0 = hand_metric(problem.study.vehicle, problem.study.vehicle.axles[1].steer, handling, speed)
        assert t.values[1] == pytest.approx(100 * abs(hand_metric(problem.study.vehicle, s, handling, speed) - m0) / abs(m0),
                                            rel=1e-9, abs=1e-12)
    front = st.best_trials
    assert len(front) >= 5
    for t in front:
        s = t.params["steer[front2]"]
        assert lo - h <= s <= hi + h  # inside the scan's Pareto set (an interval of the steer gain)
        # not dominated by any scan point beyond the grid's resolution
        slack = np.array([np.abs(np.gradient(wear, grid)).max() * h, np.abs(np.gradient(change, grid)).max() * h])
        pts = np.column_stack([wear, change])
        assert not np.any(np.all(pts + slack < np.array(t.values), axis=1))
    # and the search spans most of the scan's front
    s_front = [t.params["steer[front2]"] for t in front]
    assert max(s_front) - min(s_front) >= 0.8 * (hi - lo)


def test_non_finite_designs_are_failed_trials_and_the_search_goes_on():
    import casadi as ca

    problem = build_problem(hpv_study())
    d = problem.d
    problem._cache["objective_expr"] = ca.if_else(d[0] > 0.9, ca.DM.nan(), problem.objective_expr)  # a region with no value
    st, _ = search(problem, "understeer_gradient_change", trials=40, sampler="nsga2", seed=2, progress=False)
    failed = [t for t in st.trials if t.state.name == "FAIL"]
    assert failed and all(t.params["steer[front2]"] > 0.9 for t in failed)
    assert all("non-finite" in t.user_attrs["reason"] for t in failed)
    assert len(st.trials) == 40
    assert all(t.params["steer[front2]"] <= 0.9 for t in st.best_trials)


def test_the_front_is_each_non_dominated_feasible_design_once_by_handling_change():
    problem = build_problem(hpv_study(constraints=[Constraint("understeer_gradient", max_rel_change=0.1)]))
    st, _ = search(problem, "understeer_gradient_change", trials=60, sampler="nsga2", seed=3,
                   enqueue=[problem.baseline, problem.baseline], progress=False)  # a repeated design
    labels = [v.label for v in problem.variables]
    front = front_of(st, labels)
    # by pairwise dominance over the feasible trials, written here
    done = [t for t in st.trials if t.values is not None and is_feasible(t)]
    expected = {tuple(t.params[k] for k in labels) for t in done if not any(dominates(o.values, t.values) for o in done)}
    designs = [tuple(t.params[k] for k in labels) for t in front]
    assert len(designs) == len(set(designs)) and set(designs) == expected
    keys = [(t.values[1], t.values[0]) for t in front]
    assert keys == sorted(keys)
    trials = trials_of(st, labels)
    assert [t.number for t in trials] == list(range(60)) and trials[0].design == trials[1].design
    assert [t.feasible for t in trials] == [is_feasible(t) if t.values is not None else None for t in st.trials]


def test_a_design_just_outside_the_problems_tolerance_is_infeasible_to_optuna_too():
    """optuna's constraint values are the problem's relative violations less its one tolerance: a design
    whose understeer gradient breaks its limit by 1e-5 (relative) is infeasible to both."""
    from scipy.optimize import brentq

    from optim.analyses.pareto._engine import pareto_functions
    from optim.problem import FEASIBILITY_TOL as PROBLEM_TOL

    problem = build_problem(hpv_study(constraints=[Constraint("understeer_gradient", max_rel_change=0.1)]))
    funcs = pareto_functions(problem, "understeer_gradient_change")

    def worst(s):
        return float(np.max(problem.violations(np.array(funcs.f(np.array([s]))[2]).ravel())))

    grid = np.linspace(0.3, 1.2, 91)
    inside = [s for s in grid if worst(s) < 0]
    s_edge = brentq(lambda s: worst(s) - 1e-5, inside[-1], grid[np.searchsorted(grid, inside[-1]) + 1], xtol=1e-14)
    _, _, g, margin = (np.array(v).ravel() for v in funcs.f(np.array([s_edge])))
    assert PROBLEM_TOL < worst(s_edge) < 1e-4
    assert not problem.feasible(g, margin)
    assert np.max(funcs.violations(g)) > 0  # optuna: infeasible (a constraint value > 0)
    assert FEASIBILITY_TOL == PROBLEM_TOL
