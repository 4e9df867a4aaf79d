"""Steady states with saturating tyres and load transfer, against equations written separately here."""
from __future__ import annotations

import math
import warnings
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import fsolve

from models import nonlinear
from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.steady_state import OUTPUTS, model_function, vehicle_outputs
from models.tyres import MagicFormula, parse

DATA = Path(__file__).resolve().parents[2] / "models" / "tyres" / "data"
G = 9.81


def truck_tyre():
    return MagicFormula(parse((DATA / "truck_315_80R22_5.tir").read_text()))


def on_truck_tyres(vehicle, cg_height=1.0, track=2.0, share=None):
    tyre = truck_tyre()
    axles = []
    for i, a in enumerate(vehicle.axles):
        n = 2 if a.steer != 0 else 4
        c = n * float(tyre.cornering_stiffness(a.load / n))
        axles.append(replace(a, tyre=tyre, tyres=n, track_width=track, cornering_stiffness=c,
                             roll_stiffness_share=None if share is None else share[i]))
    return replace(vehicle, axles=tuple(axles), cg_height=cg_height)


def fy_hand(alpha, fz, c):
    fz0 = c.FNOMIN
    dfz = (fz - fz0) / fz0
    dy = (c.PDY1 + c.PDY2 * dfz) * fz
    ey = c.PEY1 * (1 - c.PEY3 * np.sign(alpha))
    ky = c.PKY1 * fz0 * np.sin(2 * np.arctan(fz / (c.PKY2 * fz0)))
    by = ky / (c.PCY1 * dy)
    x = by * alpha
    return dy * np.sin(c.PCY1 * np.arctan(x - ey * (x - np.arctan(x))))


def equations(veh, kind, value, V):
    """The equilibrium written out again: unknowns (beta, delta) or (beta, omega)."""
    c = veh.axles[0].tyre.c
    x = np.array([a.x for a in veh.axles])
    s = np.array([a.steer for a in veh.axles])
    FN = np.array([a.load for a in veh.axles])
    n = np.array([a.tyres for a in veh.axles])
    T = np.array([a.track_width for a in veh.axles])
    M, h = veh.mass, veh.cg_height

    def r(z):
        if kind == "fixed_path":
            beta, delta, omega = z[0], z[1], V / value
        else:
            beta, omega, delta = z[0], z[1], value
        ay = V * omega
        alpha = beta + x * omega / V - s * delta
        dF = FN / FN.sum() * M * ay * h / T
        F = n / 2 * (fy_hand(alpha, (FN / 2 + dF) / (n / 2), c) + fy_hand(alpha, (FN / 2 - dF) / (n / 2), c))
        return [(F.sum() - M * ay) / (M * G), (x @ F) / (M * G)]
    return r


CASES = [("fixed_path", 100.0, 60 / 3.6), ("fixed_path", 100.0, 85 / 3.6), ("fixed_path", 40.0, 50 / 3.6),
         ("step_steer", math.radians(3.0), 60 / 3.6), ("step_steer", math.radians(1.5), 90 / 3.6)]


@pytest.mark.parametrize("kind, value, V", CASES)
def test_steady_state_solves_the_equations_and_agrees_with_fsolve(kind, value, V):
    veh = on_truck_tyres(heavy_passenger_vehicle())
    o = vehicle_outputs(veh, kind, value, [V])
    assert o["residual"][0, 0] <= 1e-9
    z = [o["beta"][0, 0], o["steer"][0, 0] if kind == "fixed_path" else o["yaw_rate"][0, 0]]
    r = equations(veh, kind, value, V)
    assert np.max(np.abs(r(z))) <= 1e-9  # relative to M g (and M g * 1 m)
    lin = vehicle_outputs(replace(veh, axles=tuple(replace(a, tyre=None) for a in veh.axles)), kind, value, [V])
    z_lin = [lin["beta"][0, 0], lin["steer"][0, 0] if kind == "fixed_path" else lin["yaw_rate"][0, 0]]
    z_fs = fsolve(r, z_lin, xtol=1e-12)
    np.testing.assert_allclose(z, z_fs, rtol=1e-8, atol=1e-12)


