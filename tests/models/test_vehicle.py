"""Vehicle description, static axle loads and the load-sharing rule ``redistribute_loads``."""
import dataclasses

import casadi as ca
import numpy as np
import pytest

from models.vehicle import (
    GRAVITY,
    Axle,
    Vehicle,
    equilibrium_residual,
    load_centre,
    redistribute_loads,
    two_axle_loads,
)


def three_axle():
    return Vehicle(
        mass=12000.0,
        yaw_inertia=6.0e4,
        axles=(
            Axle("front", 2.5, 2.0e5, 4.0e4, 1.0),
            Axle("mid", -1.0, 2.5e5, 4.5e4, 0.0),
            Axle("rear", -2.4, 2.5e5, 3.272e4, 0.0),
        ),
    )


def test_axle_names_count_and_index():
    veh = three_axle()
    assert veh.n_axles == 3
    assert veh.axle_names == ["front", "mid", "rear"]
    assert veh.index("rear") == 2


def test_reference_load_defaults_to_mean_axle_load_or_is_explicit():
    veh = three_axle()
    assert veh.resolved_reference_load == pytest.approx((4.0e4 + 4.5e4 + 3.272e4) / 3, rel=1e-15)
    assert dataclasses.replace(veh, reference_load=5.0e4).resolved_reference_load == 5.0e4


def test_vehicle_is_immutable_and_with_axles_copies():
    """with_axles replaces the named per-axle columns and leaves the rest and the original alone."""
    veh = three_axle()
    with pytest.raises(dataclasses.FrozenInstanceError):
        veh.mass = 1.0
    new = veh.with_axles(steer=[1.0, 0.5, -0.2], load=[1.0, 2.0, 3.0])
    assert [a.steer for a in new.axles] == [1.0, 0.5, -0.2]
    assert [a.load for a in new.axles] == [1.0, 2.0, 3.0]
    assert [a.x for a in new.axles] == [a.x for a in veh.axles]
    assert [a.steer for a in veh.axles] == [1.0, 0.0, 0.0]
    assert new.mass == veh.mass and new.name == veh.name


