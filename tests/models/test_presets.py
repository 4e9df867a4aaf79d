"""Preset vehicles against the public data of ``shared/vehicle-data.md`` and their own docstrings."""
import math

import numpy as np
import pytest

from models.handling import critical_speed_value, understeer_gradient
from models.presets import (
    PRESETS,
    heavy_passenger_vehicle,
    kinematic_steer_gain,
    light_commercial_vehicle,
    pac2002_cornering_stiffness,
)
from models.single_track import stability_margin
from models.vehicle import GRAVITY, equilibrium_residual

TRUCK_TYRE = dict(pky1=-10.289, pky2=3.3343, fnomin=35000.0)  # CityBus_Pac02Tire.tir
VAN_TYRE = dict(pky1=-19.797, pky2=1.7999, fnomin=4000.0)  # UAZBUS_Pac02Tire.tir


@pytest.mark.parametrize("fz, k_table", [(20e3, 120.0), (25e3, 148.0), (30e3, 174.0), (35e3, 198.0), (40e3, 221.0)])
def test_pac2002_reproduces_vehicle_data_table(fz, k_table):
    """Truck tyre: about 120 / 148 / 174 / 198 / 221 kN/rad at Fz = 20 / 25 / 30 / 35 / 40 kN
    (table rounded to 1 kN/rad)."""
    assert pac2002_cornering_stiffness(fz, **TRUCK_TYRE) / 1e3 == pytest.approx(k_table, abs=0.5)


def test_pac2002_formula_by_hand_at_nominal_load():
    """At Fz = FNOMIN: K = |PKY1| FNOMIN sin(2 atan(1/PKY2)); for the truck tyre
    1/3.3343 = 0.29991, atan = 0.29143, sin(0.58286) = 0.55045, K = 10.289 * 35000 * 0.55045 = 198.2 kN/rad;
    truck tyres give about 0.1 of the load per degree: 198.2e3 * pi/180 / 35e3 = 0.099."""
    k = pac2002_cornering_stiffness(35000.0, **TRUCK_TYRE)
    assert k == pytest.approx(10.289 * 35000.0 * math.sin(2 * math.atan(1 / 3.3343)), rel=1e-14)
    assert k / 1e3 == pytest.approx(198.2, abs=0.05)
    assert k * math.pi / 180 / 35000.0 == pytest.approx(0.1, abs=0.002)


def test_pac2002_sign_of_pky1_is_ignored():
    assert pac2002_cornering_stiffness(3000.0, **VAN_TYRE) == pac2002_cornering_stiffness(
        3000.0, pky1=19.797, pky2=1.7999, fnomin=4000.0
    )


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_presets_are_in_static_equilibrium(name):
    """sum F_N = M g and sum x F_N = 0 about the CG."""
    veh = PRESETS[name]()
    vert, pitch = equilibrium_residual(veh.mass, [a.x for a in veh.axles], [a.load for a in veh.axles])
    assert abs(vert) < 1e-9 and abs(pitch) < 1e-9


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_presets_are_stable_over_the_seed_speed_range(name):
    """The seed's sweeps go up to 100 km/h; both presets are stable there."""
    p = PRESETS[name]().params()
    for kmh in range(5, 101, 5):
        assert float(stability_margin(p, kmh / 3.6)) > 0
    assert critical_speed_value(p) > 100 / 3.6


def test_preset_registry_names_match():
    for name, build in PRESETS.items():
        assert build().name == name


def test_heavy_second_steer_gain_is_kinematic_tan_relation():
    """Turn centre on the tandem's centre line: s_2 = (b + c)/(a + c).

    Axles at 0, -1.93, -5.60, -7.00 m from axle 1, CG at their mean 3.6325 m behind axle 1:
    a = 3.6325, b = 1.7025, c = 6.30 - 3.6325 = 2.6675 m, so s_2 = 4.37 / 6.30 = 0.69365.
    """
    a, b, c = 3.6325, 1.7025, 2.6675
    veh = heavy_passenger_vehicle()
    assert veh.axles[1].steer == pytest.approx((b + c) / (a + c), rel=1e-12)
    assert veh.axles[1].steer == pytest.approx(0.6937, abs=5e-5)
    assert [ax.steer for ax in veh.axles] == pytest.approx([1.0, (b + c) / (a + c), 0.0, 0.0])


def test_kinematic_steer_gain_is_ratio_of_tangents():
    """For a turn centre at lateral distance R on the line x = x_c: tan(delta_i) = (x_i - x_c)/R exactly,
    so the gain equals tan(delta_2)/tan(delta_1) for any R."""
    x1, x2, xc = 3.0, 1.1, -2.4
    for R in [8.0, 20.0, 200.0]:
        d1, d2 = math.atan((x1 - xc) / R), math.atan((x2 - xc) / R)
        assert kinematic_steer_gain(x1, x2, xc) == pytest.approx(math.tan(d2) / math.tan(d1), rel=1e-14)


