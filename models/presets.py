"""Preset vehicles of the seed paper, built from public data (``shared/vehicle-data.md``).

The paper's own parameter tables are not public; it states only "typical
parameters" of a light commercial vehicle (2 axles) and of a heavy passenger
vehicle with two steered front axles and a rear tandem (4 axles). The presets
below take every number from a cited public source or say that it is an
estimate.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from models.axles import linearised
from models.tyres.data import CAR_245_40R18, TRUCK_315_80R22_5, VAN_225_75R16, shipped
from models.vehicle import GRAVITY, Axle, Body, Vehicle, load_centre, two_axle_loads

TRACK_SINGLE = 2.04  # m, front track of a heavy truck/bus on 315/80R22.5 singles (estimate; EU width limit 2.55 m)
TRACK_TWIN = 1.82  # m, centre-to-centre of a twin-tyre pair's two sides (estimate)
TWIN_SPACING = 0.35  # m between the two tyres of a 315/80R22.5 twin (estimate: 0.315 m section width plus the gap)
LOCK_MAN_1 = 39.0  # deg, inner wheel of axle 1: MAN 10t of Project Chrono (MAN_5t_RotaryArm.cpp)
LOCK_MAN_2 = 28.37  # deg, inner wheel of axle 2: MAN 10t of Project Chrono (MAN_10t_RotaryArm2.cpp)
LOCK_COACH_1 = 50.0  # deg (estimate: buses lock their inner front wheel at 45-55 deg)
LOCK_COACH_2 = 36.35  # deg (estimate: 50 deg times the MAN 10t's ratio of axle-2 to axle-1 limits, 28.37/39.0)
LOCK_TRUCK_FRONT = 45.0  # deg (estimate: trucks and buses lock their inner front wheel at 45-55 deg)
LOCK_TAG = 20.0  # deg (estimate: a steered tag axle turns far less than the front axle; 15-25 deg)
LOCK_VAN = 38.0  # deg (estimate for a light commercial vehicle's inner front wheel, 35-40 deg)
BODY_WIDTH = 2.55  # m: the EU maximum width of a motor vehicle (Council Directive 96/53/EC, Annex I, 1.2)
# Bodies [m]: length, width, front overhang ahead of axle 1 (each an estimate; the width the EU limit)
BODY_8X4 = Body(10.0, BODY_WIDTH, 1.45)  # estimate: 8x4 cab-over rigid (tipper, mixer), 1.55 m rear overhang
BODY_COACH = Body(12.0, BODY_WIDTH, 2.5)  # estimate: twin-steer coach body on the 7.0 m axle spread, 2.5 m rear overhang
BODY_6X2 = Body(10.0, BODY_WIDTH, 1.45)  # estimate: 6x2 rigid with a 3.3 m rear overhang behind the tag axle
# The paper's presets have no body (their reports stay as the paper's were built); a study gives one:
BODY_VAN = Body(4.36, 1.94, 0.93)  # estimate: UAZ-452 class van, 2.30 m wheelbase (not attached to the preset)

# Static roll model (models.roll) of the real-vehicle presets: stated estimates, no public axle data.
# Roll stiffness of a beam axle K = k s^2 / 2 (k the spring rate per side, s the spring spacing)
# plus its anti-roll bar or the auxiliary roll stiffness of its springs and bushes.
ROLL_STEER = dict(
    roll_stiffness=3.0e5,  # N m/rad: parabolic leaf springs k = 300 kN/m per side at s = 0.9 m (1.2e5) + anti-roll bar 1.8e5 (estimate)
    roll_centre_height=0.60,  # m: a leaf-sprung beam axle's roll centre near its spring seats (estimate)
    unsprung_mass=700.0,  # kg: beam, hubs, brakes, steering arms and two 315/80R22.5 wheels (estimate)
)
ROLL_DRIVE = dict(
    roll_stiffness=8.0e5,  # N m/rad: tandem drive axle, k = 600 kN/m per side at s = 1.0 m (3.0e5) + auxiliary roll stiffness 5.0e5 (estimate)
    roll_centre_height=0.90,  # m: trailing-arm/leaf tandem, roll centre near the axle's upper links (estimate)
    unsprung_mass=1200.0,  # kg: drive axle with differential, hubs, brakes and four twin wheels (estimate)
)
ROLL_TAG = dict(
    roll_stiffness=4.0e5,  # N m/rad: air-sprung steered tag axle with a stabiliser (estimate)
    roll_centre_height=0.80,  # m (estimate)
    unsprung_mass=600.0,  # kg: axle, hubs, brakes and two single wheels (estimate)
)
ROLL_COACH_FRONT = dict(
    roll_stiffness=2.5e5,  # N m/rad: air-sprung coach steer axle with an anti-roll bar (estimate; softer than a truck's)
    roll_centre_height=0.70,  # m (estimate)
    unsprung_mass=650.0,  # kg (estimate)
)
ROLL_COACH_REAR = dict(
    roll_stiffness=5.5e5,  # N m/rad: air-sprung tandem axle with a stabiliser (estimate)
    roll_centre_height=0.90,  # m (estimate)
    unsprung_mass=1100.0,  # kg: axle, hubs, brakes and four twin wheels (estimate)
)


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
    - tyres: linear, linearised from the shipped ``van_225_75R16.tir`` at each
      static load (its Magic Formula is the saturating twin, ``tyre_model:
      magic_formula``). Friction check: mu = the file's PDY1 * LMUY = 1.0 (an
      estimate for a dry road; the Chrono file's own PDY1), so a study that asks
      more than about mu*g = 9.8 m/s^2 is refused when it loads.
    - track width 1.45 m (estimate for the UAZ-452 class); CG height 0: the
      paper neglects load transfer.
    - front lock 38 deg at the inner wheel (estimate, ``LOCK_VAN``); no body (the
      paper's preset; ``BODY_VAN`` is an estimate a study may give as ``vehicle.body``).
    """
    mass, a, b = 2321.0, 1.204, 1.096
    f_front, f_rear = two_axle_loads(mass, a, -b)
    tyre = dict(pky1=-19.797, pky2=1.7999, fnomin=4000.0)
    mf = shipped(VAN_225_75R16)
    return Vehicle(
        name="light_commercial_vehicle",
        mass=mass,
        yaw_inertia=2761.0,
        axles=(
            Axle("front", a, 2 * pac2002_cornering_stiffness(f_front / 2, **tyre), f_front, 1.0,
                 tyres=2, track_width=1.45, tyre=linearised(mf, f_front, 2), max_steer_deg=LOCK_VAN),
            Axle("rear", -b, 2 * pac2002_cornering_stiffness(f_rear / 2, **tyre), f_rear, 0.0,
                 tyres=2, track_width=1.45, tyre=linearised(mf, f_rear, 2)),
        ),
    )


