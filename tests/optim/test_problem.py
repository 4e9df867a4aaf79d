"""The optimisation problem: IPOPT's optimum against brute force, exact derivatives, design moves."""
import casadi as ca
import numpy as np
import pytest

from models.handling import understeer_gradient
from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.vehicle import equilibrium_residual
from optim.core._design import design_params, vehicle_at
from optim.problem import build_problem
from optim.schema import SolverSpec
from optim.solvers._ipopt import solve
from optim.study import Constraint, Maneuver, Objective, Study, Variable

SPEEDS = tuple(v / 3.6 for v in (20, 40, 60, 80, 100))


def study(vehicle, variables, kind="fixed_path", measure="total", constraints=(), weights=None):
    return Study(
        name="t", description="", vehicle=vehicle,
        maneuver=Maneuver(kind, SPEEDS, np.radians(1.0), 200.0),  # 200 m: within the tyres' friction limit at 100 km/h
        objective=Objective(measure, tuple(range(vehicle.n_axles)), weights or (1.0,) * len(SPEEDS)),
        variables=tuple(variables), constraints=tuple(constraints),
    )


def brute_force(problem, points=20001):
    """Dense scan of the same objective over the one variable's bounds (numeric, per point)."""
    lo, hi = problem.lower[0], problem.upper[0]
    grid = np.linspace(lo, hi, points)
    f = problem.objective_function()
    values = np.array([float(f(g)) for g in grid[::20]])  # coarse pass, per point
    k = int(np.argmin(values))
    fine = np.linspace(grid[max(0, 20 * k - 20)], grid[min(points - 1, 20 * k + 20)], 4001)
    vf = np.array([float(f(g)) for g in fine])
    return fine[np.argmin(vf)], vf.min()


@pytest.mark.parametrize("kind", ["step_steer", "fixed_path"])
@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_ipopt_steering_relation_matches_brute_force(kind, measure):
    bounds = (0.3, 1.0) if kind == "fixed_path" else (0.5, 1.0)
    pr = build_problem(study(heavy_passenger_vehicle(), [Variable("steer", "front2", bounds)], kind, measure))
    res = solve(pr)
    x_bf, f_bf = brute_force(pr)
    assert res.success, res.status
    assert res.fun <= f_bf * (1 + 1e-9)  # never worse than the scan
    assert res.fun == pytest.approx(f_bf, rel=1e-6)
    assert res.x[0] == pytest.approx(x_bf, abs=2e-4)


def test_max_axle_epigraph_equals_the_worst_axle():
    pr = build_problem(study(heavy_passenger_vehicle(), [Variable("steer", "front2", (0.3, 1.0))], measure="max_axle"))
    res = solve(pr)
    wear = np.array(pr.outputs_function().call({"d": res.x})["wear"])  # n_axles x n_speeds
    assert res.fun == pytest.approx(wear.sum(axis=1).max(), rel=1e-12)
    # an interior max-type optimum balances (at least) two axles
    sums = np.sort(wear.sum(axis=1))
    assert sums[-1] == pytest.approx(sums[-2], rel=1e-6)


def test_objective_gradient_matches_finite_differences():
    variables = [Variable("steer", "front2", (0.3, 1.0)), Variable("Ld", None, (1.0, 3.0)), Variable("Lt", None, (1.0, 2.0)),
                 Variable("cornering_stiffness_scale", None, (0.5, 2.0))]
    pr = build_problem(study(heavy_passenger_vehicle(), variables))
    grad = ca.Function("g", [pr.d], [ca.gradient(pr.objective_expr, pr.d)])
    f = pr.objective_function()
    d0 = np.array([0.75, 1.8, 1.3, 1.1])
    g = np.array(grad(d0)).ravel()
    for i in range(len(d0)):
        h = 1e-6 * max(1.0, abs(d0[i]))
        e = np.zeros_like(d0)
        e[i] = h
        fd = (float(f(d0 + e)) - float(f(d0 - e))) / (2 * h)
        assert g[i] == pytest.approx(fd, rel=1e-6)


