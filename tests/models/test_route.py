"""Route stations: each a fixed-path steady state on its curvature, integrated over distance."""
import casadi as ca
import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle, light_commercial_vehicle
from models.route import (
    curvature_steady_state,
    param_args,
    route_function,
    stations_from_segments,
    stations_function,
)
from models.single_track import steady_state_path
from models.steady_state import evaluate
from models.vehicle import GRAVITY

VEH = heavy_passenger_vehicle()
N_AX = VEH.n_axles
CX = np.array([2.0e6, 2.0e6, 4.0e6, 4.0e6])  # N per unit slip
DRIVE = np.array([0.0, 0.0, 0.5, 0.5])
BRAKE = np.array([0.3, 0.3, 0.2, 0.2])


def FLAT(n):
    """Crossfall and grade rows of a flat, level road."""
    return np.zeros((1, n)), np.zeros((1, n))


def args(veh=VEH, rolling=0.0):
    return param_args(veh.params(), ca.DM(CX), ca.DM(DRIVE), ca.DM(BRAKE), rolling)


@pytest.mark.parametrize("speed,radius", [(5.0, 30.0), (20.0, 200.0), (27.0, -500.0)])
def test_curvature_form_equals_the_radius_form(speed, radius):
    p = VEH.params()
    d1, b1, _ = curvature_steady_state(p, 1.0 / radius, speed)
    d2, b2, _ = steady_state_path(p, speed, radius)
    assert float(d1) == pytest.approx(float(d2), rel=1e-12)
    assert float(b1) == pytest.approx(float(b2), rel=1e-12)


def test_walking_pace_is_pure_kinematics_and_a_straight_wears_nothing():
    p = VEH.params()
    _, _, alpha = curvature_steady_state(p, 1.0 / 15.0, 0.0)
    alpha = np.array(alpha).ravel()
    C = np.array([a.cornering_stiffness for a in VEH.axles])
    x = np.array([a.x for a in VEH.axles])
    assert np.all(np.isfinite(alpha)) and np.abs(alpha).max() > 1e-3  # a tandem scrubs at V = 0
    # no lateral acceleration: the tyre forces balance in force and moment
    assert abs(C @ alpha) < 1e-9 * C.sum() * np.abs(alpha).max()
    assert abs((C * x) @ alpha) < 1e-9 * (C * np.abs(x)).sum() * np.abs(alpha).max()
    _, _, straight = curvature_steady_state(p, 0.0, 0.0)
    assert np.all(np.array(straight) == 0)


def test_segment_route_is_the_steady_states_summed_by_hand():
    segs = [(120.0, 50.0, 30.0), (300.0, None, 60.0), (80.0, -25.0, 20.0), (200.0, 400.0, 80.0)]
    lengths = [s[0] for s in segs]
    curv = [0.0 if s[1] is None else 1.0 / s[1] for s in segs]
    speeds = [s[2] / 3.6 for s in segs]
    s, ds, k, v = stations_from_segments(lengths, curv, speeds, step=7.0)
    assert ds.sum() == pytest.approx(sum(lengths))
    F = route_function(N_AX, len(s))
    lateral, longitudinal, wear = (np.array(o).ravel() for o in F(*args(), k[None], v[None], np.zeros((1, len(s))), *FLAT(len(s)), ds[None]))
    hand = np.zeros(N_AX)
    hand_work = np.zeros(N_AX)
    C = np.array([a.cornering_stiffness for a in VEH.axles])
    for length, radius, kmh in segs:
        if radius is None:
            continue
        out = evaluate(VEH.params(), "fixed_path", radius, [kmh / 3.6])
        hand += np.array(out["wear"]).ravel() * length
        hand_work += C * np.array(out["slip_angles"]).ravel() ** 2 * length
    np.testing.assert_allclose(wear, hand, rtol=1e-10)
    np.testing.assert_allclose(lateral, hand_work, rtol=1e-10)
    assert np.all(longitudinal == 0)


def test_constant_acceleration_longitudinal_work_by_hand():
    """Eq. 5 with a linear slip stiffness: W = F_i * (F_i / C_x,i) * S on each driven/braked axle."""
    n = 50
    length = 100.0
    ds = np.full(n, length / n)
    k = np.zeros(n)
    v = np.linspace(1, 10, n)
    rolling = 0.007
    for a_x, split in ((0.8, DRIVE), (-1.5, BRAKE)):
        F = route_function(N_AX, n)
        _, longitudinal, _ = (np.array(o).ravel() for o in F(*args(rolling=rolling), k[None], v[None], np.full((1, n), a_x), *FLAT(n), ds[None]))
        force = VEH.mass * a_x + rolling * VEH.mass * GRAVITY
        fi = split * force
        np.testing.assert_allclose(longitudinal, fi * (fi / CX) * length, rtol=1e-12)


