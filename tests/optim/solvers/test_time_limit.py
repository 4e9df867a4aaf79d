"""``solver.timeout_s``: IPOPT's wall-time limit on each solve. Reached, the solve ends as IPOPT's
``Maximum_WallTime_Exceeded`` (success false, a finite point); not reached, it changes nothing."""
import numpy as np
import pytest

from optim.pipeline import load_study
from optim.problem import build_problem
from optim.schema import SolverSpec
from optim.solvers import _ipopt as ipopt
from tests.optim.sweep.test_resume import VEHICLE

STUDY = """
study: solver_limit
""" + VEHICLE.replace("{{", "{").replace("}}", "}") + """\
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Lt, bounds: [1.1, 2.0]}
objective: {measure: max_axle}
SOLVER"""


@pytest.fixture(scope="module")
def problem(tmp_path_factory):
    path = tmp_path_factory.mktemp("solver") / "s.yaml"
    path.write_text(STUDY.replace("SOLVER", ""))
    return build_problem(load_study(path))


def test_a_spent_limit_ends_the_solve_as_ipopts_wall_time_status(problem):
    spent = SolverSpec.model_construct(max_iter=500, tol=1e-10, timeout_s=1e-12)  # below the schema's least: IPOPT's own check
    res = ipopt.solve(problem, options=spent)
    assert res.status == "Maximum_WallTime_Exceeded" and not res.success
    assert np.all(np.isfinite(res.x))


def test_a_generous_limit_changes_nothing(problem):
    free, timed = ipopt.solve(problem), ipopt.solve(problem, options=SolverSpec(timeout_s=7 * 86400.0))
    assert free.success and timed.status == free.status and timed.iterations == free.iterations
    assert timed.x == free.x and timed.fun == free.fun


@pytest.mark.parametrize("value", ["0", "-1", "forever"])
def test_a_bad_limit_is_one_line_naming_its_key(tmp_path, capsys, value):
    from optim.cli import run_main

    path = tmp_path / "s.yaml"
    path.write_text(STUDY.replace("SOLVER", f"solver: {{timeout_s: {value}}}\n"))
    line = 1 + next(i for i, t in enumerate(path.read_text().splitlines()) if "timeout_s" in t)
    assert run_main([str(path), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}:{line}: solver.timeout_s: "), lines
