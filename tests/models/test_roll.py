"""The static roll model: each axle's load transfer and the static rollover threshold, against
the textbook formula, the roll moment balance, the rigid body, a brute-force scan and finite differences."""
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from models import axles as ax
from models.roll import RollSetup, rollover, state, state_function
from models.vehicle import GRAVITY as g

# a two-axle van-like vehicle: axle positions from the CG, loads from statics
M, X, H = 3500.0, (1.4, -2.1), 0.9
LOADS2 = np.array([M * g * 2.1 / 3.5, M * g * 1.4 / 3.5])
ROLL2 = RollSetup(roll_stiffness=(6.0e4, 4.0e4), roll_centre_height=(0.35, 0.55), unsprung_mass=(110.0, 160.0),
                  unsprung_cg_height=(0.36, 0.37), track=(1.70, 1.62), cg_height=H)


def truck_roll(**kw) -> RollSetup:
    base = dict(roll_stiffness=(3.0e5, 3.0e5, 8.0e5, 8.0e5), roll_centre_height=(0.6, 0.6, 0.9, 0.9),
                unsprung_mass=(700.0, 700.0, 1200.0, 1200.0), unsprung_cg_height=(0.54,) * 4,
                track=(2.04, 2.04, 1.82, 1.82), cg_height=1.6)
    base.update(kw)
    return RollSetup(**base)


TRUCK_LOADS, TRUCK_MASS = np.array([7.5, 7.5, 8.5, 8.5]) * 1000 * g, 32000.0


def numeric_state(loads, mass, a_y, roll):
    t, phi, margin = state_function(roll)(loads, mass, a_y)
    return np.array(t).ravel(), float(phi), float(margin)


def textbook_two_axle(a_y):
    """Gillespie ch. 8 / Milliken ch. 18, written out: sprung mass, its CG, the roll axis at it."""
    (xf, xr), L = X, X[0] - X[1]
    muf, mur = ROLL2.unsprung_mass
    huf, hur = ROLL2.unsprung_cg_height
    hrf, hrr = ROLL2.roll_centre_height
    Kf, Kr = ROLL2.roll_stiffness
    Tf, Tr = ROLL2.track
    ms = M - muf - mur
    x_s = (0.0 * M - muf * xf - mur * xr) / ms  # sprung CG (the whole CG at x = 0)
    h_s = (M * H - muf * huf - mur * hur) / ms
    msf, msr = ms * (x_s - xr) / L, ms * (xf - x_s) / L
    h_axis = hrr + (hrf - hrr) * (x_s - xr) / L  # the straight roll axis under the sprung CG
    h1 = h_s - h_axis
    phi = ms * h1 * a_y / (Kf + Kr - ms * g * h1)  # roll gradient with the shifted sprung weight
    dfz_f = (Kf * phi + msf * a_y * hrf + muf * a_y * huf) / Tf
    dfz_r = (Kr * phi + msr * a_y * hrr + mur * a_y * hur) / Tr
    return np.array([dfz_f, dfz_r]), phi, ms * g * h1


@pytest.mark.parametrize("a_y", [0.5, 2.0, -3.0])
def test_two_axle_transfer_is_the_textbook_formula(a_y):
    t, phi, margin = numeric_state(LOADS2, M, a_y, ROLL2)
    t_ref, phi_ref, _ = textbook_two_axle(a_y)
    assert np.all(LOADS2 / 2 - np.abs(t) > 0)  # no wheel lifted: the formula's range
    np.testing.assert_allclose(t, t_ref, rtol=1e-12)
    assert phi == pytest.approx(phi_ref, rel=1e-12)
    assert 0 < margin < 1