def test_design_variables_move_axles_as_documented():
    v = heavy_passenger_vehicle()
    x0 = np.array([a.x for a in v.axles])
    variables = [Variable("Ld", None, (1, 3)), Variable("Lt", None, (1, 2))]
    nv = vehicle_at(v, variables, [2.5, 1.8])
    x = np.array([a.x for a in nv.axles])
    assert x[0] == x0[0]  # first axle stays
    assert x[0] - x[1] == pytest.approx(2.5)  # second at x1 - Ld
    assert (x[2] + x[3]) / 2 == pytest.approx((x0[2] + x0[3]) / 2)  # tandem centre stays
    assert x[2] - x[3] == pytest.approx(1.8)
    r_vert, r_pitch = equilibrium_residual(nv.mass, x, [a.load for a in nv.axles])
    assert abs(r_vert) < 1e-12 and abs(r_pitch) < 1e-12
    scaled = vehicle_at(v, [Variable("wheelbase_scale", None, (0.9, 1.1))], [1.1])
    assert [a.x for a in scaled.axles] == pytest.approx(list(1.1 * x0))


def test_two_axle_geometry_loads_follow_statics():
    v = light_commercial_vehicle()
    nv = vehicle_at(v, [Variable("wheelbase_scale", None, (0.9, 1.1))], [1.1])
    a, b = nv.axles[0].x, -nv.axles[1].x
    W = v.mass * 9.81
    # statics at the new positions; the CG keeps its relative place so loads are unchanged
    assert nv.axles[0].load == pytest.approx(W * b / (a + b))
    assert nv.axles[1].load == pytest.approx(W * a / (a + b))


def test_handling_constraint_is_respected_and_reported_active():
    v = heavy_passenger_vehicle()
    K0 = float(understeer_gradient(v.params()))
    free = solve(build_problem(study(v, [Variable("steer", "front2", (0.3, 1.0))], measure="max_axle")))
    K_free = float(understeer_gradient(vehicle_at(v, [Variable("steer", "front2", (0.3, 1.0))], free.x).params()))
    # ask for less change than the free optimum makes
    limit = 0.5 * abs(K_free - K0) / abs(K0)
    c = Constraint("understeer_gradient", max_rel_change=limit)
    pr = build_problem(study(v, [Variable("steer", "front2", (0.3, 1.0))], measure="max_axle", constraints=[c]))
    res = solve(pr)
    K = float(understeer_gradient(vehicle_at(v, pr.variables, res.x).params()))
    assert abs(K - K0) <= limit * abs(K0) * (1 + 1e-6)
    assert res.fun > free.fun  # the constraint costs wear
    assert any(a.constraint == "understeer_gradient" for a in res.active_constraints)


def test_solver_failure_is_a_result_not_an_exception():
    pr = build_problem(study(heavy_passenger_vehicle(), [Variable("steer", "front2", (0.3, 1.0))]))
    res = solve(pr, options=SolverSpec(max_iter=1, tol=1e-14))
    assert not res.success and res.status == "Maximum_Iterations_Exceeded"
    assert res.iterations == 1


def test_symbolic_vehicle_equals_numeric_at_baseline():
    v = heavy_passenger_vehicle()
    variables = [Variable("steer", "front2", (0.3, 1.0)), Variable("Ld", None, (1.0, 3.0))]
    p = design_params(v, variables, [v.axles[1].steer, v.axles[0].x - v.axles[1].x])
    assert np.array(ca.evalf(p.load)).ravel() == pytest.approx([a.load for a in v.axles])
    assert np.array(ca.evalf(p.x)).ravel() == pytest.approx([a.x for a in v.axles])


