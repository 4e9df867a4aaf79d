"""IPOPT builds one nlpsol per problem structure and reuses it: the vehicle's and maneuver's numbers are
casadi parameters of one parametric NLP (``optim.problem.parametric_nlp``), so problems that differ only
in numbers share a solver, their owner's (``optim.runtime._caches.Caches``). A solve on the shared solver gives what a freshly built one gives, and what
an nlpsol of the problem's own expressions (numbers written in, built here) gives, to 1e-10."""
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from optim import Caches
from optim.core._optimize import compare_section
from optim.pipeline import load_study
from optim.problem import build_problem, nlp_key
from optim.solvers import _ipopt as ipopt
from optim.stages._variants import matched_radii, modified_vehicle, optimise

ROOT = Path(__file__).resolve().parents[3]
TOL = 1e-10


@pytest.fixture(scope="module", params=["exact", "small_angle"])
def study(request, tmp_path_factory):
    """The main study on the exact kinematics (its default) and on the small-angle one (a closed-form NLP), at
    three of its five speeds: the same structure per speed and the same blocks, so the same sharing, in NLPs of
    three speeds instead of five."""
    spec = yaml.safe_load((ROOT / "studies" / "heavy_passenger_vehicle.yaml").read_text())
    spec["maneuver"]["speeds_kmh"] = [20, 60, 100]
    # the comparison under three of its five measures, covering each basis and form: the paper's index summed
    # (total) and of the worst axle (max_axle, an epigraph), and the friction work per kg of one tyre's tread
    # of the worst axle (tread_life: the physical basis, its divisors and an epigraph)
    spec["compare"]["measures"] = ["total", "max_axle", "tread_life"]
    path = tmp_path_factory.mktemp("study") / "heavy_passenger_vehicle.yaml"
    path.write_text(yaml.safe_dump(spec))
    st = load_study(path)
    return replace(st, vehicle=replace(st.vehicle, kinematics=request.param))


def embedded_optimum(problem, x0, options):
    """IPOPT on the problem's own expressions (its numbers written into the graph), built here."""
    cons = problem.nlp_constraints if problem.nlp_constraints is not None else problem.constraints
    z = problem.nlp_z if problem.nlp_z is not None else ca.SX(0, 1)
    f0 = float(problem.objective_function()(problem.x0))
    nlp = {"x": ca.vertcat(problem.d, problem.nlp_t, z), "f": problem.nlp_f / f0, "g": ca.vertcat(*[c.expr for c in cons])}
    solver = ca.nlpsol("embedded", "ipopt", nlp, {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                                                  "ipopt.tol": options.tol, "ipopt.max_iter": options.max_iter,
                                                  "ipopt.constr_viol_tol": 1e-9})
    d0 = np.asarray(x0, float)
    t0 = [float(problem.objective_function()(d0))] if problem.nlp_t.numel() else []
    z0 = np.array(problem.z_start(d0)).ravel() if z.numel() else []
    n_free = problem.nlp_t.numel() + z.numel()
    sol = solver(x0=np.concatenate([d0, t0, z0]), lbx=np.concatenate([problem.lower, np.full(n_free, -np.inf)]),
                 ubx=np.concatenate([problem.upper, np.full(n_free, np.inf)]),
                 lbg=np.concatenate([np.full(c.expr.numel(), c.lower) for c in cons]),
                 ubg=np.concatenate([np.full(c.expr.numel(), c.upper) for c in cons]))
    assert solver.stats()["success"]
    return np.array(sol["x"]).ravel()[:len(problem.lower)]