def test_linear_limit_at_small_lateral_acceleration():
    """At a_y = 0.01 m/s^2 the saturating solution equals the linear one with C from the file at the static load.

    The Magic Formula departs from its tangent by O((By alpha)^2) relative, and
    a tandem scrubs at alpha of about +/- Lt/(2R) whatever a_y: on a 100 m
    circle that alone shifts the steer by 1.5e-6 relative. So the limit is
    taken on a wide circle (R = 10 km), where it holds within 1e-6.
    """
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.2)
    lin = replace(veh, axles=tuple(replace(a, tyre=None) for a in veh.axles), cg_height=0.0)
    R = 10000.0
    V = math.sqrt(0.01 * R)
    o, ol = vehicle_outputs(veh, "fixed_path", R, [V]), vehicle_outputs(lin, "fixed_path", R, [V])
    np.testing.assert_allclose(o["steer"], ol["steer"], rtol=1e-6)
    for k in ("beta", "slip_angles", "lateral_forces", "wear"):
        np.testing.assert_allclose(o[k], ol[k], rtol=1e-6, atol=1e-6 * np.abs(ol[k]).max(), err_msg=k)
    o, ol = vehicle_outputs(veh, "step_steer", 1e-4, [20.0]), vehicle_outputs(lin, "step_steer", 1e-4, [20.0])
    for k in ("yaw_rate", "beta", "lateral_forces"):
        np.testing.assert_allclose(o[k], ol[k], rtol=1e-6, atol=1e-6 * np.abs(ol[k]).max(), err_msg=k)


def test_outer_plus_inner_load_is_the_static_load_and_transfer_follows_the_contract():
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.1, track=2.05, share=[0.3, 0.3, 0.2, 0.2])
    V = 70 / 3.6
    o = vehicle_outputs(veh, "fixed_path", 100.0, [V])
    n = np.array([a.tyres for a in veh.axles])
    FN = np.array([a.load for a in veh.axles])
    outer, inner = o["tyre_loads_outer"][:, 0] * n / 2, o["tyre_loads_inner"][:, 0] * n / 2
    np.testing.assert_allclose(outer + inner, FN, rtol=1e-14)
    ay = V**2 / 100.0
    np.testing.assert_allclose(outer - FN / 2, np.array([0.3, 0.3, 0.2, 0.2]) * veh.mass * ay * 1.1 / 2.05, rtol=1e-12)
    # and the friction work of both sides adds up to -F alpha S
    np.testing.assert_allclose((o["friction_work_outer"] + o["friction_work_inner"])[:, 0],
                               -o["lateral_forces"][:, 0] * o["slip_angles"][:, 0], rtol=1e-12)


def test_wear_of_the_friction_work_form_is_eq11_for_linear_tyres():
    """W = Ab S (-F alpha) F_N/F_N0 equals Ab C alpha^2 S F_N/F_N0 (the all-linear path) for a linear tyre."""
    from models.wear import friction_work_wear, wear_index
    rng = np.random.default_rng(3)
    C, a, FN = rng.uniform(1e5, 4e5, 6), rng.uniform(-0.05, 0.05, 6), rng.uniform(2e4, 9e4, 6)
    np.testing.assert_allclose(friction_work_wear(-C * a, a, FN, 5e4, 2.0, 300.0), wear_index(C, a, FN, 5e4, 2.0, 300.0), rtol=1e-14)
    veh = on_truck_tyres(heavy_passenger_vehicle())
    o = vehicle_outputs(veh, "fixed_path", 100.0, [60 / 3.6])
    FN0 = veh.resolved_reference_load
    np.testing.assert_allclose(o["wear"][:, 0], -o["lateral_forces"][:, 0] * o["slip_angles"][:, 0] * FN / FN0 if (FN := np.array([x.load for x in veh.axles])) is not None else 0, rtol=1e-13)


