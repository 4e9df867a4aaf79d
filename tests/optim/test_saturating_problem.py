"""The optimisation with saturating tyres: IPOPT on the steady states as variables against a brute-force scan."""
from __future__ import annotations

import numpy as np
import pytest

from models.axles import on_tyre_model
from models.presets import truck_8x4_laden
from optim.problem import build_problem
from optim.solvers._ipopt import solve
from optim.study import Maneuver, Objective, Study, Variable

SPEEDS = tuple(v / 3.6 for v in (20, 40, 60, 80))


def study(measure):
    veh = on_tyre_model(truck_8x4_laden(), "magic_formula")
    return Study(name="t", description="", vehicle=veh, maneuver=Maneuver("fixed_path", SPEEDS, None, 150.0),
                 objective=Objective(measure, (0, 1, 2, 3), (1.0,) * len(SPEEDS)),
                 variables=(Variable("steer", "front2", (0.3, 1.0)),), constraints=())


@pytest.mark.parametrize("measure", ["total", "max_axle"])
def test_ipopt_with_states_as_variables_matches_a_scan_of_the_newton_objective(measure):
    pr = build_problem(study(measure))
    assert pr.nlp_z is not None and pr.nlp_z.numel() == 2 * len(SPEEDS)
    res = solve(pr)
    assert res.success, res.status
    f = pr.objective_function()  # the unrolled-Newton objective: a separate route to the same numbers
    grid = np.linspace(0.3, 1.0, 1401)
    values = np.array([float(f(g)) for g in grid])
    k = int(np.argmin(values))
    assert res.x[0] == pytest.approx(grid[k], abs=1e-3)
    assert res.fun <= values.min() * (1 + 1e-9)