@pytest.mark.parametrize("a_y", [0.8, 3.0, 4.5])
def test_roll_moment_balance(a_y):
    """sum dFz_i T_i = M a_y h + m_s g h' phi, h' from the sprung CG and the mass-weighted roll axis;
    the 4-axle truck past its first lift too."""
    t, phi, _ = numeric_state(LOADS2, M, min(a_y, 3.0), ROLL2)
    _, _, w = textbook_two_axle(min(a_y, 3.0))
    assert t @ np.array(ROLL2.track) == pytest.approx(M * min(a_y, 3.0) * H + w * phi, rel=1e-12)
    roll = truck_roll()
    t, phi, margin = numeric_state(TRUCK_LOADS, TRUCK_MASS, a_y, roll)
    m_u, h_u = np.array(roll.unsprung_mass), np.array(roll.unsprung_cg_height)
    m_si = TRUCK_LOADS / g - m_u
    m_s = m_si.sum()
    h_s = (TRUCK_MASS * roll.cg_height - m_u @ h_u) / m_s
    h_axis = m_si @ np.array(roll.roll_centre_height) / m_s
    assert margin > 0
    assert t @ np.array(roll.track) == pytest.approx(TRUCK_MASS * a_y * roll.cg_height + m_s * g * (h_s - h_axis) * phi, rel=1e-12)


def test_past_a_lift_the_lifted_axle_carries_its_whole_load_outside():
    a_y = 4.5  # between the tandem's lift and the SRT
    t, _, _ = numeric_state(TRUCK_LOADS, TRUCK_MASS, a_y, truck_roll())
    np.testing.assert_allclose(t[2:], TRUCK_LOADS[2:] / 2, rtol=1e-14)
    assert np.all(t[:2] < TRUCK_LOADS[:2] / 2)


def rigid_vehicle(share=None):
    from models.presets import heavy_passenger_vehicle

    v = heavy_passenger_vehicle()
    axles = tuple(replace(a, track_width=T, roll_stiffness_share=None if share is None else share[i])
                  for i, (a, T) in enumerate(zip(v.axles, (2.04, 2.04, 1.82, 1.82))))
    return replace(v, axles=axles, cg_height=1.3)


@pytest.mark.parametrize("share", [None, (0.3, 0.3, 0.2, 0.2)])
def test_infinite_roll_stiffness_is_the_rigid_body(share):
    v = rigid_vehicle(share)
    setup, p = v.tyre_setup(), v.params()
    loads = np.array([a.load for a in v.axles])
    s = np.array(share) if share is not None else loads / loads.sum()
    roll = RollSetup(roll_stiffness=tuple(1e16 * s), roll_centre_height=(0.0,) * 4, unsprung_mass=(0.0,) * 4,
                     unsprung_cg_height=(0.0,) * 4, track=setup.track_width, cg_height=v.cg_height)
    for a_y in (0.5, 2.0, -3.0):
        rigid = np.array(ax.side_loads(p, setup, a_y)[0]).ravel() - loads / 2
        t, _, _ = numeric_state(loads, v.mass, a_y, roll)
        np.testing.assert_allclose(t, rigid, rtol=1e-9)


def test_srt_of_a_rigid_vehicle_is_track_over_twice_the_cg_height():
    h, T = 1.6, 2.0
    roll = RollSetup(roll_stiffness=(1e15,) * 4, roll_centre_height=(0.5,) * 4, unsprung_mass=(800.0,) * 4,
                     unsprung_cg_height=(0.54,) * 4, track=(T,) * 4, cg_height=h)
    r = rollover(TRUCK_LOADS, TRUCK_MASS, roll)
    assert r.srt_g == pytest.approx(T / (2 * h), rel=1e-8)
    assert abs(r.roll_angle) < 1e-8 and r.reason == "last_wheel_lift"


