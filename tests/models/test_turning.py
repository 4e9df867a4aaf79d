"""Turning circle, walking-pace turn centre and low-speed swept path against independent truth."""
import math
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from models.kinematics import low_speed_state, vehicle_numbers, vehicle_symbols
from models.presets import nordic_6x2_tag, truck_8x4_laden
from models.turning import (
    centre_angle,
    eu_circle_check,
    geometry_of,
    swept_path,
    swept_width_of,
    turning_circle_of,
    wheel_angle,
)
from models.vehicle import Axle, Body, Vehicle


def two_axle(lock=40.0, L=3.5, a=1.5, T=1.8, W=2.2, fo=0.9, length=5.6, ackermann=1.0, model="single_track"):
    """2 axles, full Ackermann about the rear axle (the reference line is the unsteered rear axle's)."""
    return Vehicle(mass=2000.0, yaw_inertia=3000.0, body=Body(length, W, fo), model=model, kinematics="exact", axles=(
        Axle("front", a, 1.2e5, 1e4, 1.0, track_width=T, max_steer_deg=lock, ackermann=ackermann),
        Axle("rear", a - L, 1.4e5, 1e4, 0.0, track_width=T)))


@pytest.mark.parametrize("model", ["single_track", "two_track"])
@pytest.mark.parametrize("lock, L, T, W, fo", [(40.0, 3.5, 1.8, 2.2, 0.9), (50.0, 5.9, 2.04, 2.55, 2.6),
                                               (30.0, 2.3, 1.45, 1.94, 0.93)])
def test_two_axle_full_ackermann_turning_circle_is_the_closed_form(lock, L, T, W, fo, model):
    """On either model the walking-pace state of full Ackermann about the rear axle slips nowhere: the centre
    is on the rear axle line at R_r = L / tan(lock) + T/2 from its middle."""
    tc = turning_circle_of(two_axle(lock, L, 0.45 * L, T, W, fo, length=L + fo + 1.0, model=model))
    r_rear = L / math.tan(math.radians(lock)) + T / 2
    assert tc.kerb_to_kerb_radius == pytest.approx(math.hypot(r_rear + T / 2, L), rel=1e-12)
    assert tc.wall_to_wall_radius == pytest.approx(math.hypot(r_rear + W / 2, L + fo), rel=1e-12)
    assert tc.inner_radius == pytest.approx(r_rear - W / 2, rel=1e-12)
    assert tc.turn_centre_x == pytest.approx(-(L - 0.45 * L), abs=1e-10)  # on the rear axle line


@pytest.mark.parametrize("model", ["single_track", "two_track"])
@pytest.mark.parametrize("radius", [8.0, 15.0])
def test_two_axle_at_walking_pace_slips_nowhere_and_has_the_geometric_side_slip(radius, model):
    """Front steered to the Ackermann angle of an R circle of the CG: every slip 0, beta = atan(b / sqrt(R^2 - b^2))."""
    v = two_axle(model=model)
    a, b = v.axles[0].x, -v.axles[1].x
    y_c = math.sqrt(radius**2 - b**2)
    delta = math.atan((a + b) / y_c)
    out = low_speed_state(v, delta)
    assert len(out["slip_angles"]) == (4 if model == "two_track" else 2)
    np.testing.assert_allclose(out["slip_angles"], 0.0, atol=1e-8)
    assert out["beta"] == pytest.approx(math.atan(b / math.sqrt(radius**2 - b**2)), abs=1e-10)
    assert out["radius"] == pytest.approx(radius, rel=1e-10)


def _fsolve_centre(vehicle, delta_ref):
    """The walking-pace balance written here on its own: the turn centre (x_c, y_c) in the body frame."""
    x = np.array([a.x for a in vehicle.axles])
    C = np.array([a.cornering_stiffness for a in vehicle.axles])
    delta = np.array([a.steer for a in vehicle.axles]) * delta_ref

    def balance(z):
        x_c, y_c = z
        alpha = np.arctan2(x - x_c, y_c) - delta  # each axle's velocity is perpendicular to its ray from the centre
        fy = -C * alpha * np.cos(delta)
        return [fy.sum() / C.sum(), (x * fy).sum() / (C.sum() * np.ptp(x))]

    unsteered = x[[a.steer == 0 for a in vehicle.axles]]
    start = [unsteered.mean(), (x[0] - unsteered.mean()) / math.tan(delta_ref)]
    z = fsolve(balance, start, xtol=1e-12)
    assert max(abs(r) for r in balance(z)) < 1e-12  # judged by its residual, not its exit flag
    return z


