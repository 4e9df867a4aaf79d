"""The route answer on the axles' Magic Formula tyres: the baseline and the duty-cycle optimum (both found on
linear tyres) with every station solved again on the tyre files the Tyres section uses (``models.axles.on_tyre_model``,
the study's kinematics; Newton-solved stations, ``optim.routes._newton``).

Per route and load case: the stations without a Magic Formula steady state, each axle's friction work on both
tyre models, and the share of the friction work done at stations where the two differ by more than FLAG. Over
the duty cycle: the objective on both models at both designs, so whether the linear optimum's saving holds.
A vehicle with an axle without a tyre file (or a load case with a lifted axle) is not checked.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from models.axles import on_tyre_model
from optim.objectives import MEASURES, axle_scale
from optim.results import Section
from optim.routes import Route
from optim.routes import _duty as duty
from optim.routes._checks import RESIDUAL_TOL
from optim.routes._loadcases import LoadCase
from optim.routes._stations import Values, station_values

if TYPE_CHECKING:
    from optim.routes._spec import RouteBlockSpec
    from optim.study import Study

FLAG = 0.05  # a station's friction work (all axles) flagged where Magic Formula and linear differ by more
DESIGNS = ("baseline", "duty_optimum")


@dataclass(frozen=True)
class AxleWorkOnBoth(Section):
    """One axle's friction work (lateral and longitudinal) over the route [J] on both tyre models."""

    name: str
    friction_work_linear: float
    friction_work_magic_formula: float


@dataclass(frozen=True)
class CaseOnMagicFormula(Section):
    """One route, load case and design on Magic Formula tyres against linear ones."""

    route: str
    load_case: str
    design: str
    axles: list[AxleWorkOnBoth]
    stations_without_steady_state: int
    without_steady_state_distance_share: float
    # the station without a steady state of the largest lateral acceleration (None: every station has one)
    worst_curvature: float | None
    worst_speed: float | None
    # share of the linear friction work done at stations whose Magic Formula friction work differs by more than
    # ``flag`` (or that have no Magic Formula steady state)
    flagged_work_share: float
    OPTIONAL = ("worst_curvature", "worst_speed")


@dataclass(frozen=True)
class RouteMagicFormula(Section):
    """results.json ``route_magic_formula``: the duty cycle's designs re-evaluated on the axles' tyre files."""

    basis: str
    kinematics: str
    flag: float
    objective_linear: dict[str, float]  # design -> duty-cycle objective on linear tyres
    objective_magic_formula: dict[str, float | None]  # None: a station without a Magic Formula steady state
    saving_linear_percent: float | None  # the duty optimum against the baseline (negative: less wear)
    saving_magic_formula_percent: float | None
    saving_holds: bool | None  # the optimum wears less than the baseline on Magic Formula tyres too
    cases: list[CaseOnMagicFormula]


def magic_formula_cases(cases: Sequence[LoadCase]) -> tuple[list[LoadCase] | None, str | None]:
    """The load cases on each axle's tyre file, or (None, why not)."""
    out = []
    for lc in cases:
        if any(a.load <= 0 for a in lc.vehicle.axles):
            return None, f"load case '{lc.name}' lifts an axle (a Magic Formula tyre at no load has no stiffness)"
        try:
            out.append(replace(lc, vehicle=on_tyre_model(lc.vehicle, "magic_formula")))
        except ValueError as exc:
            return None, str(exc)
    return out, None


def station_work(st: Values, route: Route) -> np.ndarray:
    """Per axle and station the friction work [J] (n_axles x n)."""
    return (st["lateral_work"] + st["longitudinal_work"]) * route.ds


def objective(totals: dict[tuple[str, str], dict], routes: Sequence[Route], cases: Sequence[LoadCase],
              block: RouteBlockSpec, measure: str, study: Study) -> float:
    """The duty-cycle objective (``optim.routes._duty.build``'s, in numbers) from per-axle route totals [J]."""
    per_case = []
    for lc in cases:
        w = 0.0
        for r in routes:
            t = totals[(r.name, lc.name)]
            work = t["lateral_work"] + t["longitudinal_work"]
            q = t["wear"] if MEASURES[measure].BASIS == "index" else work * axle_scale(measure, study.objective)
            w = w + r.share * np.asarray(q, float) / r.distance
        per_case.append(np.asarray(w)[list(study.objective.axles)])
    return max(float(t) for t in duty.objective_terms(per_case, cases, block, measure))


