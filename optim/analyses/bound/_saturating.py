"""A lower bound on the wear of saturating (Magic Formula) tyres, for any steering, on a fixed path.

The convex bound of ``optim.analyses.bound._engine`` is the linear model's: with saturating tyres the per-speed
problem (slip kinematics through F(alpha)) is not convex, and the linear bound is not a bound of
the saturating model. This one is, by a relaxation:

1. Tangent inequality. For a PAC2002 tyre without shifts (PHY1, PHY2, PVY1, PVY2 = 0, or LHY,
   LVY = 0), with 0 <= Ey <= 1 and 0 < Cy <= 2 at the loads in question,
   ``|Fy(alpha, Fz)| <= C(Fz) |alpha|`` with C = -Ky the small-slip stiffness: |sin x| <= |x|,
   |atan u| <= |u|, and u = (1 - Ey) By alpha + Ey atan(By alpha) has |u| <= |By alpha|; Dy Cy By = Ky.
   Cy <= 2 keeps Cy atan(u) inside (-pi, pi), so Fy and alpha have opposite signs.
2. Axle. Both sides run at the axle's slip alpha_i, so |F_i| <= C_eff,i |alpha_i| with
   C_eff,i = (tyres/2) (C(Fz_out) + C(Fz_in)) at the load transfer of each speed's a_y = V^2/R
   (``models.axles.side_loads``). The friction work is then
   ``W_i = Ab S |F_i| |alpha_i| F_N,i / F_N0 >= Ab S F_N,i / F_N0 * F_i^2 / C_eff,i``.
3. Relaxation. Forget the slip kinematics (which axle is steered, beta): any steady state on the
   path has forces with sum F_i = M a_y and sum x_i F_i = 0. Minimising the right-hand side of 2
   over those forces (a convex QP for ``total``, an SOCP for ``max_axle``) gives a number no
   steering - fixed linkage or active, of any axles - of this vehicle (geometry, loads, tyres) can
   go below.

It is weaker than the linear model's bound (it frees every axle), and it is a bound of the
saturating model only where the premises of 1 hold; ``premises`` says which fail, and then no
bound is given.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from models import axles as ax
from models.tyres import MagicFormula
from models.vehicle import GRAVITY
from optim.objectives import MEASURES, axle_scale

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.study import Maneuver, Objective

SOLVER = "CLARABEL"


@dataclass(frozen=True)
class SaturatingBound:
    """The relaxation bound [N m] (nan when not available: ``reason``) and its per-speed forces [N]."""

    measure: str
    status: str
    fun: float
    reason: str | None = None
    forces: list | None = None  # n_speeds x n_axles, the relaxation's optimal axle forces [N]
    effective_stiffness: list | None = None  # n_speeds x n_axles, C_eff [N/rad]

    def to_dict(self) -> dict:
        return asdict(self)


def premises(vehicle: Vehicle, a_ys: np.ndarray) -> list[str]:
    """Why the tangent inequality may fail for this vehicle's tyres at these lateral accelerations (empty: it holds)."""
    problems = []
    setup = vehicle.tyre_setup()
    p = vehicle.params()
    for a_y in a_ys:
        outer, inner = (np.array(v, float).ravel() for v in ax.side_loads(p, setup, a_y))
        for i, (axle, tyre) in enumerate(zip(vehicle.axles, setup.tyres)):
            if not isinstance(tyre, MagicFormula):
                problems.append(f"axle '{axle.name}': not a Magic Formula tyre")
                continue
            c = tyre.c
            if (c.PHY1 or c.PHY2) and c.LHY or (c.PVY1 or c.PVY2) and c.LVY:
                problems.append(f"axle '{axle.name}': the tyre's curve is shifted (PHY/PVY)")
            if not 0 < c.PCY1 * c.LCY <= 2:
                problems.append(f"axle '{axle.name}': Cy = {c.PCY1 * c.LCY:g} outside (0, 2]")
            half = setup.n_tyres[i] / 2
            for fz in (outer[i] / half, inner[i] / half):
                dfz = (fz - c.FNOMIN * c.LFZO) / (c.FNOMIN * c.LFZO)
                for side in (1.0, -1.0):
                    ey = (c.PEY1 + c.PEY2 * dfz) * (1 - c.PEY3 * side) * c.LEY
                    if not 0 <= ey <= 1:
                        problems.append(f"axle '{axle.name}': Ey = {ey:.3g} outside [0, 1] at {fz:.0f} N")
    return sorted(set(problems))


