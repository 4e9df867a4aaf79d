"""Preset vehicles of the seed paper, built from public data (``shared/vehicle-data.md``).

The paper's own parameter tables are not public; it states only "typical
parameters" of a light commercial vehicle (2 axles) and of a heavy passenger
vehicle with two steered front axles and a rear tandem (4 axles). The presets
below take every number from a cited public source or say that it is an
estimate.
"""
from __future__ import annotations

import math

from models.vehicle import GRAVITY, Axle, Vehicle, two_axle_loads


def pac2002_cornering_stiffness(fz: float, pky1: float, pky2: float, fnomin: float) -> float:
    """Per-tyre cornering stiffness [N/rad] of a PAC2002 tyre at load fz [N], zero camber::

        K = |PKY1| * FNOMIN * sin(2 atan(Fz / (PKY2 * FNOMIN)))
    """
    return abs(pky1) * fnomin * math.sin(2.0 * math.atan(fz / (pky2 * fnomin)))


def kinematic_steer_gain(x_first: float, x_second: float, x_turn_centre: float) -> float:
    """Steer gain of the second steered axle for a turn centre on the line x = x_turn_centre.

    Small-angle form of tan(delta_2)/tan(delta_1) = (b + c)/(a + c), with a, b
    the axles' distances ahead of the CG and c the turn-centre line behind it.
    """
    return (x_second - x_turn_centre) / (x_first - x_turn_centre)


def light_commercial_vehicle() -> Vehicle:
    """Two-axle light commercial vehicle: the UAZ-452 van of Project Chrono.

    - mass 2321 kg, yaw inertia 2761 kg m^2, CG 1.204 m behind the front axle
      and 1.096 m ahead of the rear (wheelbase 2.300 m): Chrono
      ``src/chrono_models/vehicle/uaz/UAZBUS_Chassis.cpp`` (chassis values).
    - static loads from statics: 10 850 N front, 11 919 N rear.
    - tyre 225/75R16, PAC2002 ``UAZBUS_Pac02Tire.tir``: FNOMIN 4000 N,
      PKY1 -19.797, PKY2 1.7999; two tyres per axle at the static load give
      152.2 kN/rad front and 155.6 kN/rad rear.
    """
    mass, a, b = 2321.0, 1.204, 1.096
    f_front, f_rear = two_axle_loads(mass, a, -b)
    tyre = dict(pky1=-19.797, pky2=1.7999, fnomin=4000.0)
    return Vehicle(
        name="light_commercial_vehicle",
        mass=mass,
        yaw_inertia=2761.0,
        axles=(
            Axle("front", a, 2 * pac2002_cornering_stiffness(f_front / 2, **tyre), f_front, 1.0),
            Axle("rear", -b, 2 * pac2002_cornering_stiffness(f_rear / 2, **tyre), f_rear, 0.0),
        ),
    )


def heavy_passenger_vehicle() -> Vehicle:
    """Four axles: two steered front axles and a rear tandem (26 t, laden).

    - axle spacing 0, -1.93, -5.60, -7.00 m from axle 1: MAN 10t 8x8 of Project
      Chrono (``MAN_10t_Vehicle.cpp``): Ld = 1.93 m, Lt = 1.40 m.
    - mass 26 000 kg (estimate, laden vehicle), every axle carrying 6.5 t:
      the CG then lies midway between the centres of the front pair and the
      tandem, 3.6325 m behind axle 1.
    - yaw inertia 3.0e5 kg m^2: estimate for a 25-30 t heavy bus or coach
      (``vehicle-data.md``: 2.5-3.5e5).
    - tyres 315/80R22.5, PAC2002 truck tyre of Chrono
      (``CityBus_Pac02Tire.tir``: FNOMIN 35 kN, PKY1 -10.289, PKY2 3.3343):
      two single tyres on each front axle, four (twin) tyres on each tandem
      axle, each at its static load: 366.2 and 386.3 kN/rad.
    - steering relation kinematic, turn centre on the tandem's centre line
      (``kinematic_steer_gain``): s_2 = 0.6937 (the MAN steer limits' ratio,
      28.37/39.0 = 0.727, is close).
    """
    mass = 26000.0
    positions = [0.0, -1.93, -5.60, -7.00]
    x_cg = -(positions[0] + positions[1] + positions[2] + positions[3]) / 4
    x = [p + x_cg for p in positions]
    axle_load = mass * GRAVITY / 4
    tyre = dict(pky1=-10.289, pky2=3.3343, fnomin=35000.0)
    c_front = 2 * pac2002_cornering_stiffness(axle_load / 2, **tyre)
    c_rear = 4 * pac2002_cornering_stiffness(axle_load / 4, **tyre)
    s2 = kinematic_steer_gain(x[0], x[1], (x[2] + x[3]) / 2)
    return Vehicle(
        name="heavy_passenger_vehicle",
        mass=mass,
        yaw_inertia=3.0e5,
        axles=(
            Axle("front1", x[0], c_front, axle_load, 1.0),
            Axle("front2", x[1], c_front, axle_load, s2),
            Axle("rear1", x[2], c_rear, axle_load, 0.0),
            Axle("rear2", x[3], c_rear, axle_load, 0.0),
        ),
    )


PRESETS = {
    "light_commercial_vehicle": light_commercial_vehicle,
    "heavy_passenger_vehicle": heavy_passenger_vehicle,
}
