"""Exact kinematics of the single-track model, against the balance of forces and moments written
out here as vectors (wheel velocities, rotated tyre forces, centripetal acceleration) and solved
with scipy's fsolve, against closed-form geometry at walking pace, and against finite differences."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import fsolve

from models import kinematics
from models.axles import default_drive_split
from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.route import PARAM_INPUTS, param_args, stations_function
from models.steady_state import OUTPUTS, model_function, vehicle_outputs
from models.tyres import MagicFormula, parse

DATA = Path(__file__).resolve().parents[2] / "models" / "tyres" / "data"
G = 9.81


def exact(vehicle):
    return replace(vehicle, kinematics="exact")


def truck_tyres(vehicle):
    tyre = MagicFormula(parse((DATA / "truck_315_80R22_5.tir").read_text()))
    axles = [replace(a, tyre=tyre, cornering_stiffness=a.tyres * float(tyre.cornering_stiffness(a.load / a.tyres)))
             for a in vehicle.axles]
    return replace(vehicle, axles=tuple(axles))


def axle_force(axle, alpha):
    """The axle's lateral force [N] at slip angle alpha: its linear stiffness or its tyre file (no load transfer)."""
    if isinstance(axle.tyre, MagicFormula):
        return axle.tyres * float(axle.tyre.lateral_force(alpha, axle.load / axle.tyres))
    return -axle.cornering_stiffness * alpha


def reference_state(vehicle, radius, speed, guess):
    """(beta, delta, traction) of the steady turn, from the vector balance solved by fsolve.

    Each axle at (x, 0): its velocity V (cos beta, sin beta) + omega (0, 0, 1) x (x, 0), omega = V / R;
    its slip angle the angle of that velocity less the road-wheel angle; its lateral force turned by
    the wheel angle into vehicle axes, and the traction T on the unsteered axles (shared equally)
    along their wheels; the vehicle's acceleration V^2 / R towards the centre, normal to its velocity.
    At V = 0 a tiny speed stands for the limit (the slip angles depend on the direction alone).
    """
    V = max(speed, 1e-9)
    omega = V / radius
    driven = [a.steer == 0 for a in vehicle.axles]

    def balance(z):
        beta, delta, T = z
        velocity = V * np.array([math.cos(beta), math.sin(beta)])
        force, moment = np.zeros(2), 0.0
        for a, drive in zip(vehicle.axles, driven):
            w = velocity + omega * np.array([0.0, a.x])
            angle = a.steer * delta
            alpha = math.atan2(w[1], w[0]) - angle
            lat, lon = axle_force(a, alpha), (T / sum(driven) if drive else 0.0)
            rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
            f = rot @ np.array([lon, lat])
            force += f
            moment += a.x * f[1]
        accel = V**2 / radius * np.array([-math.sin(beta), math.cos(beta)])
        weight = vehicle.mass * G
        return [*(force - vehicle.mass * accel) / weight, moment / weight]

    z, info, ok, msg = fsolve(balance, guess, xtol=1e-14, full_output=True)
    assert max(abs(np.array(balance(z)))) < 1e-11, msg
    alpha = []
    for a in vehicle.axles:
        w = V * np.array([math.cos(z[0]), math.sin(z[0])]) + omega * np.array([0.0, a.x])
        alpha.append(math.atan2(w[1], w[0]) - a.steer * z[1])
    return z, np.array(alpha)


@pytest.mark.parametrize("radius, speed", [(8.0, 0.0), (8.0, 1.5), (12.0, 7 / 3.6), (50.0, 5.0), (500.0, 10.0)])
@pytest.mark.parametrize("tyres", ["linear", "magic_formula"])
def test_exact_single_track_is_the_vector_balance(radius, speed, tyres):
    vehicle = exact(heavy_passenger_vehicle())
    vehicle = truck_tyres(vehicle) if tyres == "magic_formula" else vehicle
    out = vehicle_outputs(vehicle, "fixed_path", radius, [speed])
    assert out["residual"][0, 0] < 1e-12
    guess = [float(out["beta"][0, 0]), float(out["steer"][0, 0]), 0.0]
    (beta, delta, T), alpha = reference_state(vehicle, radius, speed, guess)
    assert abs(out["beta"][0, 0] - beta) < 1e-9
    assert abs(out["steer"][0, 0] - delta) < 1e-9
    np.testing.assert_allclose(out["slip_angles"][:, 0], alpha, atol=1e-9)
    # the traction rides on the unsteered tandem, half each
    np.testing.assert_allclose(out["longitudinal_forces"][:, 0], [0, 0, T / 2, T / 2], atol=1e-6 * vehicle.mass * G)


