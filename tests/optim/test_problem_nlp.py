"""The NLP that IPOPT solves (``optim.problem``): rows that other rows imply are dropped, and a
saturating-tyre NLP is built without the unrolled Newton graph, yet both solve the same problem.

Independent routes: the full constraint set evaluated at every speed and an nlpsol of it built
here; the unrolled-Newton graph (``Problem.objective_function``, ``Problem.outputs``) for the
saturating tyre's starts and objective.
"""
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from models.axles import on_tyre_model
from models.presets import heavy_passenger_vehicle_unequal, truck_8x4_laden
from optim.problem import build_problem, implied_rows
from optim.solvers import _ipopt as ipopt
from optim.study import Maneuver, Objective, Study, Variable

SPEEDS = tuple(v / 3.6 for v in (60, 20, 80, 40, 70, 30))  # unsorted on purpose: the ends are 20 and 80 km/h
MU_FRONT2 = 0.525  # makes front2's friction limit bind at the wear optimum (0.98 of mu F_N at 80 km/h)


def vehicle(mu_front2=None):
    veh = heavy_passenger_vehicle_unequal()  # linear tyres with mu, CG height 1.3 m: friction and wheel-lift rows
    if mu_front2 is None:
        return veh
    return replace(veh, axles=tuple(replace(a, mu=mu_front2) if a.name == "front2" else a for a in veh.axles))


def study(veh, variables, radius=100.0, speeds=SPEEDS, kind="fixed_path"):
    return Study(name="t", description="", vehicle=veh, maneuver=Maneuver(kind, speeds, np.radians(1.0), radius),
                 objective=Objective("total", tuple(range(veh.n_axles)), (1.0,) * len(speeds)),
                 variables=tuple(variables), constraints=())


def rows(problem, g, label):
    """The full constraint ``label``'s values at every speed (n_speeds x rows per speed)."""
    values = np.array([gi for name, gi in zip(problem.g_labels, g) if name.split("[")[0] == label])
    return values.reshape(len(problem.maneuver.speeds), -1)


def design():
    """Steer gain, a stiffness and a geometric variable (it moves the axle loads)."""
    veh = vehicle()
    c0, ld0 = veh.axles[2].cornering_stiffness, veh.axles[0].x - veh.axles[1].x
    return [Variable("steer", "front2", (-1.0, 1.0)), Variable("cornering_stiffness", "rear1", (0.6 * c0, 1.6 * c0)),
            Variable("Ld", None, (0.8 * ld0, 1.2 * ld0))]


DESIGN = design()


def test_friction_and_wheel_lift_are_decided_at_the_end_speeds_on_random_designs():
    pr = build_problem(study(vehicle(), DESIGN, speeds=tuple(np.linspace(1.0, 24.0, 17)[np.random.default_rng(3).permutation(17)])))
    ends = [int(np.argmin(pr.maneuver.speeds)), int(np.argmax(pr.maneuver.speeds))]
    designs = np.random.default_rng(0).uniform(pr.lower, pr.upper, (200, 3))
    for d in designs:
        _, g, _, _ = pr.check(d)
        use, lift = rows(pr, g, "friction"), rows(pr, g, "wheel_lift")
        assert np.allclose(use.max(axis=0), use[ends].max(axis=0), rtol=1e-12, atol=0)  # convex in a_y
        assert lift.min() == pytest.approx(lift[ends].min(), rel=1e-12)  # concave in a_y
        assert np.ptp(lift) > 0 and np.ptp(use) > 0  # the rows do differ: the test can fail