def _bisection_limit(veh, R):
    """Largest a_y with a solution on the branch (continuation, warm start), by bisection: a point is on
    the branch when fsolve from the last point's solution reaches a residual below 1e-10 and the Jacobian
    determinant keeps the linear branch's sign."""
    def exists(ay, z0):
        r = equations(veh, "fixed_path", R, math.sqrt(ay * R))
        # judged by the residual, not fsolve's exit flag: near a root fsolve may report "not making good
        # progress" (ier 5) at a residual of 1e-16, and which flag it reports depends on scipy's release
        z = fsolve(r, z0, xtol=1e-13)
        ok = bool(np.all(np.isfinite(z))) and np.max(np.abs(r(z))) < 1e-10
        if ok:  # on the branch: the Jacobian determinant has the sign of the linear one
            J = np.array([[(np.array(r(z + e)) - np.array(r(z - e)))[k] / 2e-7 for e in (np.array([1e-7, 0]), np.array([0, 1e-7]))] for k in (0, 1)])
            ok = np.linalg.det(J) * det0 > 0
        return ok, z
    lin = vehicle_outputs(veh, "fixed_path", R, [1.0])
    z = np.array([lin["beta"][0, 0], lin["steer"][0, 0]])
    r0 = equations(veh, "fixed_path", R, 1.0)
    J0 = np.array([[(np.array(r0(z + e)) - np.array(r0(z - e)))[k] / 2e-7 for e in (np.array([1e-7, 0]), np.array([0, 1e-7]))] for k in (0, 1)])
    det0 = np.linalg.det(J0)
    lo, hi = 0.01, 20.0
    ay = lo
    while True:  # march up to bracket, warm-starting fsolve along the branch
        ok, z_new = exists(ay + 0.25, z)
        if not ok:
            lo, hi = ay, ay + 0.25
            break
        ay, z = ay + 0.25, z_new
    while hi - lo > 1e-7:
        mid = (lo + hi) / 2
        ok, z_new = exists(mid, z)
        if ok:
            lo, z = mid, z_new
        else:
            hi = mid
    return lo


@pytest.mark.filterwarnings("ignore:The iteration is not making good progress")
@pytest.mark.parametrize("h, R", [(0.0, 100.0), (1.0, 100.0), (0.8, 40.0)])
def test_friction_limit_matches_a_bisection(h, R):
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=h)
    lim = nonlinear.friction_limit(veh, R)
    assert lim["reason"] == "saturation"
    assert lim["lateral_acceleration"] == pytest.approx(_bisection_limit(veh, R), rel=2e-5)


def test_friction_limit_by_wheel_lift_is_the_closed_form():
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.6, track=2.0)
    lim = nonlinear.friction_limit(veh, 100.0)
    assert lim["reason"] == "wheel_lift"
    assert lim["lateral_acceleration"] == pytest.approx(2.0 * G / (2 * 1.6), rel=1e-12)  # T g / (2 h) for static shares


def test_friction_limit_of_linear_tyres_against_mu():
    """Linear tyres with mu: the limit is where the most-used axle's force reaches mu F_N (checked on the closed-form branch)."""
    base = heavy_passenger_vehicle()
    veh = replace(base, axles=tuple(replace(a, mu=0.7, tyres=2 if a.steer else 4, track_width=2.0) for a in base.axles), cg_height=1.0)
    lim = nonlinear.friction_limit(veh, 100.0)
    assert lim["reason"] == "friction"
    ay = lim["lateral_acceleration"]
    for a_test, expect in ((ay * (1 - 1e-6), True), (ay * (1 + 1e-6), False)):
        o = vehicle_outputs(veh, "fixed_path", 100.0, [math.sqrt(a_test * 100.0)])
        u = np.abs(o["lateral_forces"][:, 0]) / (0.7 * np.array([a.load for a in veh.axles]))
        assert (u.max() <= 1) == expect
        assert o["friction_utilisation"][0, 0] == pytest.approx(u.max(), rel=1e-12)