def test_params_are_casadi_columns_of_the_axle_data():
    veh = three_axle()
    p = veh.params()
    assert p.x.shape == (3, 1)
    np.testing.assert_array_equal(np.array(p.x).ravel(), [2.5, -1.0, -2.4])
    np.testing.assert_array_equal(np.array(p.cornering_stiffness).ravel(), [2.0e5, 2.5e5, 2.5e5])
    np.testing.assert_array_equal(np.array(p.steer).ravel(), [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(np.array(p.load).ravel(), [4.0e4, 4.5e4, 3.272e4])
    assert float(p.mass) == 12000.0 and float(p.yaw_inertia) == 6.0e4
    assert float(p.reference_load) == pytest.approx(veh.resolved_reference_load, rel=1e-15)


def test_to_dict_carries_every_number():
    d = three_axle().to_dict()
    assert d["mass"] == 12000.0 and d["yaw_inertia"] == 6.0e4
    assert d["axles"][1] == {"name": "mid", "x": -1.0, "cornering_stiffness": 2.5e5, "load": 4.5e4, "steer": 0.0,
                             "tyres": 2, "track_width": None, "roll_stiffness_share": None, "tyre": {"model": "linear"},
                             "max_steer_deg": None}
    assert d["cg_height"] == 0.0 and d["body"] is None
    assert d["reference_load"] == pytest.approx(three_axle().resolved_reference_load)


def test_two_axle_loads_by_hand():
    """m = 1000 kg, a = 1.2 m, b = 1.8 m: front m g b/L = 5886 N, rear m g a/L = 3924 N."""
    front, rear = two_axle_loads(1000.0, 1.2, -1.8)
    assert front == pytest.approx(5886.0, rel=1e-14)
    assert rear == pytest.approx(3924.0, rel=1e-14)


def test_equilibrium_residual_and_load_centre():
    """Zero residuals and load centre at the CG for statics; a 1 % extra on the front
    axle gives vertical residual 0.01 * 5886/9810 = 0.006 and pitch 0.01*5886*1.2/(9810*3) = 0.0024."""
    x = [1.2, -1.8]
    loads = [5886.0, 3924.0]
    assert equilibrium_residual(1000.0, x, loads) == pytest.approx((0.0, 0.0), abs=1e-15)
    assert load_centre(x, loads) == pytest.approx(0.0, abs=1e-15)
    vert, pitch = equilibrium_residual(1000.0, x, [5886.0 * 1.01, 3924.0])
    assert vert == pytest.approx(0.006, rel=1e-12)
    assert pitch == pytest.approx(0.0024, rel=1e-12)


def _redistribute(mass, x, load_ref):
    return np.array(redistribute_loads(mass, ca.DM(x), ca.DM(load_ref)), dtype=float).ravel()


@pytest.mark.parametrize("seed", range(5))
def test_redistributed_loads_are_in_vertical_and_pitch_equilibrium(seed):
    """For random axle positions (2 to 5 axles, CG within them): sum F = M g and sum x F = 0."""
    rng = np.random.default_rng(seed)
    n = 2 + seed % 4
    x = np.sort(rng.uniform(-4.0, 4.0, n))[::-1]
    x = x - rng.uniform(x[-1] + 0.3, x[0] - 0.3)  # CG strictly between the end axles
    mass = rng.uniform(1.0e3, 3.0e4)
    load_ref = rng.uniform(0.5, 1.5, n) * mass * GRAVITY / n
    F = _redistribute(mass, x, load_ref)
    assert F.sum() == pytest.approx(mass * GRAVITY, rel=1e-12)
    assert abs(x @ F) < 1e-12 * mass * GRAVITY * np.ptp(x)
    vert, pitch = equilibrium_residual(mass, x, F)
    assert abs(vert) < 1e-12 and abs(pitch) < 1e-12


@pytest.mark.parametrize("seed", range(4))
def test_redistributed_loads_are_the_nearest_in_relative_terms(seed):
    """They minimise sum(((F - F_ref)/F_ref)^2) under the two equilibrium constraints:
    independent check by numpy's minimum-norm least-squares solution for u = F/F_ref - 1."""
    rng = np.random.default_rng(100 + seed)
    n = 3 + seed % 3
    x = np.linspace(3.0, -3.5, n) + rng.normal(0, 0.2, n)
    mass = 2.0e4
    load_ref = rng.uniform(0.6, 1.4, n) * mass * GRAVITY / n
    E = np.vstack([np.ones(n), x])
    r = np.array([mass * GRAVITY, 0.0]) - E @ load_ref
    u = np.linalg.lstsq(E * load_ref, r, rcond=None)[0]
    np.testing.assert_allclose(_redistribute(mass, x, load_ref), load_ref * (1 + u), rtol=1e-10)


def test_loads_already_in_equilibrium_are_returned_unchanged():
    """A 4-axle load set in equilibrium (built so: equal loads with the CG at the mean position)."""
    positions = np.array([0.0, -1.93, -5.60, -7.00])
    x = positions - positions.mean()
    mass = 26000.0
    load_ref = np.full(4, mass * GRAVITY / 4)
    np.testing.assert_allclose(_redistribute(mass, x, load_ref), load_ref, rtol=1e-13)
    # and an unequal set: statically indeterminate, any equilibrium set is kept
    x3 = np.array([2.0, -1.0, -2.0])
    F3 = np.array([3000.0, 2000.0, 2000.0])  # 6000 - 2000 - 4000 = 0
    np.testing.assert_allclose(_redistribute(7000.0 / GRAVITY, x3, F3), F3, rtol=1e-13)


@pytest.mark.parametrize("a, b", [(1.2, 1.8), (1.6, 1.0), (3.9, 3.3)])
def test_redistributed_loads_of_two_axles_are_statics(a, b):
    """Two axles are statically determinate: F_f = m g b/L, F_r = m g a/L whatever the reference."""
    mass = 1800.0
    L = a + b
    F = _redistribute(mass, [a, -b], [7000.0, 9000.0])
    np.testing.assert_allclose(F, [mass * GRAVITY * b / L, mass * GRAVITY * a / L], rtol=1e-13)


def test_redistributed_loads_are_differentiable_in_positions():
    """On SX positions the loads have exact derivatives; check against central differences."""
    x = ca.SX.sym("x", 3)
    load_ref = ca.DM([4.0e4, 4.5e4, 3.272e4])
    F = redistribute_loads(12000.0, x, load_ref)
    f = ca.Function("f", [x], [F, ca.jacobian(F, x)])
    x0 = np.array([2.6, -0.9, -2.5])
    J = np.array(f(x0)[1])
    h = 1e-5
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        fd = (np.array(f(x0 + e)[0]) - np.array(f(x0 - e)[0])).ravel() / (2 * h)
        np.testing.assert_allclose(fd, J[:, j], rtol=1e-6, atol=1e-6 * np.abs(J).max())