def test_two_axle_fixed_path_wear_follows_statics_and_ignores_wheelbase():
    """On a fixed path a two-axle vehicle's axle forces follow from statics (F_f = M a_y b / L),
    so W_i = F_i^2 / C_i * F_N,i / F_N0 whatever the wheelbase scale."""
    from optim.core._optimize import objective_spread

    v = light_commercial_vehicle()
    st = study(v, [Variable("wheelbase_scale", None, (0.9, 1.1))])
    pr = build_problem(st)
    a, b = v.axles[0].x, -v.axles[1].x
    L = a + b
    wear = np.array(pr.outputs_function().call({"d": [1.07]})["wear"])
    for k, V in enumerate(SPEEDS):
        ay = V**2 / 200.0
        forces = (v.mass * ay * b / L, v.mass * ay * a / L)
        for i, F in enumerate(forces):
            expect = F**2 / v.axles[i].cornering_stiffness * v.axles[i].load / v.resolved_reference_load
            assert wear[i, k] == pytest.approx(expect, rel=1e-10)
    assert objective_spread(pr) < 1e-12
    assert objective_spread(build_problem(study(v, st.variables, kind="step_steer"))) > 0.1


def test_radius_per_speed_equals_speed_weights():
    """Wear on a fixed path scales with 1/R^2, so radius R_k at speed k equals radius R with weight (R/R_k)^2."""
    v = heavy_passenger_vehicle()
    var = [Variable("steer", "front2", (0.3, 1.0))]
    radii = (40.0, 80.0, 150.0, 250.0, 400.0)
    by_speed = []
    for V, R in zip(SPEEDS, radii):
        st = Study("t", "", v, Maneuver("fixed_path", (V,), None, R), Objective("total", (0, 1, 2, 3), (1.0,)), tuple(var))
        by_speed.append(build_problem(st).objective_function())
    weighted = build_problem(study(v, var, weights=tuple((200.0 / R) ** 2 for R in radii))).objective_function()
    for s2 in (0.4, 0.7, 0.9):
        assert float(weighted(s2)) == pytest.approx(sum(float(f(s2)) for f in by_speed), rel=1e-12)


# ---------------------------------------------------------------- one graph, one feasibility test, every consumer
@pytest.fixture(scope="module")
def layout():
    """Steering relation, Ld and a tandem shift with a tight understeer limit: some designs break it."""
    variables = [Variable("steer", "front2", (0.3, 1.0)), Variable("Ld", None, (1.5, 2.5)), Variable("tandem_shift", None, (-0.4, 0.4))]
    s = study(heavy_passenger_vehicle(), variables, measure="max_axle",
              constraints=[Constraint("understeer_gradient", max_rel_change=0.05)])
    from scipy.stats import qmc

    designs = qmc.scale(qmc.Sobol(3, seed=3).random(64), [0.3, 1.5, -0.4], [1.0, 2.5, 0.4])
    return s, build_problem(s), designs


def hand_objective_and_feasible(s, d):
    """The same study evaluated without the graph: the designed vehicle through the model functions, per speed."""
    from models.single_track import stability_margin
    from models.steady_state import outputs

    v = vehicle_at(s.vehicle, s.variables, d)
    p = v.params()
    setup = v.tyre_setup()
    wear = np.array([np.array(ca.evalf(outputs(p, "fixed_path", s.maneuver.radius, V, setup=setup)["wear"])).ravel() for V in SPEEDS])  # speeds x axles
    f = (wear.T @ np.array(s.objective.speed_weights)).max()
    K, K0 = float(understeer_gradient(p)), float(understeer_gradient(s.vehicle.params()))
    steady = all(float(stability_margin(p, V)) > 0 for V in SPEEDS)
    loads_kept = all(a.load >= 0.05 * b.load for a, b in zip(v.axles, s.vehicle.axles))  # LOAD_FLOOR
    return f, steady and abs(K - K0) <= 0.05 * abs(K0) and loads_kept


@pytest.fixture(scope="module")
def by_hand(layout):
    """Each design's (objective, feasible) without the graph, evaluated once for the tests that compare with it."""
    s, _, designs = layout
    return [hand_objective_and_feasible(s, d) for d in designs]