def test_single_track_slip_angle_is_the_velocity_s_angle_over_the_range():
    """The single track's exact slip angle, written with atan and a division, is the angle of the axle
    station's velocity (cos(beta), sin(beta) + x kappa) less its wheel angle (numpy's atan2) for every
    beta below 90 deg, on both sides of the turn and of the CG, up to tight curvatures."""
    p = heavy_passenger_vehicle().params()
    x, s = np.array(p.x).ravel(), np.array(p.steer).ravel()
    b, d, k = ca.SX.sym("beta"), ca.SX.sym("delta"), ca.SX.sym("kappa")
    f = ca.Function("alpha", [b, d, k], [kinematics.slip_angles(p, b, d, k, "exact")])
    for beta in np.radians([-89.9, -60.0, -10.0, 0.0, 3.0, 45.0, 89.9]):
        for kappa in (-0.2, -0.01, 0.0, 0.005, 0.125):
            delta = 0.3 * kappa
            hand = np.arctan2(np.sin(beta) + x * kappa, np.cos(beta)) - s * delta
            np.testing.assert_allclose(np.array(f(beta, delta, kappa)).ravel(), hand, rtol=1e-14, atol=1e-15)


def test_large_angles_differ_from_the_small_angle_model():
    """At 8 m the front steer is some 40 deg: exact and small-angle steady states part (the audit's point)."""
    vehicle = heavy_passenger_vehicle()
    small = vehicle_outputs(vehicle, "fixed_path", 8.0, [0.5])
    ex = vehicle_outputs(exact(vehicle), "fixed_path", 8.0, [0.5])
    assert math.degrees(ex["steer"][0, 0]) == pytest.approx(42.7, abs=0.1)
    assert math.degrees(small["steer"][0, 0]) == pytest.approx(46.6, abs=0.1)
    assert abs(ex["slip_angles"][0, 0]) > 2.5 * abs(small["slip_angles"][0, 0])


@pytest.mark.parametrize("tyres", ["linear", "magic_formula"])
def test_small_angle_model_is_the_large_radius_limit(tyres):
    vehicle = heavy_passenger_vehicle()
    vehicle = truck_tyres(vehicle) if tyres == "magic_formula" else vehicle
    for V in (0.0, 10.0, 25.0):
        small = vehicle_outputs(vehicle, "fixed_path", 1e5, [max(V, 1e-3)])
        ex = vehicle_outputs(exact(vehicle), "fixed_path", 1e5, [max(V, 1e-3)])
        for key in ("steer", "beta", "slip_angles", "lateral_forces", "wear"):
            size = np.max(np.abs(small[key]))
            assert np.max(np.abs(ex[key] - small[key])) <= 1e-6 * size, key


@pytest.mark.parametrize("radius", [8.0, 15.0])
def test_kinematic_steering_about_the_rear_axle_slips_no_wheel(radius):
    """A 2-axle vehicle steered for a turn centre on its rear axle line, at walking pace: no slip,
    beta = atan(b / sqrt(R^2 - b^2)) (b: CG to rear axle) and front steer atan(L / sqrt(R^2 - b^2))."""
    vehicle = exact(light_commercial_vehicle())
    a, b = vehicle.axles[0].x, -vehicle.axles[1].x
    out = vehicle_outputs(vehicle, "fixed_path", radius, [0.0])
    np.testing.assert_allclose(out["slip_angles"][:, 0], 0.0, atol=1e-8)
    assert out["beta"][0, 0] == pytest.approx(math.atan(b / math.sqrt(radius**2 - b**2)), abs=1e-10)
    assert out["steer"][0, 0] == pytest.approx(math.atan((a + b) / math.sqrt(radius**2 - b**2)), abs=1e-10)