def totals_of(st: Values, route: Route) -> dict:
    return {k: (st[k] * route.ds).sum(axis=1) for k in ("lateral_work", "longitudinal_work", "wear")}


def _case(route: Route, lc: LoadCase, design: str, lin: Values, mf: Values, ok: np.ndarray) -> CaseOnMagicFormula:
    w_lin, w_mf = station_work(lin, route), station_work(mf, route)
    total_lin, total_mf = w_lin.sum(axis=0), w_mf.sum(axis=0)
    flagged = ~ok | (np.abs(total_mf - total_lin) > FLAG * np.abs(total_lin))
    all_work = float(total_lin.sum())
    worst = None
    if not ok.all():
        bad = np.flatnonzero(~ok)
        worst = int(bad[np.argmax(route.speed[bad] ** 2 * np.abs(route.curvature[bad]))])
    names = lc.vehicle.axle_names
    return CaseOnMagicFormula(
        route=route.name, load_case=lc.name, design=design,
        axles=[AxleWorkOnBoth(n, float(a), float(b)) for n, a, b in zip(names, w_lin.sum(axis=1), w_mf.sum(axis=1))],
        stations_without_steady_state=int((~ok).sum()),
        without_steady_state_distance_share=float(route.ds[~ok].sum() / route.distance),
        worst_curvature=None if worst is None else float(route.curvature[worst]),
        worst_speed=None if worst is None else float(route.speed[worst]),
        flagged_work_share=float(total_lin[flagged].sum() / all_work) if all_work > 0 else 0.0)


def _percent(base: float | None, opt: float | None) -> float | None:
    return None if base is None or opt is None or base <= 0 else 100.0 * (opt / base - 1.0)


def evaluate(study: Study, routes: Sequence[Route], cases: Sequence[LoadCase], block: RouteBlockSpec, measure: str,
             designs: dict[str, np.ndarray]) -> tuple[RouteMagicFormula | None, str | None]:
    """The designs ``baseline`` and ``duty_optimum`` (where given) on both tyre models; (None, why) without tyre files."""
    mf_cases, why = magic_formula_cases(cases)
    if mf_cases is None:
        return None, why
    rows, obj_lin, obj_mf = [], {}, {}
    for design in (d for d in DESIGNS if d in designs):
        x = designs[design]
        lin_totals, mf_totals, steady = {}, {}, True
        for r in routes:
            for lc, mlc in zip(cases, mf_cases):
                lin = station_values(x, r, lc, block, study)
                mf = station_values(x, r, mlc, block, study)
                ok = np.asarray(mf["residual"]).ravel() < RESIDUAL_TOL
                steady &= bool(ok.all())
                rows.append(_case(r, lc, design, lin, mf, ok))
                lin_totals[(r.name, lc.name)], mf_totals[(r.name, lc.name)] = totals_of(lin, r), totals_of(mf, r)
        obj_lin[design] = objective(lin_totals, routes, cases, block, measure, study)
        obj_mf[design] = objective(mf_totals, routes, cases, block, measure, study) if steady else None
    saving_lin = _percent(obj_lin["baseline"], obj_lin.get("duty_optimum"))
    saving_mf = _percent(obj_mf["baseline"], obj_mf.get("duty_optimum"))
    holds = None if saving_lin is None or saving_mf is None else bool(saving_mf < 0) == bool(saving_lin < 0)
    kinematics = study.vehicle.kinematics
    # the tyres see each side's load where the CG is above the ground (models.nonlinear), as in the Tyres section
    transfer = " with lateral load transfer" if study.vehicle.cg_height > 0 else ""
    return RouteMagicFormula(
        basis=f"the axles' tyre files (Magic Formula{transfer}), {kinematics} kinematics, objective {measure} "
              f"({block.objective.aggregate})",
        kinematics=kinematics, flag=FLAG, objective_linear=obj_lin, objective_magic_formula=obj_mf,
        saving_linear_percent=saving_lin, saving_magic_formula_percent=saving_mf, saving_holds=holds, cases=rows), None