@pytest.mark.parametrize("kind, value", [("fixed_path", 100.0), ("step_steer", math.radians(2.0))])
def test_derivatives_match_finite_differences(kind, value):
    """d(wear, steer)/d(x, C, s, F_N, M) of the Newton steady state (IFT) against central differences."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup = veh.tyre_setup()
    n = veh.n_axles
    p = veh.params()
    blocks = [("x", n), ("cornering_stiffness", n), ("steer", n), ("load", n), ("mass", 1)]
    syms = [ca.SX.sym(k, m) for k, m in blocks]
    q = ca.vertcat(*syms)
    res = model_function(setup, kind)(*syms, p.yaw_inertia, p.reference_load, 70 / 3.6, value, 1.0, 1.0)
    out = ca.vertcat(res[OUTPUTS.index("wear")], res[OUTPUTS.index("steer")], res[OUTPUTS.index("yaw_rate")])
    f = ca.Function("f", [q], [out, ca.jacobian(out, q)])
    q0 = np.concatenate([np.array(getattr(p, k), float).ravel() for k, _ in blocks])
    scale = np.abs(q0)
    scale[:n] = 1.0
    scale[2 * n:3 * n] = 1.0
    y0, J = (np.array(v, float) for v in f(q0))
    J_fd = np.empty_like(J)
    for j in range(q0.size):
        e = np.zeros_like(q0)
        e[j] = 1e-6 * scale[j]
        J_fd[:, j] = (np.array(f(q0 + e)[0]).ravel() - np.array(f(q0 - e)[0]).ravel()) / (2e-6 * scale[j])
    S, S_fd = J * scale, J_fd * scale
    np.testing.assert_allclose(S, S_fd, rtol=2e-5, atol=2e-6 * np.abs(S).max(axis=1, keepdims=True).max())


def test_light_commercial_vehicle_on_the_van_tyre():
    """Two axles, van tyre: the steady state converges and saturating wear exceeds linear wear at 5 m/s^2."""
    base = light_commercial_vehicle()
    tyre = MagicFormula(parse((DATA / "van_225_75R16.tir").read_text()))
    veh = replace(base, axles=tuple(replace(a, tyre=tyre, cornering_stiffness=2 * float(tyre.cornering_stiffness(a.load / 2))) for a in base.axles))
    V = math.sqrt(5.0 * 50.0)
    o = vehicle_outputs(veh, "fixed_path", 50.0, [V])
    lin = vehicle_outputs(replace(veh, axles=tuple(replace(a, tyre=None) for a in veh.axles)), "fixed_path", 50.0, [V])
    assert o["residual"][0, 0] < 1e-12
    assert o["wear"].sum() > lin["wear"].sum()


def test_fast_schedule_finds_the_same_steady_state_or_says_it_did_not_converge():
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    speeds = [40 / 3.6, 70 / 3.6, 95 / 3.6]  # up to 7.0 m/s^2 on 100 m: near the limit
    args = [getattr(p, k) for k in ("x", "cornering_stiffness", "steer", "load", "mass", "yaw_inertia", "reference_load")]
    out = {s: dict(zip(OUTPUTS, model_function(setup, "fixed_path", s).map(3)(*args, ca.DM(speeds).T, 100.0, 1.0, 1.0)))
           for s in ("fast", "robust")}
    for j in range(3):
        if float(out["fast"]["residual"][j]) <= 1e-9:
            assert float(out["fast"]["steer"][j]) == pytest.approx(float(out["robust"]["steer"][j]), rel=1e-10)
    assert float(out["robust"]["residual"][2]) <= 1e-9


@pytest.mark.parametrize("R, V_kmh", [(100.0, 30), (100.0, 60), (200.0, 80), (200.0, 100)])
def test_fast_schedule_two_chebyshev_steps_reach_fsolve_s_root(R, V_kmh):
    """Up to 3.9 m/s^2 (about half the truck tyres' friction; the sweep study's circle at 100 km/h): the
    fast schedule (``SERIES_STEPS``: 1 Newton step on the tyres' series from the loaded linear start, then
    ``FAST_STEPS``: 2 Chebyshev steps on the formula) converges to 1e-12 of M g, at the
    root fsolve finds of the equilibrium written out here. (Nearer the limit it may not: the residual
    says so, and its caller solves the point again by the robust schedule.)"""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    V = V_kmh / 3.6
    assert (nonlinear.SERIES_STEPS, nonlinear.FAST_STEPS) == (1, ("chebyshev", "chebyshev"))
    f = model_function(setup, "fixed_path", "fast")
    out = dict(zip(OUTPUTS, f(p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load,
                              V, R, 1.0, 1.0)))
    assert float(out["residual"]) <= 1e-12 and float(out["existence_margin"]) > 0
    r = equations(veh, "fixed_path", R, V)
    z = [float(out["beta"]), float(out["steer"])]
    z_fs = fsolve(r, z, xtol=1e-13)
    np.testing.assert_allclose(z, z_fs, rtol=1e-9, atol=1e-13)
    assert np.max(np.abs(r(z))) <= 1e-12


@pytest.mark.parametrize("R", [100.0, 200.0])
def test_two_chebyshev_steps_converge_nearer_the_friction_limit_than_two_newton_steps_and_a_chord_step(R):
    """At 65 % of mu g the fast schedule reaches 1e-12 of M g at fsolve's root, where the 2 Newton steps
    and 1 chord step it replaced (order 6 from the series start, against 9) miss it: fewer designs near
    the limit need the robust re-solve."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    c = truck_tyre().c
    V = math.sqrt(0.65 * abs(c.PDY1) * c.LMUY * G * R)
    r = equations(veh, "fixed_path", R, V)
    got = {}
    for steps in (None, ("newton", "newton", "chord")):
        delta, beta, _ = nonlinear.solve_fast(p, setup, "fixed_path", R, V, steps)
        got[steps] = np.array([float(beta), float(delta)])
    assert np.max(np.abs(r(got[None]))) <= 1e-12 < np.max(np.abs(r(got[("newton", "newton", "chord")])))
    np.testing.assert_allclose(got[None], fsolve(r, got[None], xtol=1e-13), rtol=1e-9, atol=1e-13)