def test_step_steer_exact_matches_its_circle():
    """Under a fixed steering input the exact steady state drives a circle of radius V / omega; solved as
    a fixed path on that circle it asks for the same steering input."""
    vehicle = exact(heavy_passenger_vehicle())
    V, delta = 3.0, math.radians(30.0)
    step = vehicle_outputs(vehicle, "step_steer", delta, [V])
    assert step["residual"][0, 0] < 1e-12
    path = vehicle_outputs(vehicle, "fixed_path", V / step["yaw_rate"][0, 0], [V])
    assert path["steer"][0, 0] == pytest.approx(delta, abs=1e-9)
    assert path["beta"][0, 0] == pytest.approx(step["beta"][0, 0], abs=1e-9)


def test_route_station_at_standstill_and_its_traction_work():
    """A route station on the exact kinematics is the fixed path's steady state (also at V = 0) and
    its longitudinal friction work is the traction's X^2 / C_x on each drive axle."""
    vehicle = exact(heavy_passenger_vehicle())
    setup = vehicle.tyre_setup()
    n = vehicle.n_axles
    cx = 17.7 * np.array([a.load for a in vehicle.axles])
    drive = np.array([0, 0, 0.5, 0.5])
    f = stations_function(n, 2, setup)
    args = param_args(vehicle.params(), ca.DM(cx), ca.DM(drive), ca.DM([0.5, 0.5, 0, 0]), 0.0)
    assert len(args) == len(PARAM_INPUTS)
    out = dict(zip(f.name_out(), f(*args, ca.DM([[1 / 8, 1 / 12]]), ca.DM([[0.0, 7 / 3.6]]), ca.DM([[0.0, 0.0]]),
                                   ca.DM.zeros(1, 2), ca.DM.zeros(1, 2))))  # flat, level: no crossfall, no grade
    for k, (R, V) in enumerate([(8.0, 0.0), (12.0, 7 / 3.6)]):
        ref = vehicle_outputs(vehicle, "fixed_path", R, [V])
        np.testing.assert_allclose(np.array(out["slip_angles"])[:, k], ref["slip_angles"][:, 0], atol=1e-12)
        fx = ref["longitudinal_forces"][:, 0]
        np.testing.assert_allclose(np.array(out["longitudinal_work"])[:, k], fx**2 / cx, rtol=1e-9, atol=1e-12)
        assert fx[2] > 0  # the steered axles' forces hold the vehicle back: the tandem drives


def test_ackermann_angle_full_and_parallel():
    """Full Ackermann puts the wheel's axis through the turn centre on the reference line; 0 keeps it parallel."""
    delta_c, y, arm = 0.4, 0.9, 4.0
    full = float(kinematics.ackermann_angle(delta_c, y, arm, 1.0))
    turn_centre_y = arm / math.tan(delta_c)  # the centre wheel's axis meets the reference line here
    assert math.tan(full) == pytest.approx(arm / (turn_centre_y - y), rel=1e-12)
    assert float(kinematics.ackermann_angle(delta_c, y, arm, 0.0)) == pytest.approx(delta_c)
    half = float(kinematics.ackermann_angle(delta_c, y, arm, 0.5))
    assert half == pytest.approx((delta_c + full) / 2)


@pytest.mark.parametrize("tyres", ["linear", "magic_formula"])
def test_derivatives_through_the_exact_model(tyres):
    """d(wear)/d(steer gain, x, stiffness) of the exact steady state against central differences."""
    vehicle = exact(heavy_passenger_vehicle())
    vehicle = truck_tyres(vehicle) if tyres == "magic_formula" else vehicle
    f = model_function(vehicle.tyre_setup(), "fixed_path")
    p = vehicle.params()
    base = [p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load]
    R, V = 12.0, 2.0
    s = ca.SX.sym("s", 4)
    x = ca.SX.sym("x", 4)
    wear = f(x, base[1], s, *base[3:], V, R, 1.0, 1.0)[OUTPUTS.index("wear")]
    total = ca.Function("total", [x, s], [ca.sum1(wear)])
    grad = ca.Function("grad", [x, s], [ca.jacobian(ca.sum1(wear), ca.vertcat(x, s))])
    x0, s0 = np.array(p.x).ravel(), np.array(p.steer).ravel()
    g = np.array(grad(x0, s0)).ravel()
    h = 1e-6
    for j in range(8):
        e = np.zeros(8)
        e[j] = h
        fd = (float(total(x0 + e[:4], s0 + e[4:])) - float(total(x0 - e[:4], s0 - e[4:]))) / (2 * h)
        assert g[j] == pytest.approx(fd, rel=1e-5, abs=1e-6 * abs(float(total(x0, s0))))