def lead(mf: RouteMagicFormula | None) -> str | None:
    """One line beside the route answer: does it hold on Magic Formula tyres, and how much of the work rests on
    stations where the linear tyre is off (None: not checked; the report's paragraph says why)."""
    if mf is None:
        return None
    main = "duty_optimum" if "duty_optimum" in mf.objective_linear else "baseline"
    rows = [c for c in mf.cases if c.design == main]
    shares = [100 * c.flagged_work_share for c in rows]
    missing = sum(c.stations_without_steady_state for c in rows)
    if mf.saving_linear_percent is not None and mf.saving_magic_formula_percent is not None:
        head = (f"On the axles' Magic Formula tyres the same duty optimum changes the objective by "
                f"{mf.saving_magic_formula_percent:+.2f} % (linear {mf.saving_linear_percent:+.2f} %): the saving "
                + ("holds" if mf.saving_holds else "does NOT hold"))
    elif mf.objective_magic_formula[main] is None:
        head = f"On the axles' Magic Formula tyres {missing} stations have no steady state: no objective there"
    else:
        head = (f"On the axles' Magic Formula tyres the {main.replace('_', ' ')}'s objective is "
                f"{mf.objective_magic_formula[main]:.4g} (linear {mf.objective_linear[main]:.4g})")
    span = f"{min(shares):.1f}" if len(shares) == 1 else f"{min(shares):.1f} to {max(shares):.1f}"
    return (f"{head}; {span} % of the friction work per route and load case is done "
            f"at stations where the two tyre models' friction work differs by more than {100 * mf.flag:.0f} %, where the "
            "linear tyre does not stand for the tyre file.")


def markdown(mf: RouteMagicFormula | None, why: str | None) -> str:
    """The report's paragraph next to the route answer."""
    if mf is None:
        return f"**On Magic Formula tyres:** not checked: {why}."
    lines = [f"**On Magic Formula tyres** ({mf.basis}; the designs are the linear duty cycle's):"]
    for design, lin in mf.objective_linear.items():
        m = mf.objective_magic_formula[design]
        lines.append(f"- {design.replace('_', ' ')}: objective [J/m] {lin:.2f} linear, "
                     + ("no steady state at every station on Magic Formula" if m is None else f"{m:.2f} Magic Formula"))
    if mf.saving_linear_percent is not None:
        lines.append(f"- the duty optimum's change against the baseline: {mf.saving_linear_percent:+.2f} % linear, "
                     + ("undefined" if mf.saving_magic_formula_percent is None
                        else f"{mf.saving_magic_formula_percent:+.2f} % Magic Formula")
                     + ("" if mf.saving_holds is None else ("; the saving holds" if mf.saving_holds
                                                           else "; the saving does NOT hold")) + ".")
    lines.append("")
    lines.append(f"| route | load case | design | stations without MF steady state | their distance share | "
                 f"work at stations off by > {100 * mf.flag:.0f} % | friction work per axle, linear / MF [kJ] |")
    lines.append("|---|---|---|---|---|---|---|")
    for c in mf.cases:
        work = ", ".join(f"{a.name} {a.friction_work_linear / 1e3:.1f} / {a.friction_work_magic_formula / 1e3:.1f}"
                         for a in c.axles)
        worst = ""
        if c.worst_curvature is not None and c.worst_speed is not None:
            bend = f"radius {1 / abs(c.worst_curvature):.3g} m" if c.worst_curvature else "straight on a crossfall"
            worst = f" (worst: {bend} at {c.worst_speed * 3.6:.3g} km/h)"

        lines.append(f"| {c.route} | {c.load_case} | {c.design.replace('_', ' ')} | {c.stations_without_steady_state}{worst} | "
                     f"{100 * c.without_steady_state_distance_share:.2f} % | {100 * c.flagged_work_share:.1f} % | {work} |")
    lines.append("")
    lines.append("A duty-cycle optimum on Magic Formula tyres is not solved here.")
    return "\n".join(lines)