def test_heavy_passenger_vehicle_matches_its_docstring():
    """26 t, 3.0e5 kg m^2, MAN 10t axle spacing, CG 3.6325 m behind axle 1, 6.5 t per axle,
    two truck tyres per front axle and four per tandem axle at the static load."""
    veh = heavy_passenger_vehicle()
    assert veh.n_axles == 4
    assert veh.mass == 26000.0 and veh.yaw_inertia == 3.0e5
    x = np.array([ax.x for ax in veh.axles])
    np.testing.assert_allclose(x[0] - x, [0.0, 1.93, 5.60, 7.00], atol=1e-12)
    assert x[0] == pytest.approx(3.6325, abs=1e-12)
    for ax in veh.axles:
        assert ax.load == pytest.approx(6500.0 * GRAVITY, rel=1e-14)
    c_front = 2 * pac2002_cornering_stiffness(6500.0 * GRAVITY / 2, **TRUCK_TYRE)
    c_rear = 4 * pac2002_cornering_stiffness(6500.0 * GRAVITY / 4, **TRUCK_TYRE)
    assert [ax.cornering_stiffness for ax in veh.axles] == pytest.approx([c_front, c_front, c_rear, c_rear], rel=1e-14)
    assert c_front / 1e3 == pytest.approx(366.2, abs=0.05)
    assert c_rear / 1e3 == pytest.approx(386.3, abs=0.05)


def test_light_commercial_vehicle_matches_its_docstring():
    """UAZ-452: 2321 kg, 2761 kg m^2, a = 1.204 m, b = 1.096 m (L = 2.300 m); loads 10 850 N front
    and 11 919 N rear (statics: 2321 * 9.81 * 1.096 / 2.3 = 10 849.9, * 1.204 / 2.3 = 11 919.1);
    two 225/75R16 tyres per axle at half the axle load: 152.2 and 155.6 kN/rad; front steered."""
    veh = light_commercial_vehicle()
    front, rear = veh.axles
    assert veh.n_axles == 2
    assert veh.mass == 2321.0 and veh.yaw_inertia == 2761.0
    assert front.x == pytest.approx(1.204) and rear.x == pytest.approx(-1.096)
    assert front.x - rear.x == pytest.approx(2.300, abs=1e-12)
    assert front.load == pytest.approx(2321.0 * 9.81 * 1.096 / 2.3, rel=1e-14)
    assert rear.load == pytest.approx(2321.0 * 9.81 * 1.204 / 2.3, rel=1e-14)
    assert front.load == pytest.approx(10850.0, abs=0.5) and rear.load == pytest.approx(11919.0, abs=0.5)
    assert front.cornering_stiffness / 1e3 == pytest.approx(152.2, abs=0.05)
    assert rear.cornering_stiffness / 1e3 == pytest.approx(155.6, abs=0.05)
    assert front.cornering_stiffness == pytest.approx(2 * pac2002_cornering_stiffness(front.load / 2, **VAN_TYRE), rel=1e-14)
    assert (front.steer, rear.steer) == (1.0, 0.0)


def test_light_commercial_vehicle_slightly_oversteers():
    """With these public numbers C_f a > C_r b, so K = (m/L)(b/C_f - a/C_r) < 0 (mildly oversteering):
    K = (2321/2.3)(1.096/152238 - 1.204/155588) = -5.4e-4 rad s^2/m, critical speed sqrt(-L/K) = 65 m/s."""
    veh = light_commercial_vehicle()
    front, rear = veh.axles
    L = front.x - rear.x
    K = (veh.mass / L) * (-rear.x / front.cornering_stiffness - front.x / rear.cornering_stiffness)
    assert K == pytest.approx(-5.4e-4, abs=0.05e-4)
    p = veh.params()
    assert float(understeer_gradient(p)) == pytest.approx(K, rel=1e-12)
    assert critical_speed_value(p) == pytest.approx(math.sqrt(-L / K), rel=1e-12)


def test_ford_kuga_matches_its_docstring():
    from models.presets import ford_kuga

    v = ford_kuga()
    front, rear = v.axles
    assert v.mass == 1644.0 and v.cg_height == 0.62
    assert front.x - rear.x == pytest.approx(2.690, abs=1e-12)
    assert front.load / (front.load + rear.load) == pytest.approx(0.60, abs=1e-12)
    assert v.yaw_inertia == pytest.approx(1644.0 * front.x * -rear.x, abs=0.5)
    assert front.tyre.saturating.file == "models/tyres/data/car_245_40R18.tir"