def roll_equilibrium_scan(loads, mass, roll):
    """The SRT found without the model's code: at each a_y, the roll equilibrium
    sum_i min(F_i T_i / 2, K_i phi + a_y c_i) - M a_y h - m_s g h' phi = 0 solved for its first root;
    the SRT is the a_y where the largest value over phi of the left-hand side (concave) reaches 0."""
    K, T = np.array(roll.roll_stiffness), np.array(roll.track)
    m_u, h_u, h_r = np.array(roll.unsprung_mass), np.array(roll.unsprung_cg_height), np.array(roll.roll_centre_height)
    m_si = loads / g - m_u
    m_s = m_si.sum()
    h_s = (mass * roll.cg_height - m_u @ h_u) / m_s
    h1 = h_s - m_si @ h_r / m_s
    c = m_si * h_r + m_u * h_u

    def G(phi, a):
        return np.minimum(loads * T / 2, K * phi + a * c).sum() - mass * a * roll.cg_height - m_s * g * h1 * phi

    def best(a):
        res = minimize_scalar(lambda f: -G(f, a), bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-13})
        return -res.fun, res.x

    grid = np.linspace(0.1, 9.0, 400)
    top = np.array([best(a)[0] for a in grid])
    k = int(np.argmax(top < 0))
    srt = brentq(lambda a: best(a)[0], grid[k - 1], grid[k], xtol=1e-12)
    return srt, best(srt)[1]  # at the SRT the largest value, 0, is the equilibrium


@pytest.mark.parametrize("roll", [truck_roll(), truck_roll(roll_stiffness=(1.2e5, 1.2e5, 2.0e5, 2.0e5)),
                                  truck_roll(roll_stiffness=(6.0e5, 6.0e5, 1.5e5, 1.5e5), track=(2.04, 2.04, 2.4, 2.4))],
                         ids=["stiff-tandem", "soft", "stiff-front"])
def test_srt_against_a_scan_of_the_roll_equilibrium(roll):
    r = rollover(TRUCK_LOADS, TRUCK_MASS, roll)
    srt, phi = roll_equilibrium_scan(TRUCK_LOADS, TRUCK_MASS, roll)
    assert r.lateral_acceleration == pytest.approx(srt, rel=1e-6)
    assert r.roll_angle == pytest.approx(phi, rel=1e-4)
    # the casadi model's rollover margin changes sign there
    assert numeric_state(TRUCK_LOADS, TRUCK_MASS, srt * (1 - 1e-4), roll)[2] > 0
    assert numeric_state(TRUCK_LOADS, TRUCK_MASS, srt * (1 + 1e-4), roll)[2] < 0


def test_soft_body_rolls_over_before_its_last_wheel_lifts():
    roll = truck_roll(roll_stiffness=(1.2e5, 1.2e5, 2.0e5, 2.0e5))
    r = rollover(TRUCK_LOADS, TRUCK_MASS, roll)
    assert r.reason == "roll_instability" and len(r.lift_order) < 4


@pytest.mark.parametrize("a_y", [1.5, 4.5])
def test_transfer_derivatives_against_finite_differences(a_y):
    roll = truck_roll()
    load, mass = ca.SX.sym("load", 4), ca.SX.sym("mass")
    t, phi, _ = state(load, mass, a_y, roll)
    J = ca.Function("J", [load, mass], [ca.jacobian(ca.vertcat(t, phi), ca.vertcat(load, mass))])
    f = ca.Function("f", [load, mass], [ca.vertcat(t, phi)])
    x0 = np.append(TRUCK_LOADS, TRUCK_MASS)
    exact = np.array(J(x0[:4], x0[4]))
    fd = np.zeros_like(exact)
    for k in range(5):
        step = np.zeros(5)
        step[k] = 1e-6 * x0[k]
        up, dn = x0 + step, x0 - step
        fd[:, k] = (np.array(f(up[:4], up[4])) - np.array(f(dn[:4], dn[4]))).ravel() / (2 * step[k])
    np.testing.assert_allclose(exact, fd, rtol=1e-6, atol=1e-9 * np.abs(exact).max())


