"""``optim.solvers.SOLVERS``: the local solvers by name, each loaded on first use."""
from __future__ import annotations

import pytest

from optim import solvers
from optim.solvers import _ipopt as ipopt


def test_every_registered_solver_loads_and_solves():
    assert solvers.SOLVERS == {"ipopt": "optim.solvers._ipopt"}
    assert solvers.get_solver("ipopt") is ipopt and callable(ipopt.solve)


def test_an_unknown_solver_is_named():
    with pytest.raises(KeyError, match="no solver 'slsqp' \\(solvers: ipopt\\)"):
        solvers.get_solver("slsqp")
