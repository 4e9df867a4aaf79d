"""The roll model's small-angle range: its linearised roll moment against the exact trigonometry.

An independent solve of the roll equilibrium, written out here: at lateral acceleration a the
axles hold ``sum_i min(F_N,i T_i / 2, K_i phi + a c_i)`` and the vehicle overturns with
``a sum c_i + m_s h' (a cos phi + g sin phi)`` (exact), or ``a sum c_i + m_s h' (a + g phi)`` (the
model's linearisation). A steady roll angle exists while the held moment reaches the overturning
one at some phi; between the axles' lift angles the held moment is linear and the overturning one
concave, so their largest difference lies at a lift angle or at phi = 0: checking those points is
exact. The SRT is the largest a with an equilibrium, by bisection.
"""
import numpy as np
import pytest

from models._constants import GRAVITY as g
from models.presets import nordic_6x2_tag, truck_8x4_laden, truck_8x4_unladen
from models.roll import ROLL_ANGLE_RANGE, rollover


def srt_by_bisection(vehicle, exact: bool) -> float:
    r = vehicle.roll_setup()
    F = np.array([a.load for a in vehicle.axles])
    m_u, h_u, h_r = (np.array(x) for x in (r.unsprung_mass, r.unsprung_cg_height, r.roll_centre_height))
    K, T = np.array(r.roll_stiffness), np.array(r.track)
    m_si = F / g - m_u
    m_s, c, cap = m_si.sum(), m_si * h_r + m_u * h_u, F * T / 2
    h1 = (vehicle.mass * r.cg_height - m_u @ h_u) / m_s - m_si @ h_r / m_s  # sprung CG above the roll axis

    def holds(a):
        phi = np.append(0.0, (cap - a * c) / K)
        phi = phi[(phi >= 0) & (phi <= 0.5)]
        held = np.minimum(cap[:, None], K[:, None] * phi + a * c[:, None]).sum(0)
        arm = a * np.cos(phi) + g * np.sin(phi) if exact else a + g * phi
        return np.max(held - a * c.sum() - m_s * h1 * arm) >= 0

    lo, hi = 0.0, 2.0 * g
    for _ in range(80):
        lo, hi = ((lo + hi) / 2, hi) if holds((lo + hi) / 2) else (lo, (lo + hi) / 2)
    return lo / g


@pytest.mark.parametrize("preset, past_range, gain", [
    (truck_8x4_laden, True, 0.010),  # SRT at 10.1 deg
    (nordic_6x2_tag, True, 0.008),  # at 9.6 deg
    (truck_8x4_unladen, False, 0.001),  # at 4.1 deg
])
def test_linearised_srt_is_within_about_one_percent_of_the_exact_trigonometry(preset, past_range, gain):
    v = preset()
    model = rollover([a.load for a in v.axles], v.mass, v.roll_setup())
    # the bisection reproduces the model's staged solve on its own linearisation: the solve is right
    assert srt_by_bisection(v, exact=False) == pytest.approx(model.srt_g, rel=1e-9)
    assert (abs(model.roll_angle) > ROLL_ANGLE_RANGE) == past_range
    # exact trigonometry raises the SRT: the linearised one errs low (safe), by about 1 % at 10 deg
    assert srt_by_bisection(v, exact=True) / model.srt_g - 1 == pytest.approx(gain, abs=0.0012)
