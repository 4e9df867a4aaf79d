"""Load cases: the study vehicle laden or unladen, as numeric ``Vehicle`` objects.

A load case gives per-axle loads with the mass and yaw inertia that go with
them, or a payload (mass at a position, its own yaw inertia). Axle positions
are measured from the CG, so a load case moves them by the CG shift. Each
axle's cornering stiffness follows its load as (F / F_study)^0.9: the load
sensitivity d ln K_y / d ln F_z of PAC2002 truck tyres near nominal load is
0.86-0.96 (``vehicle-data.md``). The wear index's reference load F_N0 stays
the study vehicle's, so indices of all load cases are comparable.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from models.vehicle import GRAVITY, Vehicle, redistribute_loads

if TYPE_CHECKING:
    from optim.routes._spec import LoadCaseSpec, RouteBlockSpec

LOAD_SENSITIVITY = 0.9
TOLERANCE = 1e-6


@dataclass(frozen=True)
class LoadCase:
    name: str
    share: float
    vehicle: Vehicle
    note: str = ""


def resolve(block: RouteBlockSpec, vehicle: Vehicle) -> tuple[list[LoadCase], list[tuple[tuple, str]]]:
    """(load cases, errors as (location below route, message))."""
    if not block.load_cases:
        return [LoadCase("as_specified", 1.0, vehicle, "the study vehicle")], []
    cases, errors = [], []
    for i, lc in enumerate(block.load_cases):
        try:
            cases.append(LoadCase(lc.name, lc.share, _vehicle(lc, vehicle), lc.note))
        except ValueError as exc:
            errors.append((("load_cases", i), str(exc)))
    return cases, errors


def _lift(lc: LoadCaseSpec, base: Vehicle, mass: float, x: np.ndarray, loads: np.ndarray) -> np.ndarray:
    """The loads with the load case's ``lifted`` axles at 0 and the others from the statics of the axles that touch
    the road (``redistribute_loads`` of their own loads). A lifted axle stays in the load case's vehicle with no
    load and no stiffness, so it carries no force and wears nothing (linear tyres: its slip work C alpha^2 is 0)."""
    if not lc.lifted:
        return loads
    unknown = [n for n in lc.lifted if n not in base.axle_names]
    if unknown:
        raise ValueError(f"lifted: no axle {', '.join(unknown)} (axles: {', '.join(base.axle_names)})")
    if not base.tyre_setup().all_linear:
        raise ValueError("lifted axles in a load case need linear tyres (a Magic Formula tyre at no load has no stiffness)")
    down = np.array([a.name not in lc.lifted for a in base.axles])
    if down.sum() < 2:
        raise ValueError(f"lifting {', '.join(lc.lifted)} leaves {int(down.sum())} axle(s) on the road: the statics need two")
    if not x[down][0] > 0 > x[down][-1]:
        raise ValueError(f"lifting {', '.join(lc.lifted)} leaves the CG outside the axles on the road: the vehicle would tip")
    out = np.zeros_like(loads)
    out[down] = np.array(redistribute_loads(mass, ca.DM(x[down]), ca.DM(loads[down]))).ravel()
    return out


def _vehicle(lc: LoadCaseSpec, base: Vehicle) -> Vehicle:
    if lc.payload is None and lc.loads is None and not lc.lifted:
        return replace(base, reference_load=base.resolved_reference_load, name=f"{base.name}:{lc.name}")
    x0 = np.array([a.x for a in base.axles])
    f0 = np.array([a.load for a in base.axles])
    if lc.payload is not None:
        m = base.mass + lc.payload.mass
        x_cg = lc.payload.mass * lc.payload.x / m
        inertia = (base.yaw_inertia + base.mass * x_cg**2 + lc.payload.mass * (lc.payload.x - x_cg) ** 2
                   + lc.payload.yaw_inertia)
        x = x0 - x_cg
        # statics for two axles; for more, the loads nearest the study's shares (models.vehicle)
        loads = np.array(redistribute_loads(m, ca.DM(x), ca.DM(f0 * m / base.mass))).ravel()
    elif lc.loads is None:  # lifted axles alone: the study vehicle's mass and positions
        m, inertia, x, loads = base.mass, base.yaw_inertia, x0, f0.copy()
    else:
        loads = np.asarray(lc.loads, float)
        if len(loads) != base.n_axles:
            raise ValueError(f"loads: {len(loads)} values for {base.n_axles} axles")
        if lc.mass is None or lc.yaw_inertia is None:  # refused by LoadCaseSpec already: loads come with both
            raise ValueError("loads need mass and yaw_inertia")
        m, inertia = lc.mass, lc.yaw_inertia
        if abs(loads.sum() - m * GRAVITY) > TOLERANCE * m * GRAVITY:
            raise ValueError(f"loads sum to {loads.sum():.6g} N but mass x g = {m * GRAVITY:.6g} N")
        x = x0 - float(x0 @ loads / loads.sum())  # the loads' resultant is the new CG
    loads = _lift(lc, base, m, x, loads)
    down = loads > 0
    if np.any(loads[down] <= 0) or not (x[down][0] > 0 > x[down][-1]):
        raise ValueError("the load case puts an axle off the ground or the CG outside the axles")
    stiff = np.array([a.cornering_stiffness for a in base.axles]) * (loads / f0) ** LOAD_SENSITIVITY
    axles = tuple(replace(a, x=float(xi), load=float(fi), cornering_stiffness=float(ci))
                  for a, xi, fi, ci in zip(base.axles, x, loads, stiff))
    return replace(base, mass=float(m), yaw_inertia=float(inertia), axles=axles,
                   reference_load=base.resolved_reference_load, name=f"{base.name}:{lc.name}")