# ---------------------------------------------------------------- the two-track model
def two_track(vehicle, track=None, **axle_keys):
    axles = []
    for i, a in enumerate(vehicle.axles):
        keys = {k: v[i] for k, v in axle_keys.items()}
        axles.append(replace(a, track_width=track if track is not None else a.track_width, **keys))
    return replace(vehicle, kinematics="exact", model="two_track", axles=tuple(axles))


@pytest.mark.parametrize("radius", [8.0, 15.0])
def test_full_ackermann_about_the_rear_axle_slips_no_wheel(radius):
    """Every wheel of a 2-axle vehicle with full Ackermann steering about its rear axle rolls without slip at
    walking pace: its heading is normal to the line to the turn centre (-b, sqrt(R^2 - b^2))."""
    vehicle = two_track(light_commercial_vehicle(), track=1.45, ackermann=[1.0, 0.0])
    b = -vehicle.axles[1].x
    out = vehicle_outputs(vehicle, "fixed_path", radius, [0.0])
    assert out["residual"][0, 0] < 1e-13
    assert out["wheel_slip_angles"].shape == (4, 1)
    np.testing.assert_allclose(out["wheel_slip_angles"][:, 0], 0.0, atol=1e-8)
    assert out["beta"][0, 0] == pytest.approx(math.atan(b / math.sqrt(radius**2 - b**2)), abs=1e-10)
    # parallel steering of the same vehicle does slip its front wheels
    parallel = vehicle_outputs(two_track(light_commercial_vehicle(), track=1.45), "fixed_path", radius, [0.0])
    assert np.max(np.abs(parallel["wheel_slip_angles"][:2, 0])) > 1e-3


@pytest.mark.parametrize("tyres", ["linear", "magic_formula"])
@pytest.mark.parametrize("radius, speed", [(8.0, 0.0), (12.0, 7 / 3.6), (60.0, 12.0)])
def test_two_track_with_a_tiny_track_is_the_single_track(tyres, radius, speed):
    single = exact(heavy_passenger_vehicle())
    single = truck_tyres(single) if tyres == "magic_formula" else single
    tiny = two_track(single, track=0.002, twin_spacing=[None] * single.n_axles)  # twins merged at their hub too
    a = vehicle_outputs(single, "fixed_path", radius, [speed])
    b = vehicle_outputs(tiny, "fixed_path", radius, [speed])
    for key in ("steer", "beta", "slip_angles", "lateral_forces", "wear", "longitudinal_forces"):
        size = np.max(np.abs(a[key]))
        assert np.max(np.abs(b[key] - a[key])) <= 1e-6 * size, key


def test_twin_scrub_formula_by_hand():
    """Two tyres of equal load on path radii R1 < R2 on one hub: slips -+(R2 - R1)/(R1 + R2), forces that
    cancel, and work C_x sigma^2 u each."""
    fz, r1, r2, rc = 20000.0, 6.0, 6.35, 7.0
    x_in, x_out, w_in, w_out = (float(v) for v in kinematics.twin_scrub(r1 / rc, r2 / rc, fz, fz))
    cx = 17.7 * fz
    sigma = (r2 - r1) / (r1 + r2)
    assert x_in == pytest.approx(cx * sigma) and x_out == pytest.approx(-cx * sigma)
    assert w_in + w_out == pytest.approx(cx * sigma**2 * (r1 + r2) / rc)


