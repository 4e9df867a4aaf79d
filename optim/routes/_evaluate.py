"""The duty cycle at its designs: each design's friction work, wear, rubber loss and tread life per route,
load case and axle; over the whole duty cycle (shares of distance); the one-variable scan; the steering
lock at each design; and the verdict on the circle's finding. Typed results (``optim.routes._sections``).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np

from models.maneuvers import KINDS
from models.route_wear import rubber_loss_per_km, tread_life_km, tread_mass
from models.vehicle import Vehicle
from optim.core import _tread as tread
from optim.core._design import baseline_values, vehicle_at
from optim.core._steering_lock import route_drive, route_refusal
from optim.routes import Route
from optim.routes._checks import RESIDUAL_TOL
from optim.routes._duty import DutyProblem
from optim.routes._loadcases import LoadCase
from optim.routes._sections import (
    AxleWear,
    AxleWearShort,
    BaselineWear,
    DutyLife,
    DutyScan,
    Evaluated,
    FirstWorn,
    TreadGeometry,
    Verdict,
)
from optim.routes._spec import LongitudinalSpec, RouteBlockSpec

if TYPE_CHECKING:
    from optim.results import SolveResult
    from optim.study import Study

SCAN_POINTS = 201
Design = Sequence[float] | np.ndarray
GridScan = tuple[np.ndarray, np.ndarray, np.ndarray]  # (grid, objective, steady) over the one variable's bounds


def core_is_route(study: Study) -> bool:
    """Is the core's maneuver the route block's routes (kind route) rather than a circle?"""
    return KINDS[study.maneuver.kind].STATIONS


def baseline(study: Study) -> np.ndarray:
    return baseline_values(study.vehicle, study.variables)


def tyres(block: RouteBlockSpec, vehicle: Vehicle) -> dict:
    """Per-axle tread geometry: the study's values, else the axle's tyre file, else the estimates (``optim.core._tread``)."""
    return tread.geometry(block.tyres, vehicle)


def tread_geometry(t: dict, vehicle: Vehicle) -> TreadGeometry:
    return TreadGeometry.from_dict({**{k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in t.items()},
                                    "axles": vehicle.axle_names})


def tread_masses(block: RouteBlockSpec, vehicle: Vehicle) -> np.ndarray:
    t = tyres(block, vehicle)
    return tread_mass(t["count"], t["tread_depth"], t["tread_width"], t["diameter"], t["density"])


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None  # None: no friction work, the tread never wears here


def entries(prob: DutyProblem, x: Design, routes: Sequence[Route], cases: Sequence[LoadCase], vehicle: Vehicle,
            block: RouteBlockSpec, t: dict) -> list[Evaluated]:
    """Design x on every route and load case: per axle friction work, wear, rubber loss and tread life."""
    totals = prob.totals_at(x, vehicle.n_axles)
    ab = block.abrasion.resolved()
    out = []
    for r in routes:
        for lc in cases:
            tot = totals[(r.name, lc.name)]
            work = tot["lateral_work"] + tot["longitudinal_work"]
            per_km = work / r.distance * 1000.0
            central, low_abrasion, high_abrasion = (
                tread_life_km(per_km, c, t["count"], t["tread_depth"], t["tread_width"], t["diameter"], t["density"])
                for c in (ab.coefficient_mg_per_kJ, ab.low_mg_per_kJ, ab.high_mg_per_kJ))
            axles = [AxleWear(
                name=a.name,
                friction_work=float(work[i]),
                lateral_friction_work=float(tot["lateral_work"][i]),
                longitudinal_friction_work=float(tot["longitudinal_work"][i]),
                friction_work_per_km=float(per_km[i]),
                friction_work_per_km_per_tyre=float(per_km[i] / t["count"][i]),
                wear=float(tot["wear"][i]),
                rubber_loss_g_per_1000km=float(rubber_loss_per_km(per_km[i], ab.coefficient_mg_per_kJ) * 1e6),
                rubber_loss_g_per_1000km_range=[float(rubber_loss_per_km(per_km[i], c) * 1e6)
                                                for c in (ab.low_mg_per_kJ, ab.high_mg_per_kJ)],
                tread_mass_kg=float(tread_mass(t["count"][i], t["tread_depth"][i], t["tread_width"][i], t["diameter"][i],
                                               t["density"])),
                tread_life_km=_finite(central[i]),
                tread_life_km_range=[_finite(high_abrasion[i]), _finite(low_abrasion[i])],
            ) for i, a in enumerate(lc.vehicle.axles)]
            first = min(range(len(axles)), key=lambda i: central[i])
            out.append(Evaluated(r.name, lc.name, r.share, lc.share, r.distance, axles, axles[first].name,
                                 axles[first].tread_life_km))
    return out


def short(e: Evaluated) -> BaselineWear:
    """The baseline's evaluation as the main design's entry shows it beside its own."""
    return BaselineWear([AxleWearShort(a.name, a.friction_work, a.wear, a.rubber_loss_g_per_1000km, a.tread_life_km)
                         for a in e.axles], e.first_worn_axle, e.first_worn_km)


def first_worn(evaluated: Sequence[Evaluated]) -> list[FirstWorn]:
    return [FirstWorn(e.route, e.load_case, e.first_worn_axle, e.first_worn_km) for e in evaluated]


def duty_life(evaluated: Sequence[Evaluated], names: Sequence[str]) -> DutyLife:
    """Over the whole duty cycle (route and load-case shares of distance): per-axle friction work and tread life."""
    def share(e: Evaluated) -> float:
        return e.route_share * e.load_case_share

    work = cast(np.ndarray, sum(share(e) * np.array([a.friction_work_per_km for a in e.axles]) for e in evaluated))
    life = cast(np.ndarray, sum(share(e) / np.array([a.tread_life_km or np.inf for a in e.axles]) for e in evaluated))
    life_km = [float(1.0 / v) if v > 0 else None for v in life]  # wear rates add: 1/life is per km
    band = [[float(1.0 / v) if v > 0 else None for v in
             cast(np.ndarray, sum(share(e) / np.array([a.tread_life_km_range[j] or np.inf for a in e.axles]) for e in evaluated))]
            for j in (0, 1)]
    first = int(np.argmax(life))
    return DutyLife(friction_work_per_km=work.tolist(), tread_life_km=life_km, first_worn_axle=names[first],
                    first_worn_km=life_km[first], axles=list(names), tread_life_km_range=[list(pair) for pair in zip(*band)])


def lock_refusals(study: Study, routes: Sequence[Route], cases: Sequence[LoadCase], x: Design,
                  longitudinal: LongitudinalSpec | None = None) -> list[str]:
    """Each route x load case whose first station needs more steer than a lock at design x (messages; [] drivable)."""
    out = []
    for i, r in enumerate(routes):
        for lc in cases:
            at = replace(lc, vehicle=vehicle_at(lc.vehicle, study.variables, np.asarray(x, float)))
            # the traction where the duty cycle puts it: the load case's drive split (optim.routes._duty.axle_data)
            drive = route_drive(lc.vehicle, longitudinal)
            out += [message for _, message in route_refusal(r, i, at, drive=drive)]
    return out


def steady_points(prob: DutyProblem, grid: np.ndarray) -> np.ndarray:
    """Which designs of the one-variable ``grid`` keep a steady state at every station (residual below RESIDUAL_TOL)."""
    residual = np.array(prob.residual_function().map(grid.size)(np.asarray(grid, float)[None, :])).ravel()
    return residual < RESIDUAL_TOL


def grid_scan(prob: DutyProblem, bounds: Sequence[float]) -> GridScan:
    """(grid, objective, steady) of the duty cycle over the one variable's bounds: evaluated once, read by the
    scan and the verdict (each station solved at SCAN_POINTS designs is most of the stage's time)."""
    grid = np.linspace(bounds[0], bounds[1], SCAN_POINTS)
    values = np.array(prob.functions()[0].map(SCAN_POINTS)(grid[None, :])).ravel()
    return grid, values, steady_points(prob, grid)  # steady: every station keeps its steady state


def scan(prob: DutyProblem, label: str, duty_optimum: Design | None, scanned: GridScan) -> DutyScan:
    """The duty-cycle objective on a grid over the one variable's bounds: brute-force evidence for IPOPT's optimum."""
    grid, values, steady = scanned
    feasible = np.ones(SCAN_POINTS, bool)
    for expr, lo, hi, _ in prob.constraints:  # the study's handling constraints, as IPOPT sees them
        g = np.array(ca.Function("g", [prob.d], [expr]).map(SCAN_POINTS)(grid[None, :])).reshape(-1, SCAN_POINTS)
        feasible &= np.all((g >= lo - 1e-9) & (g <= hi + 1e-9), axis=0)
    feasible &= steady
    best = int(np.argmin(np.where(feasible, values, np.inf)))
    return DutyScan(
        variable=label, grid=grid.tolist(), objective=values.tolist(), feasible=feasible.tolist(),
        grid_best=float(grid[best]), grid_best_objective=float(values[best]),
        without_steady_state=None if steady.all() else [float(g) for g in grid[~steady]],
        ipopt_at_or_below_grid=(None if duty_optimum is None
                                else bool(prob.objective_value(duty_optimum) <= values[best] * (1 + 1e-9))))


def verdict(prob: DutyProblem, study: Study, core: SolveResult, designs: dict[str, np.ndarray], cases: Sequence[LoadCase],
            vehicle: Vehicle, scanned: GridScan | None) -> Verdict:
    """Does the circle's finding survive the duty cycle? Worst axle at the baseline, and the optimum's place."""
    names = vehicle.axle_names
    core_is_circle = not core_is_route(study)  # under kind route the core's results are these routes', not a circle's
    circle = core.baseline.axle_wear if core_is_circle else None
    tot = prob.totals_at(designs["baseline"], vehicle.n_axles)
    per_m = cast(np.ndarray, sum(lc.share * r_share * tot[(r_name, lc.name)]["wear"] / dist
                                 for lc in cases for (r_name, r_share, dist) in prob.route_shares))
    place: dict[str, bool | float] = {}  # where the duty cycle's optimum lies against the circle's
    x_d, x_c, x_b = designs.get("duty_optimum"), designs.get("circle_optimum"), designs["baseline"]
    if x_d is not None and x_c is not None:
        lo, hi = prob.lower, prob.upper

        def inside(x: np.ndarray) -> bool:
            return bool(np.all((x > lo + 1e-6 * (hi - lo)) & (x < hi - 1e-6 * (hi - lo))))

        place = {"duty_optimum_interior": inside(x_d), "circle_optimum_interior": inside(x_c),
                 "same_direction_as_circle": bool(np.all(np.sign(x_d - x_b) == np.sign(x_c - x_b))),
                 "circle_optimum_extra_percent": 100 * (prob.objective_value(x_c) / prob.objective_value(x_d) - 1)}
    spread: dict[str, float] = {}
    core_scan = core.scan if core_is_circle else None
    if core_scan and scanned is not None and len(study.variables) == 1 and core_scan.variable == study.variables[0].label:
        _, duty_values, steady = scanned
        duty_values = duty_values[steady]  # designs that lose a station's steady state have no wear to compare
        circle_values = np.asarray(core_scan.objective, float)
        if duty_values.size and duty_values.min() > 0 and circle_values.min() > 0:  # a route without curves has no cornering wear to spread
            spread = {"circle_spread_percent": float(100 * (circle_values.max() / circle_values.min() - 1)),
                      "duty_spread_percent": float(100 * (duty_values.max() / duty_values.min() - 1))}
    return Verdict(circle_worst_axle=names[int(np.argmax(circle))] if circle else None,
                   duty_worst_axle=names[int(np.argmax(per_m))], duty_wear_per_m_baseline=per_m.tolist(),
                   **place, **spread)  # type: ignore[arg-type]  # the optional fields, set together