def test_the_nlp_keeps_only_the_end_speed_rows_and_says_which():
    pr = build_problem(study(vehicle(), DESIGN[:1]))
    full = {c.label: c for c in pr.constraints}
    nlp = {c.label: c for c in pr.nlp_constraints}
    assert full["friction"].expr.numel() == 4 * len(SPEEDS) and nlp["friction"].elements == (4, 5, 6, 7, 8, 9, 10, 11)
    assert nlp["wheel_lift"].elements == (1, 2)
    d = ca.DM([0.4])
    for label in ("friction", "wheel_lift"):
        f_full = ca.Function("f", [pr.d], [full[label].expr])(d)
        f_nlp = ca.Function("f", [pr.d], [nlp[label].expr])(d)
        assert np.array_equal(np.array(f_full)[list(nlp[label].elements)], np.array(f_nlp))
    # elsewhere nothing is dropped: a step steer's lateral acceleration depends on the design
    steer = build_problem(study(vehicle(), DESIGN[:1], kind="step_steer"))
    assert all(c.elements is None for c in implied_rows(steer.constraints, steer.maneuver))


def full_nlp_optimum(problem, x0):
    """IPOPT on every row of the problem's constraints (numbers written in), built here."""
    cons = problem.constraints
    f0 = float(problem.objective_function()(problem.x0))
    solver = ca.nlpsol("full", "ipopt", {"x": problem.d, "f": problem.objective_expr / f0, "g": ca.vertcat(*[c.expr for c in cons])},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
                        "ipopt.constr_viol_tol": 1e-9})
    lbg = np.concatenate([np.full(c.expr.numel(), c.lower) for c in cons])
    ubg = np.concatenate([np.full(c.expr.numel(), c.upper) for c in cons])
    sol = solver(x0=x0, lbx=problem.lower, ubx=problem.upper, lbg=lbg, ubg=ubg)
    assert solver.stats()["success"]
    return np.array(sol["x"]).ravel(), np.array(sol["g"]).ravel(), ubg


@pytest.mark.parametrize("mu", [None, MU_FRONT2])
def test_the_reduced_nlp_has_the_full_one_optimum(mu):
    pr = build_problem(study(vehicle(mu), DESIGN[:1]))
    res = ipopt.solve(pr)
    x_full, g_full, ubg = full_nlp_optimum(pr, pr.x0)
    assert res.success
    assert res.x[0] == pytest.approx(x_full[0], abs=1e-7)
    active = [a for a in res.active_constraints if a.constraint == "friction"]
    friction_rows = [i for i, name in enumerate(pr.g_labels) if name.startswith("friction")]
    if mu is None:
        assert not active and g_full[friction_rows].max() < 0.97
    else:  # friction binds, on front2 at the top speed, and is reported at its row in the full constraint
        top = int(np.argmax(SPEEDS))
        assert [a.element for a in active] == [top * 4 + 1]
        assert g_full[friction_rows[top * 4 + 1]] == pytest.approx(0.98, abs=1e-8)


def saturating_study():
    veh = on_tyre_model(truck_8x4_laden(), "magic_formula")
    return study(veh, [Variable("steer", "front2", (0.3, 1.0))], radius=200.0)


def test_a_saturating_optimum_never_builds_the_unrolled_graph():
    pr = build_problem(saturating_study())
    res = ipopt.solve(pr)
    assert res.success
    assert "graph" not in pr._cache and "design" not in pr._cache  # the NLP, its start and objective only
    # and it is the optimum of the unrolled-Newton objective: a scan of it
    f = pr.objective_function()
    grid = np.linspace(max(0.3, res.x[0] - 0.01), min(1.0, res.x[0] + 0.01), 2001)
    values = np.array(f.map(grid.size)(grid[None, :])).ravel()
    assert res.x[0] == pytest.approx(grid[np.argmin(values)], abs=2e-5)
    assert res.fun == pytest.approx(float(f(res.x)), rel=1e-12)


def test_saturating_starts_and_objective_equal_the_unrolled_graph():
    pr = build_problem(saturating_study())
    out = pr.outputs_function()
    for d in np.linspace(0.3, 1.0, 7):
        o = out(d)
        beta, steer = (np.array(o[k]).ravel() for k in (1, 0))  # OUTPUTS: steer, beta, ...
        z = np.array(pr.z_start(d)).ravel()
        assert np.allclose(z[0::2], beta, rtol=1e-14, atol=1e-17) and np.allclose(z[1::2], steer, rtol=1e-14, atol=1e-17)
        assert pr.objective_at([d]) == pytest.approx(float(pr.objective_function()(d)), rel=1e-13)