@pytest.fixture(scope="module")
def sweep_and_pareto(layout):
    """The sweep's model and the pareto search's functions of the layout study, built once."""
    from optim.analyses.pareto._engine import pareto_functions
    from optim.sweep._model import SweepModel

    s, pr, _ = layout
    return SweepModel.from_study(s, backend="casadi"), pareto_functions(pr, "understeer_gradient_change")


def test_every_consumer_evaluates_the_same_objective_as_the_graph(layout, by_hand, sweep_and_pareto):
    from optim.search._evaluate import Evaluator

    s, pr, designs = layout
    f_graph = np.array(pr.objective_function().map(len(designs))(designs.T)).ravel()
    f_hand = np.array([f for f, _ in by_hand])
    np.testing.assert_allclose(f_graph, f_hand, rtol=1e-12)
    evaluator = Evaluator(pr)
    np.testing.assert_allclose([evaluator(d).value for d in designs], f_graph, rtol=1e-14)
    np.testing.assert_allclose(evaluator.map(designs)[0], f_graph, rtol=1e-14)
    sweep, pareto = sweep_and_pareto
    np.testing.assert_allclose(sweep.evaluate(designs, s.maneuver.radius)[:, sweep.layout["objective"][0]], f_graph, rtol=1e-12)
    np.testing.assert_allclose([float(pareto.f(d)[0]) for d in designs], f_graph, rtol=1e-14)


def test_sensitivity_and_bound_read_the_same_graph(layout):
    from optim.analyses.bound._engine import reference_value
    from optim.analyses.sensitivity._engine import build_model, parameters

    s, pr, _ = layout
    model = build_model(s, parameters(s))
    f0 = float(pr.objective_function()(pr.baseline))
    assert model(model.nominal[None, :])[0, 0] == pytest.approx(f0, rel=1e-12)
    assert reference_value(pr.graph, s.vehicle.params(), s.maneuver) == pytest.approx(f0, rel=1e-12)


def test_one_feasibility_test_for_every_consumer(layout, by_hand, sweep_and_pareto):
    from optim.search._evaluate import Evaluator

    s, pr, designs = layout
    sweep, pareto = sweep_and_pareto
    hand = np.array([ok for _, ok in by_hand])
    assert 0 < hand.sum() < len(designs)  # the sample has both kinds
    _, g, margin = (np.array(v) for v in pr.check_function().map(len(designs))(designs.T))
    np.testing.assert_array_equal(pr.feasible(g, margin), hand)
    ev = Evaluator(pr)
    np.testing.assert_array_equal([ev(d).feasible for d in designs], hand)
    np.testing.assert_array_equal(ev.map(designs)[3], hand)
    rows = sweep.rows(0, designs)
    np.testing.assert_array_equal(rows["feasible"][::len(SPEEDS)], hand)
    optuna_feasible = [bool(np.all(pareto.violations(np.array(pareto.f(d)[2]).ravel()) <= 0)) for d in designs]
    np.testing.assert_array_equal(optuna_feasible, hand)


def test_feasibility_tolerance_is_relative_to_the_bound():
    """Just inside FEASIBILITY_TOL of a bound is feasible (as IPOPT leaves a design on it); just outside is not."""
    from optim.problem import FEASIBILITY_TOL, feasible

    lower, upper = np.array([2.0, -np.inf]), np.array([4.0, 0.5])
    margin = np.ones((3, 1))
    inside = np.array([[4.0 * (1 + 0.9 * FEASIBILITY_TOL)], [0.5]])
    outside = np.array([[4.0 * (1 + 1.1 * FEASIBILITY_TOL)], [0.5]])
    assert feasible(inside, margin, lower, upper)[0] and not feasible(outside, margin, lower, upper)[0]
    assert not feasible(np.array([[3.0], [0.5]]), -margin, lower, upper)[0]  # no steady state