def variants_of(study):
    """The study with other numbers and the same structure: inertia, axle layout, steer, CG, circle."""
    v = study.vehicle
    return {
        "as given": study,
        "yaw inertia x 1.3": replace(study, vehicle=replace(v, yaw_inertia=1.3 * v.yaw_inertia)),
        "Lt x 1.2": replace(study, vehicle=modified_vehicle(v, [{"name": "Lt", "scale": 1.2}])),
        "Ld x 0.9, CG 0.2 m forward": replace(study, vehicle=modified_vehicle(
            v, [{"name": "Ld", "scale": 0.9}, {"name": "cg_shift", "value": 0.2}])),
        "150 m circle": replace(study, maneuver=replace(study.maneuver, radius=150.0)),
    } | ({} if v.kinematics == "exact" else {  # on the exact kinematics steering an axle takes it out of the
        # default traction split (the unsteered axles drive): another structure
        "rear axle steered 0.1": replace(study, vehicle=modified_vehicle(v, [{"name": "steer", "axle": v.axle_names[2], "value": 0.1}]))})


def test_problems_differing_in_numbers_share_one_solver_and_keep_their_optima(study):
    # small-angle slip: under exact kinematics steering the rear axle moves the traction onto the unsteered
    # axles (models.axles.default_drive_split), a setup of its own and rightly a solver of its own
    study = replace(study, vehicle=replace(study.vehicle, kinematics="small_angle"))
    owner = Caches()
    problems = {name: build_problem(st, caches=owner) for name, st in variants_of(study).items()}
    assert len({nlp_key(p) for p in problems.values()}) == 1  # one structure
    for name, problem in problems.items():
        shared = ipopt.solve(problem, None, study.solver)
        assert shared.success, name
        assert np.allclose(shared.x, embedded_optimum(problem, problem.x0, study.solver), rtol=0, atol=TOL), name
    assert len(owner.solvers) == 1  # every one of them solved on the first one's nlpsol
    optima = [ipopt.solve(p, None, study.solver).x[0] for p in problems.values()]
    assert np.ptp(optima) > 1e-3  # the numbers reached the solver: the optima differ


def test_a_shared_solver_equals_a_fresh_one_iteration_for_iteration(study):
    owner = Caches()
    problem = build_problem(study, caches=owner)
    ipopt.solve(build_problem(variants_of(study)["Lt x 1.2"], caches=owner), [0.35], study.solver)  # builds the shared one
    shared = ipopt.solve(problem, [0.95], study.solver)
    ipopt.clear_solvers(problem)
    assert not owner.solvers
    fresh = ipopt.solve(problem, [0.95], study.solver)
    assert shared.success and fresh.success
    assert shared.x == fresh.x and shared.iterations == fresh.iterations and shared.fun == fresh.fun
    assert shared.evaluations == fresh.evaluations  # the stats are the last solve's, not accumulated


def test_compare_rows_on_shared_solvers_equal_embedded_optima(study):
    owner = Caches()
    for st in (study, variants_of(study)["yaw inertia x 1.3"]):
        for row in compare_section(st, caches=owner):
            problem = build_problem(st, row.kind, row.measure)
            x = embedded_optimum(problem, problem.x0, study.solver)
            assert np.allclose(list(row.design.values()), x, rtol=0, atol=TOL), (row.kind, row.measure)
    # one nlpsol per kind and NLP form, the measures' sums its parameters: total a sum, max_axle and tread_life
    # epigraphs (one form, of the index and of the friction work per kg of tread); the second study reused them
    assert len(owner.solvers) == len(study.compare.kinds) * 2


def test_variants_optimised_on_one_solver_equal_embedded_optima(study):
    owner = Caches()
    for mods in ([], [{"name": "Lt", "scale": 0.8}], [{"name": "Ld", "scale": 1.1}]):
        vehicle = modified_vehicle(study.vehicle, mods)
        radii = matched_radii(vehicle, study.maneuver)  # a circle per speed: the maneuver value as a vector
        _, design, result = optimise(study, vehicle, "fixed_path", radii, owner)
        man = replace(study.maneuver, kind="fixed_path", radius=ca.DM(radii).T)
        problem = build_problem(replace(study, vehicle=vehicle, maneuver=man))
        assert result.success
        assert np.allclose(list(design.values()), embedded_optimum(problem, problem.x0, study.solver), rtol=0, atol=TOL)
    assert len(owner.solvers) == 1