@pytest.mark.parametrize("preset", [truck_8x4_laden, nordic_6x2_tag])
def test_tandem_and_tag_turn_centre_is_fsolves_balance(preset):
    v = preset()
    tc = turning_circle_of(v)
    lock = math.radians(v.axles[0].max_steer_deg)  # parallel steering: the first axle's inner wheel at its lock
    assert tc.steer_input == pytest.approx(lock, rel=1e-12)
    x_c, y_c = _fsolve_centre(v, lock)
    assert tc.turn_centre_x == pytest.approx(x_c, abs=1e-9)
    assert tc.turn_centre_y == pytest.approx(y_c, abs=1e-9)
    # the centre is between the axles, not on an axle line
    assert all(abs(x_c - a.x) > 0.05 for a in v.axles)
    # the radii from that centre, by hand: outer tyres (twins' outer tyre), body corners, inner side
    kerb = max(math.hypot(a.x - x_c, y_c + a.track_width / 2 + (a.twin_spacing or 0) / 2) for a in v.axles)
    b = v.body
    front = v.axles[0].x + b.front_overhang
    wall = max(math.hypot(front - x_c, y_c + b.width / 2), math.hypot(front - b.length - x_c, y_c + b.width / 2))
    assert tc.kerb_to_kerb_radius == pytest.approx(kerb, rel=1e-9)
    assert tc.wall_to_wall_radius == pytest.approx(wall, rel=1e-9)
    assert tc.inner_radius == pytest.approx(y_c - b.width / 2, rel=1e-9)


def _fsolve_two_track_centre(vehicle, delta_ref):
    """The two-track walking-pace balance written here on its own (linear tyres, parallel steering, static
    loads): each tyre's velocity is perpendicular to its ray from the centre (x_c, y_c); a twin's two tyres
    on one hub turn at the hub speed at which their slip forces C_x (u_h - u)/u cancel (C_x = 17.7 F_z);
    the traction T is shared equally by the unsteered axles' tyres. Unknowns (x_c, y_c, T)."""
    tyres = []  # (x, y, road-wheel angle, lateral stiffness, traction share, twin pair id)
    driven = [a for a in vehicle.axles if a.steer == 0]
    for i, a in enumerate(vehicle.axles):
        for side in (1, -1):
            hub = side * a.track_width / 2
            offsets = [-side * a.twin_spacing / 2, side * a.twin_spacing / 2] if a.twin_spacing else [0.0]
            for o in offsets:
                share = 1 / (len(driven) * a.tyres) if a.steer == 0 else 0.0
                k = a.tyres // len(offsets) // 2  # tyres at this position
                tyres.append((a.x, hub + o, a.steer * delta_ref, k * a.cornering_stiffness / a.tyres, k * share,
                              (i, side) if a.twin_spacing else None, a.load / a.tyres))

    def balance(z):
        x_c, y_c, T = z
        fx = fy = yaw = 0.0
        speeds = {}
        for x, y, d, *_, pair, _fz in tyres:
            u = (y_c - y) * math.cos(d) + (x - x_c) * math.sin(d)  # along the wheel, per unit yaw rate
            speeds.setdefault(pair, []).append(u)
        for x, y, d, C, share, pair, fz in tyres:
            alpha = math.atan2(x - x_c, y_c - y) - d
            F = -C * alpha
            X = share * T
            if pair is not None:  # equal loads on the twin's tyres: u_h the harmonic mean of the two
                u1, u2 = speeds[pair]
                u = (y_c - y) * math.cos(d) + (x - x_c) * math.sin(d)
                X += 17.7 * fz * (2 / (1 / u1 + 1 / u2) - u) / u
            fxw, fyw = X * math.cos(d) - F * math.sin(d), X * math.sin(d) + F * math.cos(d)
            fx, fy, yaw = fx + fxw, fy + fyw, yaw + x * fyw - y * fxw
        weight = vehicle.mass * 9.81
        return [fx / weight, fy / weight, yaw / weight]

    unsteered = np.mean([a.x for a in driven])
    z = fsolve(balance, [unsteered, (vehicle.axles[0].x - unsteered) / math.tan(delta_ref), 0.0], xtol=1e-13)
    assert max(abs(r) for r in balance(z)) < 1e-12
    return z[:2]