def test_twin_scrub_of_one_axle_on_a_circle_by_hand():
    """A rear twin axle of a 2-axle vehicle (full Ackermann about it, walking pace, tyres stiff enough that
    the lateral forces that balance the scrub's couple need no slip to speak of) on a circle of radius R: each
    twin's tyres run on the turn
    centre's radii R_r - y, so the axle's scrub per metre of the CG's path is the sum over its two sides of
    C_x s^2 / ((R_in + R_out) R), C_x = 17.7 F_N / 4."""
    base = light_commercial_vehicle()
    stiff = base.with_axles(cornering_stiffness=[1e10, 1e10])
    stiff = replace(stiff, axles=(replace(stiff.axles[0], tyre=None), replace(stiff.axles[1], tyre=None, tyres=4)))
    track, s, R = 1.6, 0.3, 8.0
    vehicle = two_track(stiff, track=track, ackermann=[1.0, 0.0], twin_spacing=[None, s])
    out = vehicle_outputs(vehicle, "fixed_path", R, [0.0])
    assert out["residual"][0, 0] < 1e-9  # of M g, on tyres of 1e10 N/rad
    assert np.max(np.abs(out["wheel_slip_angles"])) < 1e-6
    b = -vehicle.axles[1].x
    r_rear = math.sqrt(R**2 - b**2)
    cx = 17.7 * vehicle.axles[1].load / 4
    hand = 0.0
    for y_hub in (track / 2, -track / 2):
        r_in, r_out = sorted((r_rear - (y_hub - s / 2), r_rear - (y_hub + s / 2)))
        hand += cx * s**2 / ((r_in + r_out) * R)
    assert out["scrub_work"][1, 0] == pytest.approx(hand, rel=1e-6)
    assert out["scrub_work"][0, 0] == 0.0
    # the scrub's couple resists the turn: lateral forces balance it, and the traction their drag
    assert out["longitudinal_work"][1, 0] > out["scrub_work"][1, 0]


def test_two_track_on_the_roll_model_past_a_wheel_lift():
    """The real-vehicle preset on the static roll model: its rear tandem's inner wheels lift at 4.04 m/s^2,
    long before the rollover threshold. Past that lift the two-track steady state stays a steady state.
    Linear tyres carry -C alpha whatever their load, so with the twins merged at their hub (no scrub) the
    roll model's steady state is the rigid body's; with twin spacing the lifted inner twins scrub nothing,
    so the axle scrubs less than on the rigid body, whose inner twins on the tighter radius still carry load."""
    from models import nonlinear, roll
    from models.presets import truck_8x4_laden

    base = truck_8x4_laden()
    srt = roll.rollover([a.load for a in base.axles], base.mass, base.roll_setup())
    radius, a_y = 12.0, 4.3
    assert srt.lift_acceleration[0] < a_y < srt.lateral_acceleration
    speed = math.sqrt(a_y * radius)
    out = {}
    for spacing in (None, 0.35):
        for transfer in ("rigid", "roll"):
            vehicle = two_track(replace(base, load_transfer=transfer),
                                twin_spacing=[spacing if a.tyres == 4 else None for a in base.axles])
            out[spacing, transfer] = vehicle_outputs(vehicle, "fixed_path", radius, [speed])
            assert out[spacing, transfer]["residual"][0, 0] < 1e-12
            limit = nonlinear.friction_limit(vehicle, radius)
            assert limit["reason"] == "friction" and math.isfinite(limit["lateral_acceleration"])
    for key in ("steer", "beta", "slip_angles", "lateral_forces"):
        np.testing.assert_allclose(out[None, "roll"][key], out[None, "rigid"][key], rtol=1e-12, atol=0, err_msg=key)
    rigid, rolled = out[0.35, "rigid"]["scrub_work"][2:, 0], out[0.35, "roll"]["scrub_work"][2:, 0]
    assert np.all(np.isfinite(rolled)) and np.all(0 < rolled) and np.all(rolled < rigid)