def _chebyshev(veh, R, V, z):
    """``models.nonlinear``'s Chebyshev step from z on a fixed path: (z_next, J_next) as numbers."""
    setup, p = veh.tyre_setup(), veh.params()
    z_next, J_next = nonlinear._chebyshev_step(setup, "fixed_path")(ca.DM(z), 1.0, *nonlinear._args(p, setup), V, R)
    return np.array(z_next).ravel(), np.array(J_next)


def _jacobian_fd(r, z, h=1e-7):
    return np.column_stack([(np.array(r(z + h * e)) - np.array(r(z - h * e))) / (2 * h) for e in np.eye(2)])


def test_a_chebyshev_step_is_the_newton_step_corrected_by_the_residual_s_second_derivative():
    """Against the equilibrium written out here, differentiated by central differences: d = -J^-1 r,
    z_next = z + d - J^-1 H[d, d] / 2 with H[d, d] the second difference of r along d; J_next is the
    Jacobian at z_next to first order (its error a small part of the Jacobian's change over the step)."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    R, V = 200.0, 90 / 3.6
    r = equations(veh, "fixed_path", R, V)
    root = fsolve(r, [0.0, 0.05], xtol=1e-13)
    z = root + np.array([4e-3, -3e-3])
    J = _jacobian_fd(r, z)
    d = -np.linalg.solve(J, r(z))
    t = 1e-2
    Hdd = (np.array(r(z + t * d)) - 2 * np.array(r(z)) + np.array(r(z - t * d))) / t**2
    correction = -0.5 * np.linalg.solve(J, Hdd)
    z_next, J_next = _chebyshev(veh, R, V, z)
    np.testing.assert_allclose(z_next - z - d, correction, rtol=1e-4)
    J_true = _jacobian_fd(r, z_next)
    assert np.abs(J_next - J_true).max() < 0.05 * np.abs(J_true - J).max()


def test_a_chebyshev_step_converges_cubically_and_a_newton_step_quadratically():
    """From starts e away from fsolve's root: halving e divides the error after a Chebyshev step by
    about 8 and after a Newton step (the test's own, central-difference Jacobian) by about 4."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    R, V = 200.0, 90 / 3.6
    r = equations(veh, "fixed_path", R, V)
    root = fsolve(r, [0.0, 0.05], xtol=1e-13)
    u = np.array([0.8, -0.6])
    cheb, newton = [], []
    for e in (4e-3, 2e-3, 1e-3):
        z = root + e * u
        cheb.append(np.abs(_chebyshev(veh, R, V, z)[0] - root).max())
        newton.append(np.abs(z - np.linalg.solve(_jacobian_fd(r, z), r(z)) - root).max())
    for k in range(2):
        assert 6 < cheb[k] / cheb[k + 1] < 10
        assert 3 < newton[k] / newton[k + 1] < 5
    assert cheb[-1] < 0.05 * newton[-1]


def test_fast_schedule_evaluates_6_atan_3_sin_3_cos_per_tyre():
    """The fast schedule's cost is its transcendental functions: per tyre (4 axles x outer/inner) the
    series step none, the 2 Chebyshev steps (their F'' from the same functions as F and F') and the
    final state 2 atan, 1 sin, 1 cos each, the load terms none (Ky's sin(2 atan u) as
    2u / (1 + u^2))."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    V = ca.SX.sym("V")
    out = dict(zip(OUTPUTS, model_function(setup, "fixed_path", "fast")(
        p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load, V, 100.0, 1.0, 1.0)))
    f = ca.Function("f", [V], [ca.sum1(out["wear"]), out["residual"], out["existence_margin"]], {"cse": True})
    ops = [f.instruction_id(k) for k in range(f.n_instructions())]
    tyres = 2 * len(veh.axles)
    assert (ops.count(ca.OP_ATAN), ops.count(ca.OP_SIN), ops.count(ca.OP_COS)) == (6 * tyres, 3 * tyres, 3 * tyres)


def test_a_fast_schedule_is_newton_or_chebyshev_steps_then_chord_steps():
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    for steps in (("chord",), ("newton", "halley")):
        with pytest.raises(ValueError, match="a fast schedule"):
            nonlinear.solve_fast(p, setup, "fixed_path", 100.0, 20.0, steps)


def test_the_loaded_start_is_nearer_the_root_than_the_static_one():
    """With load transfer an axle's stiffness at its outer and inner loads is below the static one: the
    start at the loads of the path's a_y is nearer the steady state (fsolve's root of the equations
    written out here) than the start at the static loads, and the same at vanishing load transfer."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    for V in (50 / 3.6, 80 / 3.6):
        r = equations(veh, "fixed_path", 100.0, V)
        static = nonlinear.linear_start(p, setup, "fixed_path", 100.0, V)
        loaded = nonlinear.loaded_linear_start(p, setup, "fixed_path", 100.0, V)
        z0, z1 = (np.array([float(s[1]), float(s[0])]) for s in (static, loaded))
        root = fsolve(r, z0, xtol=1e-13)
        assert np.linalg.norm(z1 - root) < 0.95 * np.linalg.norm(z0 - root)
    flat = on_truck_tyres(heavy_passenger_vehicle(), cg_height=0.0)
    fs, fp = flat.tyre_setup(), flat.params()
    for a, b in zip(nonlinear.linear_start(fp, fs, "fixed_path", 100.0, 20.0),
                    nonlinear.loaded_linear_start(fp, fs, "fixed_path", 100.0, 20.0)):
        assert float(a) == pytest.approx(float(b), rel=1e-14)


