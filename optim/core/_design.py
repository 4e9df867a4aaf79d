"""Design vector -> vehicle: how the study's design variables move axles, steer and tyres.

Variables are applied in the study's order; when any of them moves an axle,
the static loads are re-derived at the new positions by the load-sharing rule
of ``models.vehicle.redistribute_loads`` (nearest loads to the study's, in
relative terms, that keep vertical and pitch equilibrium). Cornering
stiffnesses are not changed by load changes (only by stiffness variables).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from models.axles import with_designed_stiffness
from models.vehicle import VehicleParams, redistribute_loads
from optim.variables import KINDS
from optim.variables._axle import axle_index

if TYPE_CHECKING:

    from models.vehicle import Vehicle
    from optim.study import Variable


def baseline_values(vehicle: Vehicle, variables: tuple[Variable, ...]) -> np.ndarray:
    return np.array([KINDS[v.kind].baseline(vehicle, v.axle) for v in variables], float)


def initial_values(vehicle: Vehicle, variables: tuple[Variable, ...]) -> np.ndarray:
    """Start of the local search: the study's ``initial`` or the baseline, clipped to the bounds."""
    base = baseline_values(vehicle, variables)
    out = [v.initial if v.initial is not None else float(np.clip(b, *v.bounds)) for v, b in zip(variables, base)]
    return np.array(out, float)


def design_params(vehicle: Vehicle, variables: Sequence[Variable], d: ca.SX | np.ndarray, base: VehicleParams | None = None) -> VehicleParams:
    """The vehicle at design ``d`` (casadi ca.SX vector of len(variables), or numbers).

    ``base``: the vehicle's numbers (default ``vehicle.params()``), or casadi symbols standing for
    them (the parametric NLP of ``optim.problem``); ``vehicle`` then gives only the structure (which
    axle a variable moves, the rear group).
    """
    base = vehicle.params() if base is None else base
    cols = {k: ca.SX(getattr(base, k)) for k in ("x", "cornering_stiffness", "steer")}
    if vehicle.model == "two_track":  # its design columns (the vehicle's numbers, unless base gives symbols)
        setup = vehicle.tyre_setup()
        for k in ("ackermann", "twin_spacing"):
            cols[k] = ca.SX(getattr(base, k) if getattr(base, k) is not None else ca.DM(getattr(setup, k)))
    roll = vehicle.roll_setup()
    if roll is not None:  # the roll model's design column: each axle's roll stiffness
        cols["roll_stiffness"] = ca.SX(base.roll_stiffness if base.roll_stiffness is not None else ca.DM(roll.roll_stiffness))
    for i, var in enumerate(variables):
        KINDS[var.kind].apply(cols, d[i], vehicle, var.axle)
    load = ca.SX(base.load)
    if any(KINDS[v.kind].GEOMETRIC for v in variables):
        load = redistribute_loads(base.mass, cols["x"], base.load)
    return VehicleParams(load=load, mass=base.mass, yaw_inertia=base.yaw_inertia,
                         reference_load=base.reference_load, **cols)


def design_function(vehicle: Vehicle, variables: tuple[Variable, ...]) -> ca.Function:
    """casadi Function d -> (x, cornering_stiffness, steer, load) of the designed vehicle."""
    d = ca.SX.sym("d", len(variables))
    p = design_params(vehicle, variables, d)
    return ca.Function("design", [d], [p.x, p.cornering_stiffness, p.steer, p.load],
                       ["d"], ["x", "cornering_stiffness", "steer", "load"])


def vehicle_at(vehicle: Vehicle, variables: tuple[Variable, ...], values: list[float] | np.ndarray) -> Vehicle:
    """Numeric ``Vehicle`` at design ``values``; a designed stiffness goes into the axles' tyres."""
    x, C, s, load = (np.array(v).ravel() for v in design_function(vehicle, variables)(np.asarray(values, float)))
    designed = vehicle.with_axles(x=x.tolist(), cornering_stiffness=C.tolist(), steer=s.tolist(), load=load.tolist())
    for var, value in zip(variables, np.asarray(values, float)):  # the two-track columns
        column = getattr(KINDS[var.kind], "COLUMN", None)  # kinds that set one (optim.variables)
        if column:
            i = axle_index(vehicle, var.axle)
            axles = list(designed.axles)
            field: dict[str, Any] = {column: float(value)}
            axles[i] = replace(axles[i], **field)
            designed = replace(designed, axles=tuple(axles))
    out = with_designed_stiffness(vehicle, designed)
    for var, value in zip(variables, np.asarray(values, float)):  # kinds of the numeric vehicle (roll stiffness)
        apply_vehicle = getattr(KINDS[var.kind], "apply_vehicle", None)  # kinds with NUMERIC_VEHICLE define it
        if getattr(KINDS[var.kind], "NUMERIC_VEHICLE", False) and apply_vehicle is not None:
            out = apply_vehicle(out, value, var.axle)
    return out
