"""The benchmarks' own comparison routes solve the engine's NLP as it is now: a route written beside the engine (an
nlpsol of the problem's own expressions, SLSQP on finite differences) must reach the engine's optimum, or the
benchmark compares something else (both broke when the presets moved to the exact kinematics, whose NLP holds the
steady states as variables). Correctness only: no timing is asserted."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from optim.pipeline import load_study
from optim.problem import build_problem
from optim.search._multistart import spread
from optim.solvers import _ipopt as ipopt

ROOT = Path(__file__).resolve().parents[1]


def _benchmark(name: str):
    spec = importlib.util.spec_from_file_location(f"benchmark_{name}", ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_embedded_route_of_solver_reuse_reaches_the_shared_nlpsols_optima():
    bench = _benchmark("solver_reuse")
    study = load_study(ROOT / "studies" / "heavy_passenger_vehicle.yaml")
    problem = build_problem(study)
    assert problem.nlp_z is not None  # the main study's exact kinematics: steady states among the NLP's variables
    starts = spread(problem.lower, problem.upper, 2, "sobol", seed=0)
    embedded = bench.embedded_multistart([problem], starts, study.solver)
    shared = [ipopt.solve(problem, x0, study.solver) for x0 in starts]
    assert all(r.success for r in shared)
    for x, r in zip(embedded, shared):
        np.testing.assert_allclose(x, r.x, rtol=0, atol=1e-8)


def test_slsqp_of_ipopt_vs_slsqp_reaches_ipopts_optimum(tmp_path):
    bench = _benchmark("ipopt_vs_slsqp")
    path = tmp_path / "study.yaml"
    path.write_text(bench.STUDY)
    study = load_study(path)
    problem = build_problem(study)
    assert problem.nlp_z is not None
    best = ipopt.solve(problem, None, study.solver)
    found = bench.slsqp(problem)
    assert best.success and found["success"], found["message"]
    assert abs(found["fun"] - best.fun) <= 1e-8 * abs(best.fun)
    np.testing.assert_allclose(found["x"], best.x, rtol=0, atol=1e-6)