def test_handling_at_the_operating_point_is_the_local_linearisation():
    """Without load transfer, d(steer)/d(a_y) on a fixed path equals the understeer gradient with each
    axle's local stiffness -dF/dalpha at the operating point (central differences in a_y)."""
    from models.handling import understeer_gradient

    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=0.0)
    R, ay = 100.0, 4.0
    o = vehicle_outputs(veh, "fixed_path", R, [math.sqrt(ay * R)])
    K = float(understeer_gradient(replace(veh.params(), cornering_stiffness=ca.DM(o["local_stiffness"][:, 0]))))
    h = 1e-4
    up, dn = (vehicle_outputs(veh, "fixed_path", R, [math.sqrt(a * R)])["steer"][0, 0] for a in (ay + h, ay - h))
    assert K == pytest.approx((up - dn) / (2 * h), rel=1e-6)
    K_static = float(understeer_gradient(veh.params()))
    assert abs(K - K_static) > 0.05 * abs(K_static)  # the saturating vehicle's gradient has moved


def test_step_steer_past_the_fold_of_an_oversteering_vehicle_is_no_steady_state():
    """The van 10 % shorter (oversteering) at 100 km/h: continuing fsolve in the steering input from
    0.05 deg finds the branch's fold (its largest steady input) below 1 deg, so at 1 deg there is no
    steady state on the branch of the linear one, however the homotopy ends; below the fold the model
    finds the continuation's state."""
    from models.axles import on_tyre_model

    van = light_commercial_vehicle()
    short = on_tyre_model(replace(van, axles=tuple(replace(a, x=0.9 * a.x) for a in van.axles)), "magic_formula")
    V = 100 / 3.6
    z, fold, branch = None, None, []
    for deg in np.arange(0.05, 1.0001, 0.005):  # continuation in the input, warm-started
        r = equations(short, "step_steer", math.radians(deg), V)
        z0 = z if z is not None else [0.0, 0.0]
        sol, _, ier, _ = fsolve(r, z0, xtol=1e-13, full_output=True)
        if ier != 1 or np.max(np.abs(r(sol))) > 1e-9 or (z is not None and abs(sol[1] - z[1]) > 0.05):
            fold = deg
            break
        z = sol
        branch.append((deg, sol))
    assert fold is not None and fold < 1.0  # the branch folds before the study's 1 deg
    o = vehicle_outputs(short, "step_steer", math.radians(1.0), [V])
    assert not o["residual"][0, 0] <= 1e-9  # reported as no steady state (not the root turning the other way)
    deg, want = branch[int(0.8 * len(branch))]  # well below the fold, on the branch
    below = vehicle_outputs(short, "step_steer", math.radians(deg), [V])
    assert below["residual"][0, 0] <= 1e-9
    np.testing.assert_allclose([below["beta"][0, 0], below["yaw_rate"][0, 0]], want, rtol=1e-7, atol=1e-12)


