"""Per-station values of a route and load case at a design: steady state, slip angles, friction work and
wear at every station (``models.route``; Newton-solved where the tyres saturate or the kinematics is
exact, ``optim.routes._newton``), and what the stage reads from them: where the friction work is done
(tight and slow stations) and, on the two-track model, each axle's outer and inner wheels.

``Stations`` is one run's owner of these values: the shares, the Parquet files and the figures read the
same stations of the main design, computed once.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.route import param_args, stations_function
from models.vehicle import VehicleParams
from optim.core._design import design_function
from optim.routes import Route
from optim.routes import _duty as duty
from optim.routes import _newton as newton
from optim.routes._sections import AxleWheels, LowSpeedShare, WheelSide
from optim.routes._spec import RouteBlockSpec
from optim.routes._wheels import KEYS, SIDES, side_work

if TYPE_CHECKING:
    from optim.routes._loadcases import LoadCase
    from optim.study import Study

LOW_RADIUS = 15.0  # m: stations tighter than this ...
LOW_SPEED = 20.0 / 3.6  # m/s: ... or slower than this are where the small-angle model is least true (docs/kinematics.md)
Values = dict[str, np.ndarray]  # output name -> n_axles x n stations (or 1 x n: beta, steer)


def designed_params(lc: LoadCase, study: Study, x: Sequence[float] | np.ndarray) -> VehicleParams:
    """The load case's vehicle numbers at design x (``optim.core._design.design_function``)."""
    xs, C, s, load = design_function(lc.vehicle, study.variables)(np.asarray(x, float))
    base = lc.vehicle.params()
    return VehicleParams(x=xs, cornering_stiffness=C, steer=s, load=load, mass=base.mass, yaw_inertia=base.yaw_inertia,
                         reference_load=base.reference_load)


def station_values(x: Sequence[float] | np.ndarray, route: Route, lc: LoadCase, block: RouteBlockSpec,
                   study: Study) -> Values:
    """Per-station outputs of one route and load case at design x (numpy, n_axles x n)."""
    data = duty.axle_data(block.longitudinal, lc.vehicle)
    p = designed_params(lc, study, x)
    args = param_args(p, ca.DM(data.longitudinal_stiffness), ca.DM(data.drive_split), ca.DM(data.brake_split),
                      data.rolling_resistance)
    rows = [route.curvature[None], route.speed[None], route.acceleration[None], route.crossfall[None], route.grade[None]]
    setup = lc.vehicle.tyre_setup()
    if not setup.closed_form:  # Newton-solved stations, at speed (optim.routes._newton)
        out = newton.station_values(setup, lc.vehicle.n_axles, args, rows)
        del out["fast"]
        return out
    f = stations_function(lc.vehicle.n_axles, route.n, setup)
    return {k: np.array(v) for k, v in zip(f.name_out(), f(*args, *rows))}


@dataclass
class Stations:
    """One run's station values, by design, route and load case: computed once, read by the shares, the
    Parquet files and the figures."""

    block: RouteBlockSpec
    study: Study
    _values: dict[tuple, Values] = field(default_factory=dict)

    def at(self, x: Sequence[float] | np.ndarray, route: Route, lc: LoadCase) -> Values:
        key = (tuple(np.asarray(x, float).ravel().tolist()), route.name, lc.name)
        if key not in self._values:
            self._values[key] = station_values(x, route, lc, self.block, self.study)
        return self._values[key]


def low_speed_shares(stations: Stations, x: Sequence[float] | np.ndarray, routes: Iterable[Route],
                     cases: Iterable[LoadCase]) -> dict[tuple[str, str], LowSpeedShare]:
    """(route, load case) -> the share of the friction work (lateral and longitudinal, all axles) done at
    stations of radius below LOW_RADIUS and at stations below LOW_SPEED, at design x."""
    out = {}
    for r in routes:
        for lc in cases:
            st = stations.at(x, r, lc)
            work = (st["lateral_work"] + st["longitudinal_work"]).sum(axis=0) * r.ds
            total = float(work.sum())
            tight = np.abs(r.curvature) > 1.0 / LOW_RADIUS
            slow = r.speed < LOW_SPEED
            out[(r.name, lc.name)] = LowSpeedShare(
                radius_below_15_m=float(work[tight].sum() / total) if total > 0 else 0.0,
                speed_below_20_kmh=float(work[slow].sum() / total) if total > 0 else 0.0,
                distance_share_radius_below_15_m=float(r.ds[tight].sum() / r.ds.sum()),
                distance_share_speed_below_20_kmh=float(r.ds[slow].sum() / r.ds.sum()),
            )
    return out


def wheel_work(stations: Stations, x: Sequence[float] | np.ndarray, routes: Iterable[Route],
               cases: Iterable[LoadCase]) -> dict[tuple[str, str], list[AxleWheels]]:
    """(route, load case) -> per axle its outer and inner wheels' friction work over the route [J] at design x
    (two-track model; ``optim.routes._wheels``), with each side's per km."""
    out = {}
    for r in routes:
        for lc in cases:
            p = designed_params(lc, stations.study, x)
            drive = duty.axle_data(stations.block.longitudinal, lc.vehicle).drive_split
            rows = side_work(lc.vehicle, p, drive, r, stations.at(x, r, lc))
            for row in rows:
                for side in SIDES:
                    row[side].update({f"{k}_per_km": row[side][k] / r.distance * 1000.0 for k in KEYS})
            out[(r.name, lc.name)] = [AxleWheels(row["axle"], WheelSide.from_dict(row["outer"]), WheelSide.from_dict(row["inner"]))
                                      for row in rows]
    return out