def heavy_passenger_vehicle() -> Vehicle:
    """Four axles: two steered front axles and a rear tandem (26 t), every axle at 6.5 t.

    The paper's linear model: tyres linearised from the shipped truck file,
    no load transfer (CG height 0), as the paper; ``tyre_model: magic_formula``
    puts it on the file's formula. Friction check: mu = the file's PDY1 *
    LMUY = 0.73957 (the 315/80R22.5 PAC2002 file of Chrono, ``CityBus_Pac02Tire.tir``),
    so mu*g = 7.26 m/s^2: 100 km/h on a 100 m circle (7.7 m/s^2) is refused
    when the study loads, and an optimum keeps a margin below it.

    PURPOSE: the paper's idealisation (the paper figures, ``studies/paper/``,
    and the equal-load search and sweep studies) and the
    demonstration of the equal-load theorem (docs/theorem.md): with equal loads
    and equal tandem stiffnesses, kinematic steering minimises total wear at
    every speed. It is NOT a real vehicle's load distribution:
    ``heavy_passenger_vehicle_unequal`` (the main study's vehicle) and the
    truck presets are.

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
    - locks 39.0 / 28.37 deg (the MAN 10t's steer limits, Chrono); twin spacing 0.35 m
      (estimate); no body (the paper's preset).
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
    mf = shipped(TRUCK_315_80R22_5)
    front: dict[str, Any] = dict(tyres=2, track_width=TRACK_SINGLE, tyre=linearised(mf, axle_load, 2))
    rear: dict[str, Any] = dict(tyres=4, track_width=TRACK_TWIN, tyre=linearised(mf, axle_load, 4), twin_spacing=TWIN_SPACING)
    return Vehicle(
        name="heavy_passenger_vehicle",
        mass=mass,
        yaw_inertia=3.0e5,
        axles=(
            Axle("front1", x[0], c_front, axle_load, 1.0, **front, max_steer_deg=LOCK_MAN_1),
            Axle("front2", x[1], c_front, axle_load, s2, **front, max_steer_deg=LOCK_MAN_2),
            Axle("rear1", x[2], c_rear, axle_load, 0.0, **rear),
            Axle("rear2", x[3], c_rear, axle_load, 0.0, **rear),
        ),
    )


def _four_axle(name: str, mass: float, yaw_inertia: float, positions: Sequence[float], loads_t: Sequence[float], cg_height: float,
               tyre_model: str = "linear", body: Body | None = BODY_8X4, locks: Sequence[float | None] = (LOCK_MAN_1, LOCK_MAN_2),
               roll: Sequence[Mapping[str, float]] = (ROLL_STEER, ROLL_DRIVE)) -> Vehicle:
    """Two steered front axles on 315/80R22.5 singles, a twin-tyre tandem; CG at the loads' centre.

    Axle positions from axle 1; loads [t]; steer of axle 2 kinematic (turn
    centre on the tandem's centre line). Tyres from the shipped truck file:
    linearised at each static load (tyre_model linear, mu = PDY1) or on the
    Magic Formula itself. Locks of the steered axles (default 39.0 / 28.37 deg, the MAN 10t's of
    Chrono), twin spacing 0.35 m and the body (estimates). ``roll``: the static roll model's keys of
    the steered axles and of the tandem's.
    """
    loads = [t * 1000 * GRAVITY for t in loads_t]
    x_cg = load_centre(positions, loads)
    x = [p - x_cg for p in positions]
    s2 = kinematic_steer_gain(x[0], x[1], (x[2] + x[3]) / 2)
    mf = shipped(TRUCK_315_80R22_5)
    axles = []
    locks = tuple(locks) + (None, None)
    for axle_name, xi, load, n, steer, lock in zip(("front1", "front2", "rear1", "rear2"), x, loads, (2, 2, 4, 4),
                                                   (1.0, s2, 0.0, 0.0), locks):
        tyre = linearised(mf, load, n) if tyre_model == "linear" else mf
        axles.append(Axle(axle_name, xi, n * float(mf.cornering_stiffness(load / n)), load, steer, tyres=n,
                          track_width=TRACK_SINGLE if n == 2 else TRACK_TWIN, tyre=tyre, max_steer_deg=lock,
                          twin_spacing=TWIN_SPACING if n == 4 else None, **roll[0 if n == 2 else 1]))
    return Vehicle(name=name, mass=mass, yaw_inertia=yaw_inertia, axles=tuple(axles), cg_height=cg_height, body=body)


def heavy_passenger_vehicle_unequal() -> Vehicle:
    """The paper's 4-axle heavy passenger vehicle (twin-steer coach/bus, 26 t) with realistic loads.

    - axle positions as ``heavy_passenger_vehicle`` (MAN 10t of Chrono).
    - loads 5.8 / 5.8 / 7.2 / 7.2 t (estimate: a laden twin-steer coach carries
      more on its driven tandem; EU 96/53/EC allows 10 t per single steered axle
      and 19 t on a twin-tyre tandem with air suspension, 1.3-1.8 m spread);
      the CG follows from the loads (pitch equilibrium).
    - yaw inertia 3.0e5 kg m^2 (estimate, as the equal-load preset).
    - CG height 1.3 m (estimate for a laden coach).
    - tyres 315/80R22.5 (shipped file), singles in front, twins on the tandem.
    - locks 50 / 36.35 deg (estimates: a bus's 45-55 deg, the second axle by the MAN 10t's
      ratio of limits); body 12.0 x 2.55 m, 2.5 m front overhang (estimate for a twin-steer
      coach; the width the EU limit).
    """
    return _four_axle("heavy_passenger_vehicle_unequal", 26000.0, 3.0e5, [0.0, -1.93, -5.60, -7.00], [5.8, 5.8, 7.2, 7.2], 1.3,
                      body=BODY_COACH, locks=(LOCK_COACH_1, LOCK_COACH_2), roll=(ROLL_COACH_FRONT, ROLL_COACH_REAR))


def truck_8x4_laden() -> Vehicle:
    """8x4 rigid truck (two steered front axles, twin-tyre driven tandem), 32 t gross, laden.

    - 32 t: the EU limit of a four-axle rigid vehicle with two steered axles
      (Council Directive 96/53/EC, Annex I).
    - loads 7.5 / 7.5 / 8.5 / 8.5 t (estimate within the issue's realistic
      range: steered axles 7.5-8 t, tandem axles 8-9.5 t; steered share 47 %
      >= 20 % of Regulation (EU) 1230/2012, driven share 53 % >= 25 %).
    - axle positions 0, -1.93, -5.60, -7.00 m from axle 1 (MAN 10t 8x8 of
      Project Chrono, ``MAN_10t_Vehicle.cpp``): tandem spread 1.40 m.
    - yaw inertia 3.5e5 kg m^2 (estimate: 3.3e5 for the 26 t Nordic 6x2 of
      OpenPBS, scaled up for 32 t over a similar length).
    - CG height 1.6 m (estimate for a laden tipper or mixer body).
    - tyres 315/80R22.5 (shipped file); track 2.04 m singles, 1.82 m twins (estimates).
    - locks 39.0 / 28.37 deg (MAN 10t, Chrono); twin spacing 0.35 m (estimate); body
      10.0 x 2.55 m, 1.45 m front overhang (estimate for a cab-over 8x4; the width the EU limit).
    """
    return _four_axle("truck_8x4_laden", 32000.0, 3.5e5, [0.0, -1.93, -5.60, -7.00], [7.5, 7.5, 8.5, 8.5], 1.6)


def truck_8x4_unladen() -> Vehicle:
    """The same 8x4 rigid truck unladen, 13 t (estimate: chassis, cab and empty body).

    - loads 4.3 / 4.3 / 2.2 / 2.2 t (estimate: engine and cab over the steered axles).
    - yaw inertia 1.3e5 kg m^2 (estimate), CG height 1.1 m (estimate).
    - geometry and tyres as ``truck_8x4_laden``.
    """
    return _four_axle("truck_8x4_unladen", 13000.0, 1.3e5, [0.0, -1.93, -5.60, -7.00], [4.3, 4.3, 2.2, 2.2], 1.1)


def nordic_6x2_tag() -> Vehicle:
    """Three axles: steered front, driven axle on twins, steered tag axle behind it (6x2), 26 t.

    - mass 26 000 kg and yaw inertia 3.30e5 kg m^2: the Nordic 6x2 truck unit of
      OpenPBS (performance-based-standards/OpenPBS, ``Parameters/Base/VehicleModel.mo``).
    - axle positions 0, -3.90, -5.25 m from the front axle (estimate: a common
      6x2 wheelbase with a 1.35 m tag spread).
    - loads 7.5 / 11.5 / 7.0 t (estimate; 11.5 t is the EU driven-axle limit of
      96/53/EC); the CG follows from the loads.
    - the tag axle counter-steers kinematically, turn centre on the driven
      axle's line: s_tag = (x_tag - x_drive)/(x_front - x_drive) < 0.
    - tyres 315/80R22.5 (shipped file): singles on the front and tag axles, twins
      on the driven axle; CG height 1.5 m (estimate).
    - locks 45 deg front, 20 deg tag (estimates); twin spacing 0.35 m (estimate); body
      10.0 x 2.55 m, 1.45 m front overhang (estimate; the width the EU limit).
    """
    positions, loads_t = [0.0, -3.90, -5.25], [7.5, 11.5, 7.0]
    loads = [t * 1000 * GRAVITY for t in loads_t]
    x_cg = load_centre(positions, loads)
    x = [p - x_cg for p in positions]
    s_tag = kinematic_steer_gain(x[0], x[2], x[1])
    mf = shipped(TRUCK_315_80R22_5)
    axles = []
    for name, xi, load, n, steer, lock, roll in zip(("front", "drive", "tag"), x, loads, (2, 4, 2), (1.0, 0.0, s_tag),
                                                    (LOCK_TRUCK_FRONT, None, LOCK_TAG), (ROLL_STEER, ROLL_DRIVE, ROLL_TAG)):
        axles.append(Axle(name, xi, n * float(mf.cornering_stiffness(load / n)), load, steer, tyres=n,
                          track_width=TRACK_SINGLE if n == 2 else TRACK_TWIN, tyre=linearised(mf, load, n),
                          max_steer_deg=lock, twin_spacing=TWIN_SPACING if n == 4 else None, **roll))
    return Vehicle(name="nordic_6x2_tag", mass=26000.0, yaw_inertia=3.3e5, axles=tuple(axles), cg_height=1.5, body=BODY_6X2)


def ford_kuga() -> Vehicle:
    """Ford Escape/Kuga (second generation), front-wheel drive: the test vehicle of the LEON-T abrasion tests.

    - mass 1644 kg: the LEON-T data (RIVM, ``vehicles.csv``; ``studies/validation/leon-t-idiada/``).
    - wheelbase 2.690 m and track 1.56 m: the manufacturer's published dimensions of the Kuga II
      (stated values, not measured on the test car).
    - weight split 60 % front (estimate for a front-engined, front-wheel-drive compact SUV);
      CG height 0.62 m (estimate for a compact SUV); yaw inertia m a b = 2855 kg m^2 (the usual
      estimate: radius of gyration sqrt(a b)).
    - tyres: the shipped passenger-car file ``car_245_40R18.tir`` (Project Chrono's sedan tyre,
      PAC2002), linearised at each static load; ``tyre_model: magic_formula`` puts it on the
      formula. Friction mu = PDY1 = 1.05 (dry road).
    """
    mass, wheelbase, front_share = 1644.0, 2.690, 0.60
    a, b = (1 - front_share) * wheelbase, front_share * wheelbase  # CG to front and to rear axle
    f_front, f_rear = two_axle_loads(mass, a, -b)
    mf = shipped(CAR_245_40R18)
    return Vehicle(
        name="ford_kuga",
        mass=mass,
        yaw_inertia=round(mass * a * b),
        axles=(
            Axle("front", a, 2 * float(mf.cornering_stiffness(f_front / 2)), f_front, 1.0, tyres=2, track_width=1.56,
                 tyre=linearised(mf, f_front, 2)),
            Axle("rear", -b, 2 * float(mf.cornering_stiffness(f_rear / 2)), f_rear, 0.0, tyres=2, track_width=1.56,
                 tyre=linearised(mf, f_rear, 2)),
        ),
        cg_height=0.62,
    )


PRESETS = {
    "light_commercial_vehicle": light_commercial_vehicle,
    "heavy_passenger_vehicle": heavy_passenger_vehicle,
    "heavy_passenger_vehicle_unequal": heavy_passenger_vehicle_unequal,
    "truck_8x4_laden": truck_8x4_laden,
    "truck_8x4_unladen": truck_8x4_unladen,
    "nordic_6x2_tag": nordic_6x2_tag,
    "ford_kuga": ford_kuga,
}
# presets that describe real vehicles (the others are the seed paper's idealisations): the study
# layer solves them on the exact kinematics by default (docs/kinematics.md)
REAL_VEHICLES = frozenset({"heavy_passenger_vehicle_unequal", "truck_8x4_laden", "truck_8x4_unladen", "nordic_6x2_tag"})