@pytest.mark.parametrize("preset", [truck_8x4_laden, nordic_6x2_tag])
def test_two_track_tandem_turn_centre_is_fsolves_balance_with_twin_scrub(preset):
    """The turning circle of the two-track model rests on its own walking-pace state: wheels at +-T/2, twins
    at +-s/2 about their hubs with their longitudinal scrub."""
    v = replace(preset(), model="two_track", kinematics="exact")
    tc = turning_circle_of(v)
    x_c, y_c = _fsolve_two_track_centre(v, tc.steer_input)
    assert tc.turn_centre_x == pytest.approx(x_c, abs=1e-8)
    assert tc.turn_centre_y == pytest.approx(y_c, abs=1e-8)
    single = turning_circle_of(preset())
    assert abs(tc.turn_centre_x - single.turn_centre_x) > 1e-4  # the two tracks' balance is not the single's


def test_another_axle_reaching_its_lock_first_sets_the_turning_circle():
    """Twin steer with the second axle steered harder than its lock allows at the first's lock: it limits."""
    v = truck_8x4_laden().with_axles(steer=[1.0, 0.9, 0.0, 0.0])
    tc = turning_circle_of(v)
    assert tc.steer_input == pytest.approx(math.radians(28.37) / 0.9, rel=1e-12)


def test_ackermann_angles_and_their_inverse():
    L, T, delta_c = 3.5, 1.8, 0.5
    r_rear = L / math.tan(delta_c)  # the centre wheel's turn centre on the rear axle line
    inner = float(wheel_angle(delta_c, T / 2, L, 1.0))
    outer = float(wheel_angle(delta_c, -T / 2, L, 1.0))
    assert math.tan(inner) == pytest.approx(L / (r_rear - T / 2), rel=1e-12)
    assert math.tan(outer) == pytest.approx(L / (r_rear + T / 2), rel=1e-12)
    assert float(wheel_angle(delta_c, T / 2, L, 0.0)) == delta_c
    blend = float(wheel_angle(delta_c, T / 2, L, 0.4))
    assert blend == pytest.approx(0.6 * delta_c + 0.4 * inner, rel=1e-12)
    assert float(centre_angle(blend, T / 2, L, 0.4)) == pytest.approx(delta_c, abs=1e-12)


def test_swept_width_on_a_long_arc_is_the_steady_off_tracking():
    """Guide on R: in the steady state the rear axle runs on sqrt(R^2 - l^2) - W/2 + ... so the swept width
    tends to R - sqrt(R^2 - l^2) + W (l: guide ahead of the rear axle); a 90 deg turn stays below it."""
    v = two_axle()
    body = v.body
    l = v.axles[0].x - v.axles[1].x + body.front_overhang
    R = 12.5
    steady = R - math.sqrt(R**2 - l**2) + body.width
    assert swept_width_of(v, turn_deg=180.0) == pytest.approx(steady, abs=1e-3)
    quarter = swept_width_of(v)
    assert body.width < quarter <= steady


def _swept_width_by_sampling(vehicle, R=12.5):
    """The 90 deg turn done separately: scipy's ODE solver for the tractrix, the inner side sampled densely."""
    a0, rear = vehicle.axles[0].x, vehicle.axles[1].x  # 2 axles: the no-slip point is the rear axle
    b = vehicle.body
    l, w2 = a0 + b.front_overhang - rear, b.width / 2
    arc, exit_ = R * math.pi / 2, 6 * l

    def heading(s):
        return min(s, arc) / R

    sol = solve_ivp(lambda s, psi: [math.sin(heading(s) - psi[0]) / l], (0, arc + exit_), [0.0],
                    rtol=1e-11, atol=1e-12, dense_output=True, max_step=0.05)
    widest = 0.0
    side = np.linspace(a0 + b.front_overhang - b.length, a0 + b.front_overhang, 4001) - rear
    for s in np.linspace(0, arc + exit_, 3001):
        th, psi = heading(s), sol.sol(s)[0]
        past = max(s - arc, 0.0)
        px, py = R * math.sin(th), R * (1 - math.cos(th)) + past
        qx = px - (math.cos(psi) * l + math.sin(psi) * w2)
        qy = py - (math.sin(psi) * l - math.cos(psi) * w2)
        x = qx + math.cos(psi) * side - math.sin(psi) * w2
        y = qy + math.sin(psi) * side + math.cos(psi) * w2
        d = np.where(x < 0, y, np.where(y > R, R - x, R - np.hypot(x, y - R)))
        widest = max(widest, float(d.max()))
    return widest