@pytest.mark.parametrize("name, srt, angle_deg, order, rigid", [
    ("truck_8x4_laden", 0.505, 10.1, ["rear1", "rear2", "front1", "front2"], 0.601),
    ("truck_8x4_unladen", 0.863, 4.1, ["rear1", "rear2", "front1", "front2"], 0.893),
    ("nordic_6x2_tag", 0.565, 9.6, ["drive", "tag", "front"], 0.648),
    ("heavy_passenger_vehicle_unequal", 0.687, 7.2, ["rear1", "rear2", "front1", "front2"], 0.738),
])
def test_presets_rollover_thresholds_as_documented(name, srt, angle_deg, order, rigid):
    """docs/roll.md's table; every preset above its PBS minimum (0.35 g, 0.40 g for the coach)."""
    from models.presets import PRESETS

    v = PRESETS[name]()
    loads = np.array([a.load for a in v.axles])
    r = rollover(loads, v.mass, v.roll_setup())
    assert round(r.srt_g, 3) == srt and round(np.degrees(r.roll_angle), 1) == angle_deg
    assert [v.axles[i].name for i in r.lift_order] == order
    T = np.array([a.track_width for a in v.axles])
    assert round(loads @ T / (2 * v.mass * g * v.cg_height), 3) == rigid
    assert r.srt_g >= 0.35


def test_paper_presets_stay_rigid():
    from models.presets import heavy_passenger_vehicle, light_commercial_vehicle

    for v in (heavy_passenger_vehicle(), light_commercial_vehicle()):
        assert v.roll_setup() is None and v.tyre_setup().roll is None


def test_srt_expression_is_the_staged_solution_for_any_lift_order():
    from models.roll import srt_expression

    rng = np.random.default_rng(3)
    load = ca.SX.sym("load", 4)
    orders = set()
    for _ in range(30):
        roll = truck_roll(roll_stiffness=tuple(rng.uniform(1.0e5, 1.2e6, 4)), track=tuple(rng.uniform(1.8, 2.5, 4)))
        loads = TRUCK_LOADS * rng.uniform(0.8, 1.2, 4)
        loads *= TRUCK_MASS * g / loads.sum()
        f = ca.Function("srt", [load], [srt_expression(load, TRUCK_MASS, roll)])
        r = rollover(loads, TRUCK_MASS, roll)
        orders.add(r.lift_order)
        assert float(f(loads)) == pytest.approx(r.lateral_acceleration, rel=1e-12)
    assert len(orders) > 5  # many different lift orders were met


def test_friction_limit_is_the_lower_of_saturation_and_rollover():
    from models.axles import on_tyre_model
    from models.nonlinear import friction_limit
    from models.presets import truck_8x4_laden
    from models.steady_state import vehicle_outputs
    from models.tyres import MagicFormula

    v = on_tyre_model(truck_8x4_laden(), "magic_formula")
    srt = rollover([a.load for a in v.axles], v.mass, v.roll_setup()).lateral_acceleration
    lim = friction_limit(v, 200.0)  # dry road: the truck rolls over first, past its tandem's lift
    assert lim["reason"] == "rollover" and lim["lateral_acceleration"] == pytest.approx(srt, rel=1e-9)
    wet = replace(v, axles=tuple(replace(a, tyre=MagicFormula(replace(a.tyre.c, LMUY=0.45), a.tyre.file, a.tyre.sha256,
                                                                         a.tyre.dimensions)) for a in v.axles))
    lim = friction_limit(wet, 200.0)
    assert lim["reason"] == "saturation" and lim["lateral_acceleration"] < srt
    # a steady state just below the limit, none just above
    for factor, holds in ((0.98, True), (1.02, False)):
        V = np.sqrt(factor * lim["lateral_acceleration"] * 200.0)
        o = vehicle_outputs(wet, "fixed_path", 200.0, [V])
        ok = o["residual"][0, 0] <= 1e-9 and o["existence_margin"][0, 0] > 0 and o["lift_margin"][0, 0] > 0
        assert ok == holds


def test_rollover_margin_falls_as_the_lateral_acceleration_grows():
    """What lets the NLP keep only the end speeds' wheel-lift rows on a fixed path (optim.problem.implied_rows)."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        roll = truck_roll(roll_stiffness=tuple(rng.uniform(1.0e5, 1.2e6, 4)))
        margins = [numeric_state(TRUCK_LOADS, TRUCK_MASS, a, roll)[2] for a in np.linspace(0.0, 7.0, 141)]
        assert margins[0] == pytest.approx(1.0) and np.all(np.diff(margins) <= 1e-12)
