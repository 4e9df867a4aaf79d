"""cg_shift: every axle moves back by the shift (the CG forward); two-axle loads follow statics."""
import math

import numpy as np
import pytest

from models.presets import light_commercial_vehicle
from models.vehicle import GRAVITY
from optim.core._design import vehicle_at
from optim.study import Variable


def test_cg_shift_moves_axles_and_loads_by_statics():
    veh = light_commercial_vehicle()
    shifted = vehicle_at(veh, (Variable("cg_shift", None, (-math.inf, math.inf)),), [0.1])
    a, b = 1.204 - 0.1, 1.096 + 0.1  # CG 0.1 m nearer the front axle
    assert [ax.x for ax in shifted.axles] == pytest.approx([a, -b], abs=1e-12)
    W = veh.mass * GRAVITY
    # by hand: F_f = W b / L, F_r = W a / L with L = 2.3 m
    np.testing.assert_allclose([ax.load for ax in shifted.axles], [W * b / 2.3, W * a / 2.3], rtol=1e-12)
    assert [ax.cornering_stiffness for ax in shifted.axles] == [ax.cornering_stiffness for ax in veh.axles]