def test_ninety_degree_swept_width_against_an_independent_integration():
    v = two_axle(L=5.0, a=2.0, W=2.5, fo=1.2, length=8.0)
    assert swept_width_of(v) == pytest.approx(_swept_width_by_sampling(v), abs=2e-4)


@pytest.mark.parametrize("vehicle", [two_axle(L=5.0, a=2.0, W=2.5, fo=1.2, length=8.0), truck_8x4_laden(), nordic_6x2_tag()],
                         ids=["two_axle", "truck_8x4", "nordic_6x2"])
def test_the_swept_widths_numbers_are_the_symbolic_swept_paths_to_the_bit(vehicle):
    """The numbers loop the RK4 step (``mapaccum``) instead of copying it 180 times into one graph: the same
    operations, so exactly the number of the unrolled symbolic swept path a design's constraint is built from."""
    g = geometry_of(vehicle)
    p, inputs = vehicle_symbols(vehicle.n_axles)
    for guide, turn in (("front_outer_corner", 90.0), ("outer_steer_tyre", 90.0), ("front_outer_corner", 150.0)):
        graph = ca.Function("swept", inputs, [swept_path(p, g, guide, turn)["swept_width"]])
        assert swept_width_of(vehicle, guide, turn) == float(graph(*vehicle_numbers(vehicle))), (guide, turn)


def test_eu_inner_radius_on_the_12_5_m_circle_is_the_closed_form():
    """Full Ackermann, 2 axles: on the circle whose wall-to-wall radius is 12.5 m the rear axle centre runs at
    R_r = sqrt(12.5^2 - (L + fo)^2) - W/2, so the inner radius is R_r - W/2."""
    v = two_axle()
    eu = eu_circle_check(v)
    L, W, fo = 3.5, 2.2, 0.9
    r_rear = math.sqrt(12.5**2 - (L + fo) ** 2) - W / 2
    assert eu["passes"] and eu["inner_radius_at_12_5m"] == pytest.approx(r_rear - W / 2, abs=1e-9)
    long = two_axle(lock=30.0, L=9.0, a=4.0, length=12.0)
    assert not eu_circle_check(long)["passes"]  # 9 m wheelbase at 30 deg: beyond 12.5 m


def test_the_presets_table_of_the_geometry_page_is_what_the_model_gives():
    """docs/vehicle-geometry.md, "What the presets give": each row against models.turning."""
    from pathlib import Path

    from models.presets import PRESETS

    text = (Path(__file__).resolve().parents[2] / "docs" / "vehicle-geometry.md").read_text()
    table = text.split("What the presets give")[1].split("\n\n")[1]
    rows = [r.strip("|").split("|") for r in table.splitlines()[2:]]
    assert len(rows) == 4
    for name, kerb, wall, inner, swept, tyre_guided, eu in rows:
        v = PRESETS[name.strip().strip("`")]()
        tc = turning_circle_of(v)
        got = (tc.kerb_to_kerb_radius, tc.wall_to_wall_radius, tc.inner_radius, swept_width_of(v),
               swept_width_of(v, "outer_steer_tyre"))
        assert [f"{g:.2f}" for g in got] == [c.strip() for c in (kerb, wall, inner, swept, tyre_guided)], name
        assert eu.strip() == ("passes" if eu_circle_check(v)["passes"] else "fails")
    # the page's remarks on the laden truck and the coach
    assert f"{eu_circle_check(PRESETS['truck_8x4_laden']())['wall_to_wall_radius_at_lock']:.4f}" == "12.5004"
    coach = PRESETS["heavy_passenger_vehicle_unequal"]()
    assert f"{eu_circle_check(coach)['inner_radius_at_12_5m']:.2f}" == "6.26"
    assert "sweeps 12.5004 m" in text and "it is 6.26 m" in text