@pytest.mark.parametrize("tyres", ["linear", "magic_formula"])
def test_derivatives_through_the_two_track_model(tyres):
    """d(wear + scrub)/d(x, steer gain, Ackermann fraction, twin spacing) of the two-track steady state
    against central differences."""
    vehicle = heavy_passenger_vehicle()
    vehicle = truck_tyres(vehicle) if tyres == "magic_formula" else vehicle
    vehicle = two_track(replace(vehicle, cg_height=1.0), track=2.0, ackermann=[1.0, 0.5, 0.0, 0.0],
                        twin_spacing=[None, None, 0.35, 0.35])
    f = model_function(vehicle.tyre_setup(), "fixed_path")
    p = vehicle.params()
    base = [p.x, p.cornering_stiffness, p.steer, p.load, p.mass, p.yaw_inertia, p.reference_load]
    v = ca.SX.sym("v", 16)  # x, steer gains, Ackermann fractions, twin spacings
    res = f(v[:4], base[1], v[4:8], *base[3:], 3.0, 15.0, 1.0, 1.0, v[8:12], v[12:])
    value = ca.sum1(res[OUTPUTS.index("wear")]) + ca.sum1(res[OUTPUTS.index("longitudinal_work")])
    total = ca.Function("total", [v], [value])
    grad = ca.Function("grad", [v], [ca.jacobian(value, v)])
    setup = vehicle.tyre_setup()
    v0 = np.concatenate([np.array(p.x).ravel(), np.array(p.steer).ravel(), setup.ackermann, setup.twin_spacing])
    g = np.array(grad(v0)).ravel()
    h = 1e-6
    for j in [0, 1, 2, 3, 4, 5, 8, 9, 14, 15]:  # the columns that act (gains of the unsteered axles do not)
        e = np.zeros(16)
        e[j] = h
        fd = (float(total(v0 + e)) - float(total(v0 - e))) / (2 * h)
        assert g[j] == pytest.approx(fd, rel=1e-5, abs=1e-6 * abs(float(total(v0)))), j
        assert g[j] != 0.0, j


@pytest.mark.parametrize("model", ["single_track", "two_track"])
def test_low_speed_state_is_the_standstill_circle(model):
    """Under a steering input at walking pace the vehicle drives the circle whose fixed-path steady state at
    V = 0 asks for that input; with full Ackermann about the rear axle its radius is the closed form's."""
    vehicle = light_commercial_vehicle()
    vehicle = two_track(vehicle, track=1.45, ackermann=[1.0, 0.0]) if model == "two_track" else exact(vehicle)
    delta = math.radians(35.0)
    st = kinematics.low_speed_state(vehicle, delta)
    assert st["residual"] < 1e-13
    path = vehicle_outputs(vehicle, "fixed_path", st["radius"], [0.0])
    assert path["steer"][0, 0] == pytest.approx(delta, abs=1e-10)
    assert path["beta"][0, 0] == pytest.approx(st["beta"], abs=1e-10)
    L, b = vehicle.axles[0].x - vehicle.axles[1].x, -vehicle.axles[1].x
    assert st["radius"] == pytest.approx(math.hypot(L / math.tan(delta), b), rel=1e-10)  # the CG's radius
    np.testing.assert_allclose(st["slip_angles"], 0.0, atol=1e-9)


@pytest.mark.parametrize("preset", ["truck_8x4_laden", "truck_8x4_unladen", "heavy_passenger_vehicle_unequal", "nordic_6x2_tag"])
def test_linear_exact_route_stations_converge_at_tight_radii(preset):
    """The route stations' Newton (linear tyres, exact kinematics) holds its residual below 1e-12 of M g down
    to a 6.5 m radius at standstill, and its solution is the fixed path's."""
    from models.presets import PRESETS

    vehicle = exact(PRESETS[preset]())
    n = vehicle.n_axles
    f = stations_function(n, 3, vehicle.tyre_setup())
    loads = np.array([a.load for a in vehicle.axles])
    args = param_args(vehicle.params(), ca.DM(17.7 * loads), ca.DM(default_drive_split(vehicle)),
                      ca.DM(loads / loads.sum()), 0.0)
    kappa, speed = [1 / 6.5, 1 / 8.0, 1 / 12.0], [0.0, 1.0, 3.0]
    flat = ca.DM.zeros(1, 3)  # no acceleration, crossfall or grade
    out = dict(zip(f.name_out(), f(*args, ca.DM([kappa]), ca.DM([speed]), flat, flat, flat)))
    assert np.max(np.array(out["residual"])) < 1e-12
    for k in range(3):
        ref = vehicle_outputs(vehicle, "fixed_path", 1 / kappa[k], [speed[k]])
        assert float(np.array(out["steer"])[0, k]) == pytest.approx(ref["steer"][0, 0], abs=1e-10)