def test_axle_functions_equal_their_python_definitions():
    """``models.axles`` builds each axle quantity once per tyre setup as a casadi Function; called on
    numbers it gives what its Python definition gives (load transfer, twin tyres, two tyre loads)."""
    from models import axles as ax

    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.2, track=2.0)
    setup, p = veh.tyre_setup(), veh.params()
    rng = np.random.default_rng(0)
    for _ in range(10):
        alpha, a_y = ca.DM(rng.uniform(-0.08, 0.08, veh.n_axles)), float(rng.uniform(-4.0, 4.0))
        for f in (ax.axle_forces, ax.side_forces, ax.tyre_utilisation):
            got, want = f(p, setup, alpha, a_y), f.body(p, setup, alpha, a_y)
            for g, w in zip(got if isinstance(got, tuple) else (got,), want if isinstance(want, tuple) else (want,)):
                assert np.allclose(np.array(g, float), np.array(w, float), rtol=1e-13, atol=1e-9)
    assert np.allclose(np.array(ax.small_slip_stiffness(p, setup)).ravel(),
                       [a.tyres * float(a.tyre.cornering_stiffness(a.load / a.tyres)) for a in veh.axles], rtol=1e-13)


def test_the_series_start_is_nearer_the_root_than_the_previous_speed_s_steady_state():
    """Why each speed starts afresh: on the sweep study's grid (200 m, 20-100 km/h in steps of 20 km/h)
    the loaded linear start with one Newton step on the tyres' series is nearer each speed's steady
    state (fsolve's root of the equations written out here) than the previous speed's steady state,
    as it is or scaled by the ratio of the lateral accelerations: a warm start along the speeds would
    need more Newton steps, not fewer."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    series = nonlinear._series_step(setup, "fixed_path")
    args = nonlinear._args(p, setup)
    R, previous = 200.0, None
    for V in np.arange(20, 101, 20) / 3.6:
        r = equations(veh, "fixed_path", R, V)
        delta, beta, _ = nonlinear.loaded_linear_start(p, setup, "fixed_path", R, V)
        start = np.array(series(ca.vertcat(beta, delta), 1.0, *args, V, R)).ravel()
        with warnings.catch_warnings():  # at 20 km/h the start is the root to 1e-9: fsolve sees no progress
            warnings.simplefilter("ignore", RuntimeWarning)
            root = fsolve(r, start, xtol=1e-13)
        assert np.max(np.abs(r(root))) <= 1e-12  # judged by the residual, not fsolve's exit flag
        if previous is not None:
            z, v2 = previous
            nearest = np.linalg.norm(start - root)
            assert nearest < np.linalg.norm(z - root) and nearest < np.linalg.norm(z * V**2 / v2 - root)
        previous = (root, V**2)


N, T, TC = ("newton",), ("chebyshev",), ("chebyshev", "chord")


@pytest.mark.parametrize("R, V_kmh, steps", [(200.0, 20, N), (100.0, 20, N), (200.0, 40, T), (200.0, 60, T), (100.0, 40, T),
                                             (200.0, 80, TC), (100.0, 55, TC), (200.0, 90, TC), (100.0, 64, TC)])
def test_graded_schedule_takes_fewer_steps_far_below_the_friction_and_still_reaches_fsolve_s_root(R, V_kmh, steps):
    """Far below the tyres' friction the series start is near the root: at a_y up to 5 % of mu g one Newton
    step, up to 20 % one Chebyshev step, up to 45 % one Chebyshev and one chord step reach
    1e-12 of M g, at the root fsolve finds of the equilibrium written out here (mu: the file's |PDY1| LMUY)."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    setup, p = veh.tyre_setup(), veh.params()
    V = V_kmh / 3.6
    c = truck_tyre().c
    share = V**2 / R / (abs(c.PDY1) * c.LMUY * G)
    bounds = {N: (0.0, 0.05), T: (0.05, 0.2), TC: (0.2, 0.45)}[steps]
    assert bounds[0] < share <= bounds[1]
    schedule = nonlinear.graded_schedule(setup, V**2 / R)
    assert nonlinear.FAST_SCHEDULES[schedule] == steps
    out = dict(zip(OUTPUTS, model_function(setup, "fixed_path", schedule)(
        p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load, V, R, 1.0, 1.0)))
    assert float(out["residual"]) <= 1e-12 and float(out["existence_margin"]) > 0
    r = equations(veh, "fixed_path", R, V)
    z = [float(out["beta"]), float(out["steer"])]
    np.testing.assert_allclose(z, fsolve(r, z, xtol=1e-13), rtol=1e-9, atol=1e-13)


def test_graded_schedule_is_the_full_fast_schedule_above_45_percent_of_the_friction_and_on_the_two_track_model():
    """The bounds are shares of mu g (the tyres' least friction coefficient); the two-track model has no
    series step, so it keeps its own steps."""
    veh = on_truck_tyres(heavy_passenger_vehicle(), cg_height=1.0)
    c = truck_tyre().c
    mu_g = abs(c.PDY1) * c.LMUY * G
    setup = veh.tyre_setup()
    assert [nonlinear.graded_schedule(setup, s * mu_g) for s in (0.01, 0.05, 0.06, 0.2, 0.21, 0.45, 0.46, 0.9)] == \
        ["fast_newton", "fast_newton", "fast_chebyshev", "fast_chebyshev", "fast_chebyshev_chord",
         "fast_chebyshev_chord", "fast", "fast"]
    assert nonlinear.FAST_SCHEDULES["fast"] is None  # solve_fast's own FAST_STEPS
    assert nonlinear.graded_schedule(replace(setup, model="two_track"), 0.01 * mu_g) == "fast"