def solve(vehicle: Vehicle, maneuver: Maneuver, objective: Objective, measure: str | None = None) -> SaturatingBound:
    """The relaxation bound of ``measure`` (default the objective's) for ``vehicle`` on the fixed path."""
    import cvxpy as cp  # start-up time: cvxpy loads only when used (python -X importtime)

    measure = measure or objective.measure
    speeds = np.asarray(maneuver.speeds, float)
    a_ys = speeds ** 2 / maneuver.radius
    why = premises(vehicle, a_ys)
    if why:
        return SaturatingBound(measure, "not available", float("nan"), "; ".join(why))
    setup, p = vehicle.tyre_setup(), vehicle.params()
    x = np.array([a.x for a in vehicle.axles])
    load = np.array([a.load for a in vehicle.axles])
    f_n0 = vehicle.resolved_reference_load
    weight = vehicle.mass * GRAVITY
    c_eff_rows: list[list[float]] = []
    for a_y in a_ys:
        outer, inner = (np.array(v, float).ravel() for v in ax.side_loads(p, setup, a_y))
        if np.any(inner <= 0):
            return SaturatingBound(measure, "no steady state", float("inf"), f"an inner wheel lifts at {a_y:.3g} m/s^2")
        half = np.array(setup.n_tyres) / 2
        c_eff_rows.append([h * (float(t.cornering_stiffness(fo / h)) + float(t.cornering_stiffness(fi / h)))
                      for t, h, fo, fi in zip(setup.tyres, half, outer, inner)])
    c_eff = np.array(c_eff_rows)  # n_speeds x n_axles

    if MEASURES[measure].BASIS == "index":
        q = maneuver.abrasion * maneuver.distance * load / f_n0 / c_eff  # W_ik >= q_ik F_ik^2 [N m / N^2]
    else:  # friction work -F alpha >= F^2 / C_eff, times the measure's per-axle factor
        q = axle_scale(measure, objective)[None, :] / c_eff
    summed = MEASURES[measure].REDUCE == "sum"
    w = np.asarray(objective.speed_weights, float)
    chosen = list(objective.axles)
    F = cp.Variable((len(speeds), len(x)))  # in units of M g, for the solver's scaling
    cons = [cp.sum(F, axis=1) == a_ys / GRAVITY, F @ x == 0]
    coef = w[:, None] * q * weight ** 2  # N m per (M g)^2
    sums = cp.sum(cp.multiply(coef[:, chosen], cp.square(F[:, chosen])), axis=0)
    scale = float(np.sum(coef[:, chosen]) * np.max(a_ys / GRAVITY) ** 2) or 1.0
    if summed:
        prob = cp.Problem(cp.Minimize(cp.sum(sums) / scale), cons)
    else:
        t = cp.Variable()
        prob = cp.Problem(cp.Minimize(t / scale), cons + [sums <= t])
    prob.solve(solver=SOLVER)
    if F.value is None:
        return SaturatingBound(measure, str(prob.status), float("nan"), "the relaxation was not solved")
    forces = F.value * weight
    per_axle = (w[:, None] * q * forces ** 2).sum(axis=0)[chosen]
    fun = float(per_axle.sum() if summed else per_axle.max())
    return SaturatingBound(measure, str(prob.status), fun, None, forces.tolist(), c_eff.tolist())
