"""The duty cycle's route totals: each distinct Newton-solved station solved once, its step the sum of the
stations it stands for; the totals are the sums over every station, each solved on its own."""
from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from models.presets import heavy_passenger_vehicle
from models.route import TOTALS, param_args
from optim.routes import Route, distinct_rows
from optim.routes import _duty as duty
from optim.routes import _newton as newton
from optim.routes._spec import LongitudinalSpec


def repeating_route() -> Route:
    """A roundabout's ring twice at a steady speed, braking into a bend, a straight and a crossfall between:
    stations that differ only in their place along the route, and stations that differ in every input."""
    kappa = np.array([1 / 18, 1 / 18, 0.0, 1 / 18, -1 / 40, -1 / 40, 0.0, 0.0, 1 / 18, -1 / 40])
    speed = np.array([6.0, 6.0, 12.0, 6.0, 8.0, 7.5, 14.0, 14.0, 6.0, 8.0])
    accel = np.array([0.0, 0.0, 0.4, 0.0, -0.8, -0.8, 0.0, 0.0, 0.0, -0.8])
    cross = np.array([0.0, 0.0, 0.0, 0.0, 0.02, 0.02, 0.03, 0.0, 0.0, 0.02])
    ds = np.array([2.0, 2.0, 2.0, 1.5, 2.0, 2.0, 2.0, 2.0, 0.7, 2.0])
    return Route("r", 1.0, "segments", np.cumsum(ds) - ds / 2, ds, kappa, speed, accel, crossfall=cross,
                 grade=np.zeros_like(ds))


def test_distinct_stations_sum_the_steps_of_equal_stations():
    r = repeating_route()
    rows, ds = distinct_rows([r.curvature, r.speed, r.acceleration, r.crossfall, r.grade], r.ds)
    table = np.column_stack(rows)
    assert len(table) == 6  # ring (4 stations), bend braking (2), bend at 7.5 m/s, three straights
    assert len(np.unique(table, axis=0)) == len(table)
    ring = np.flatnonzero(table[:, 0] == 1 / 18)
    assert ds[ring].tolist() == [2.0 + 2.0 + 1.5 + 0.7]
    assert ds.sum() == pytest.approx(r.ds.sum(), rel=1e-15)


def test_route_totals_are_the_sums_over_every_station_solved_on_its_own():
    vehicle = replace(heavy_passenger_vehicle(), kinematics="exact")
    r = repeating_route()
    data = duty.axle_data(LongitudinalSpec(), vehicle)
    got = duty.route_totals(vehicle, [], r, data, np.zeros(0))
    # every station on its own (no merging), by the station solve, times its step
    args = param_args(vehicle.params(), ca.DM(data.longitudinal_stiffness), ca.DM(data.drive_split),
                      ca.DM(data.brake_split), data.rolling_resistance)
    rows = [v[None, :] for v in (r.curvature, r.speed, r.acceleration, r.crossfall, r.grade)]
    each = newton.station_values(vehicle.tyre_setup(), vehicle.n_axles, args, rows, compiled=False)
    for k in TOTALS:
        expected = each[k] @ r.ds
        np.testing.assert_allclose(np.array(got[k]).ravel(), expected, rtol=1e-12, err_msg=k)
    assert float(got["residual"]) < 1e-11