def test_station_outputs_per_station_match_the_steady_state_model():
    veh = light_commercial_vehicle()
    cx, split = ca.DM([1e5, 1e5]), ca.DM([0.5, 0.5])
    a = param_args(veh.params(), cx, split, split, 0.0)
    speeds = np.array([3.0, 10.0, 25.0])
    radius = 80.0
    out = stations_function(2, 3)(*a, np.full((1, 3), 1 / radius), speeds[None], np.zeros((1, 3)), *FLAT(3))
    ref = evaluate(veh.params(), "fixed_path", radius, list(speeds))
    names = stations_function(2, 3).name_out()
    got = dict(zip(names, out))
    for key in ("steer", "beta", "slip_angles", "lateral_forces", "wear"):
        np.testing.assert_allclose(np.array(got[key]), np.array(ref[key]), rtol=1e-10, err_msg=key)


# ---------------------------------------------------------------- saturating tyres (models.tyres, models.nonlinear)
def on_truck_tyres(vehicle):
    from dataclasses import replace
    from pathlib import Path

    from models.tyres import MagicFormula, parse

    tyre = MagicFormula(parse((Path(__file__).resolve().parents[2] / "models" / "tyres" / "data" / "truck_315_80R22_5.tir").read_text()))
    axles = []
    for a in vehicle.axles:
        n = 2 if a.steer != 0 else 4
        axles.append(replace(a, tyre=tyre, tyres=n, cornering_stiffness=n * float(tyre.cornering_stiffness(a.load / n))))
    return replace(vehicle, axles=tuple(axles))


def test_saturating_stations_equal_the_nonlinear_steady_state():
    """Magic Formula truck tyres: each station equals models.steady_state's Newton solution on the same circle."""
    from models.steady_state import vehicle_outputs

    veh = on_truck_tyres(VEH)
    setup = veh.tyre_setup()
    assert not setup.all_linear
    radius, speeds = 60.0, np.array([5.0, 12.0, 16.0])  # up to 4.3 m/s^2: well into the tyres' nonlinear range
    f = stations_function(N_AX, len(speeds), setup)
    out = dict(zip(f.name_out(), f(*args(veh), np.full((1, 3), 1 / radius), speeds[None], np.zeros((1, 3)), *FLAT(3))))
    ref = vehicle_outputs(veh, "fixed_path", radius, list(speeds))
    np.testing.assert_allclose(np.array(out["slip_angles"]), ref["slip_angles"], rtol=1e-9)
    np.testing.assert_allclose(np.array(out["wear"]), ref["wear"], rtol=1e-9)
    assert np.array(out["residual"]).max() < 1e-12
    lin = stations_function(N_AX, len(speeds))(*args(veh), np.full((1, 3), 1 / radius), speeds[None], np.zeros((1, 3)), *FLAT(3))
    # and the tyres do saturate: at 16 m/s the linear model's slip angles are smaller
    assert np.abs(np.array(out["slip_angles"])[:, -1]).sum() > 1.05 * np.abs(np.array(lin[2])[:, -1]).sum()


def test_saturating_route_at_walking_pace_and_on_straights():
    veh = on_truck_tyres(VEH)
    setup = veh.tyre_setup()
    k = np.array([[1 / 15.0, 0.0, 1 / 15.0]])
    v = np.array([[0.0, 10.0, 0.5]])
    f = stations_function(N_AX, 3, setup)
    out = dict(zip(f.name_out(), f(*args(veh), k, v, np.zeros((1, 3)), *FLAT(3))))
    alpha = np.array(out["slip_angles"])
    assert np.all(np.isfinite(alpha)) and np.all(alpha[:, 1] == 0)
    # at V = 0 the tandem scrubs (3 deg, in the tyres' nonlinear range) and the saturated forces balance
    force = np.array(out["lateral_forces"])[:, 0]
    x = np.array([a.x for a in veh.axles])
    assert np.abs(alpha[:, 0]).max() > 0.03
    assert abs(force.sum()) < 1e-9 * np.abs(force).sum()
    assert abs(x @ force) < 1e-9 * np.abs(x * force).sum()
    F = route_function(N_AX, 3, setup)
    totals = F(*args(veh), k, v, np.zeros((1, 3)), *FLAT(3), np.ones((1, 3)))
    np.testing.assert_allclose(np.array(totals[2]).ravel(), np.array(out["wear"]).sum(axis=1), rtol=1e-12)
