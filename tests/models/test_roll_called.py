"""The roll model called through its casadi Function (``models.roll.state_called``, what the axles' side loads
use) is the Python definition ``models.roll.state``, bit for bit: with numbers, with the axles' roll stiffness
given as a design column, past rollover, and as symbols."""
import casadi as ca
import numpy as np
import pytest

from models.roll import RollSetup, state, state_called
from models.vehicle import GRAVITY as g

ROLL = RollSetup(roll_stiffness=(3.0e5, 3.0e5, 8.0e5, 8.0e5), roll_centre_height=(0.6, 0.6, 0.9, 0.9),
                 unsprung_mass=(700.0, 700.0, 1200.0, 1200.0), unsprung_cg_height=(0.54,) * 4,
                 track=(2.04, 2.04, 1.82, 1.82), cg_height=1.6)
LOADS, MASS = ca.DM([7.5e3 * g, 7.5e3 * g, 8.5e3 * g, 8.5e3 * g]), 32000.0


@pytest.mark.parametrize("a_y", [0.0, 0.7, 2.5, -3.1, 4.9, 9.0])  # 9 m/s^2: past rollover (margin < 0)
@pytest.mark.parametrize("stiffness", [None, ca.DM([2.0e5, 4.0e5, 6.0e5, 9.0e5])])
def test_the_called_state_is_the_definition_bit_for_bit(a_y, stiffness):
    expected = state(LOADS, MASS, a_y, ROLL, stiffness)
    got = state_called(LOADS, MASS, a_y, ROLL, stiffness)
    assert len(got) == 3
    for e, v in zip(expected, got):
        assert np.array_equal(np.array(e, float), np.array(v, float))


def test_the_called_state_takes_symbols_and_gives_the_same_numbers():
    a, k = ca.SX.sym("a"), ca.SX.sym("k", 4)
    f = ca.Function("f", [a, k], list(state_called(LOADS, MASS, a, ROLL, k)))
    for a_y in (1.3, -2.2, 8.5):
        stiffness = ca.DM([3.5e5, 2.5e5, 7.0e5, 9.0e5])
        for e, v in zip(state(LOADS, MASS, a_y, ROLL, stiffness), f(a_y, stiffness)):
            assert np.allclose(np.array(e, float), np.array(v, float), rtol=1e-14, atol=0.0)
