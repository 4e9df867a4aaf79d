"""The route stage's report text, from its typed sections (``optim.routes._sections``): the lead (tread
life and the duty cycle's answer) and the section "Wear on real routes", one small function per part.
Conclusions are decided from the fields here, never stored as text.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from models.route_wear import tread_mass
from optim.analyses.bound._engine import CLOSED_FORM
from optim.core import _life as life
from optim.core._abrasion import C1_NOTE, is_heavy
from optim.objectives import MEASURES
from optim.reporting._numbers import rounding_text
from optim.routes import _lock as route_lock
from optim.routes._checks import RESIDUAL_TOL
from optim.routes._sections import (
    DutyBound,
    DutyBoundStopped,
    DutyLife,
    DutyScan,
    GlobalCheck,
    RouteDutyCycle,
    RouteEntry,
    RouteSummary,
    TreadGeometry,
)

if TYPE_CHECKING:
    from optim.study import Study

TITLE = "## Wear on real routes: duty cycle, load cases, tread life"


def _km(km: float | None) -> str:
    return f"{km:,.0f} km" if km is not None else "never"


def tread_sizes(t: TreadGeometry) -> str:
    """One sentence: each axle's tread width and diameter and where they came from."""
    groups: dict[str, list[str]] = {}  # axles with the same size and source share one entry
    for a, w, d, wf, df in zip(t.axles, t.tread_width, t.diameter, t.tread_width_from, t.diameter_from):
        groups.setdefault(f"{w:.4g} x {d:.5g} m ({wf if wf == df else wf + ', ' + df})", []).append(a)
    return "Tread width x diameter: " + "; ".join(f"{', '.join(axles)} {size}" for size, axles in groups.items()) + "."


def widened_text(r: RouteSummary) -> str:
    w = r.info["min_radius"]
    return (f"**{r.name}** follows the tightest path the vehicle can drive (`route.min_radius: vehicle`) where its "
            f"centre line is sharper than the steering lock allows: {w['stations']} stations, "
            f"{w['distance_before']:.1f} m of centre line driven as {w['distance_after']:.1f} m "
            f"({100 * w['share_of_distance']:.2f} % of the route's distance), radii widened by up to "
            f"{w['largest_radius_change']:.2f} m (the sharpest from {w['smallest_radius_before']:.2f} m to "
            f"{w['smallest_radius_after']:.2f} m).")


def speed_texts(r: RouteSummary) -> list[str]:
    """The data's speeds capped by the profile, or used as given beyond its limits."""
    out = []
    cap, warn = r.info.get("speed_capping"), r.info.get("speed_warning")
    if cap:
        out.append(f"**{r.name}**: the data's speeds are capped by the profile's acceleration, braking and lateral "
                   f"limits: {100 * cap['stations_changed_share']:.1f} % of the stations lowered, by at most "
                   f"{cap['largest_reduction_kmh']:.1f} km/h ({cap['mean_reduction_kmh']:.2f} km/h on average).")
    if warn:
        out.append(f"**Warning - {r.name}**: its speeds are used as given (`speeds: data`) and exceed the profile's "
                   "limits: " + "; ".join(f"{k.replace('_', ' ')} up to {w['largest']:.2f} m/s^2 (limit {w['limit']:g}, "
                                          f"{100 * w['stations_share']:.1f} % of the stations, first at {w['first_station_m']:.0f} m)"
                                          for k, w in warn.items()) + ".")
    return out


def routes_texts(duty: RouteDutyCycle) -> list[str]:
    """The routes, their widened curves, the designs that cannot drive them and their speeds' origin."""
    parts = ["Routes: " + "; ".join(f"**{r.name}** ({r.source}, {r.distance / 1000:.2f} km, {r.stations} stations, "
                                    f"share {r.share:g})" for r in duty.routes) + "."]
    parts += [widened_text(r) for r in duty.routes if r.info.get("min_radius", {}).get("stations")]
    for k, messages in (duty.steering_lock.items() if duty.steering_lock is not None else ()):
        if messages:
            parts.append(f"**Not drivable - {k}**: at this design a station needs more steer than a lock: "
                         + "; ".join(messages) + ".")
    for r in duty.routes:
        parts += speed_texts(r)
    return parts


def abrasion_text(duty: RouteDutyCycle, study: Study) -> str:
    ab = duty.abrasion_mg_per_kJ
    return (f"Rubber loss from friction work with an abrasion coefficient of {ab.coefficient_mg_per_kJ:g} mg/kJ "
            f"(range {ab.low_mg_per_kJ:g}-{ab.high_mg_per_kJ:g} mg/kJ; {ab.source}; see docs/wear-measures.md). "
            + (C1_NOTE + " " if is_heavy(study.vehicle) else "")
            + tread_sizes(duty.tyres))


def _drivable_everywhere(duty: RouteDutyCycle) -> list[str]:
    return [k for k, m in duty.steering_lock.items() if not m] if duty.steering_lock is not None else []


def optimum_text(duty: RouteDutyCycle) -> str:
    """IPOPT over the duty cycle: how it was solved, and each design's objective and first tyres to replace."""
    d, sol = duty.designs, duty.solver
    assert d.baseline is not None and sol is not None
    rows = ["| design | " + " | ".join(d.baseline) + f" | duty-cycle objective ({duty.aggregate}, {duty.measure}) [J/m] "
            "| first tyres to replace, duty cycle |",
            "|---|" + "---|" * (len(d.baseline) + 2)]
    for k, vals in d.items():
        lived: DutyLife = getattr(duty.duty_cycle_life, k)
        km = f"{lived.first_worn_axle} after {lived.first_worn_km:,.0f} km" if lived.first_worn_km else "never"
        rows.append(f"| {k} | " + " | ".join(f"{v:.4f}" for v in vals.values()) + f" | {getattr(duty.objective, k):.5g} | {km} |")
    multi = (f" Best of {sol.starts} IPOPT starts (scrambled Sobol in the bounds), {sol.converged} converged; "
             f"their optima differ by at most {100 * sol.objective_spread:.2g} % in the objective."
             ) if sol.starts is not None and sol.objective_spread is not None else ""
    everywhere = _drivable_everywhere(duty)
    lock_note = (f" Each locked axle's inner road-wheel angle is a constraint at the {sol.lock_stations} distinct curved "
                 f"station{'s' if sol.lock_stations != 1 else ''} that can come near its lock (every station is checked at the optimum; docs/routes.md)"
                 + (f": {' and '.join(everywhere)} need no more than the lock anywhere." if everywhere else ".")
                 if sol.lock_stations else "")
    life_note = (" `tread_life_optimum` is a second IPOPT solve that minimises the largest axle's friction work per kg "
                 "of usable tread, i.e. keeps the first tyres longest." if d.tread_life_optimum is not None else "")
    derivatives = ("exact first and second derivatives through every station" if sol.hessian == "exact"
                   else "exact gradients through every station, IPOPT's limited-memory Hessian")
    return (f"IPOPT over the whole duty cycle ({derivatives}): {sol.status}, "
            f"{sol.iterations} iterations.{multi}{lock_note}{life_note}\n\n" + "\n".join(rows))


def global_check_text(g: GlobalCheck) -> str:
    verdict = ("agrees with IPOPT's optimum" if g.agrees else
               f"**disagrees**: it is {100 * g.relative_gap:.3g} % below IPOPT's optimum, which is therefore only local")
    return (f"Global check (optuna TPE, {g.trials} trials, seed {g.seed}, {g.feasible_trials} feasible; then IPOPT "
            f"from its best trial): best trial {g.best_trial.objective:.5g}, polished {g.polish.objective:.5g} "
            f"({g.polish.status}) against IPOPT's {g.ipopt_objective:.5g} J/m; relative gap "
            f"{100 * g.relative_gap:.2g} %, designs {g.design_distance:.3g} apart: the global search {verdict}.")


def circle_texts(duty: RouteDutyCycle, study: Study) -> list[str]:
    """The circle's optimum on the duty cycle, what its lock was checked on, and whether the circle's finding survives it."""
    d, f, v = duty.designs, duty.objective, duty.verdict
    parts = []
    if f.circle_optimum is not None and f.duty_optimum is not None:
        more = 100 * (f.circle_optimum / f.duty_optimum - 1)  # below 0 only for a design beyond a lock (route_lock.circle_note)
        refused = duty.steering_lock.circle_optimum if duty.steering_lock is not None else None
        parts.append(f"The circle's optimum {'costs' if more >= 0 else 'wears'} {abs(more):.2f} % {'more' if more >= 0 else 'less'} "
                     "on the duty cycle than the duty cycle's own optimum." + route_lock.circle_note(refused, study.vehicle))
    if v is None or v.duty_optimum_interior is None:
        return parts
    # the verdict places the optimum only with both the duty cycle's and the circle's
    assert d.baseline is not None and d.circle_optimum is not None and d.duty_optimum is not None
    moves = ", ".join(f"{k} {d.baseline[k]:.4f} -> circle {d.circle_optimum[k]:.4f}, duty cycle {d.duty_optimum[k]:.4f}"
                      for k in d.baseline)
    parts.append(
        "**Does the circle's finding survive this duty cycle?** The paper concludes that a vehicle with two steered "
        "axles has an optimal steering relation between them. Over the duty cycle there is one too "
        f"({'inside' if v.duty_optimum_interior else 'at'} the bounds), "
        f"{'in the same direction from the baseline as' if v.same_direction_as_circle else 'in the opposite direction from'} "
        f"the circle's ({moves}"
        + ("" if v.circle_optimum_interior is not False else "; the circle's lies on a bound")
        + "); but it is not the circle's: the circle's optimum wears "
        f"{v.circle_optimum_extra_percent:.1f} % more over the duty cycle. At the baseline the axle with the most Eq. 11 "
        f"wear per metre is {v.duty_worst_axle} on the duty cycle and {v.circle_worst_axle or '?'} on the circle."
        + (f" Across the bounds the circle's objective changes by {v.circle_spread_percent:.0f} %, the duty cycle's by "
           f"{v.duty_spread_percent:.0f} %." if v.duty_spread_percent is not None else ""))
    return parts


def life_text(duty: RouteDutyCycle) -> str | None:
    """Least wear is not longest tyre life: the first tyres to replace at the index's optimum and at the life's."""
    lives = duty.duty_cycle_life
    base, least, longest = lives.baseline, lives.duty_optimum, lives.tread_life_optimum
    if base is None or least is None or longest is None:
        return None
    base_km, least_km, longest_km = base.first_worn_km, least.first_worn_km, longest.first_worn_km
    if not (base_km and least_km and longest_km):
        return None
    counts = dict(zip(duty.tyres.axles, duty.tyres.count))
    fewest = " (an axle with the fewest tyres)" if counts[least.first_worn_axle] == min(counts.values()) else ""
    return (("**Least wear is not longest tyre life.** " if least_km < 0.95 * base_km else "")
            + "The Eq. 11 index weighs each axle's friction work by its load, not by how much tread its tyres carry. "
            f"At the index's optimum the first tyres to replace are {least.first_worn_axle}'s{fewest}, after {least_km:,.0f} km "
            f"({'shorter' if least_km < base_km else 'longer'} than the baseline's {base_km:,.0f} km); the design that keeps "
            f"the first tyres longest (tread_life_optimum) gets {longest_km:,.0f} km.")


def bound_text(b: DutyBound | DutyBoundStopped) -> str | None:
    """The convex bound at the main design: what active steering could still save (None: no finite bound)."""
    if isinstance(b, DutyBoundStopped):
        return (b.stopped.sentence("the convex bound's solver finished")
                + " An unconverged iterate bounds nothing: no bound is reported.")
    if not np.isfinite(b.fun):
        return None
    unit = MEASURES[b.measure].UNIT.replace("N m", "J/m")  # the index per metre driven (S = 1 m)
    what = "Eq. 11 wear" if MEASURES[b.measure].BASIS == "index" else "objective (lateral and longitudinal friction work)"
    reason = b.basis.reason or "the routes are solved on the exact kinematics"
    how = (f"cvxpy {b.solver}, {b.status}" if b.solver != CLOSED_FORM
           else "in closed form: one feasible steering per station, or no lateral demand")
    return (f"Convex bound (`optim.analyses.bound._engine.route_bound`, {how}): if "
            f"{', '.join(b.steerable)} steered freely at each of the {b.stations} stations of every route and "
            f"load case, the duty cycle's {b.aggregate} {b.measure} {what} would be at least "
            f"{b.fun:.5g} {unit}; the fixed linkage of the {b.design} ({b.objective:.5g} {unit}) is "
            + (f"{b.gap_percent:.3g} % above it" if b.gap_percent is not None else "not above it (no cornering wear)")
            + f" (equilibrium residual {rounding_text(b.equilibrium_residual)} of M g). "
            "What active steering could still save on these routes, for these vehicles."
            + (f" The bound is the linear small-angle model's and does not bound this objective: {reason} "
               "(docs/wear-measures.md)." if b.applies is False else ""))


def scan_texts(sc: DutyScan, study: Study) -> list[str]:
    verdict = "at or below" if sc.ipopt_at_or_below_grid else "ABOVE"
    return ["![duty-cycle objective" + ("" if study.maneuver.kind == "route" else " and the circle's")
            + " against the design variable](route_duty_cycle_scan.png)",
            f"Brute force: the duty-cycle objective on {len(sc.grid)} points of {sc.variable} is lowest, among "
            f"the points that meet the study's constraints, at {sc.grid_best:.4f} ({sc.grid_best_objective:.5g} J/m); "
            f"IPOPT's optimum is {verdict} every such grid value."]


def duty_texts(duty: RouteDutyCycle, study: Study) -> list[str]:
    """What the duty cycle's optimisation found: the optimum, its checks, the circle's, tread life, bound and scan."""
    parts = [optimum_text(duty)]
    if duty.global_check is not None:
        parts.append(global_check_text(duty.global_check))
    parts += circle_texts(duty, study)
    if duty.designs.tread_life_optimum is not None:
        text = life_text(duty)
        parts += [text] if text else []
    if duty.bound is not None:
        text = bound_text(duty.bound)
        parts += [text] if text else []
    if duty.scan is not None:
        parts += scan_texts(duty.scan, study)
    return parts


def axle_table(entries: Sequence[RouteEntry]) -> str:
    rows = ["| route | load case | axle | friction work [kJ/km] | per tyre [kJ/km] | rubber loss [g/1000 km] | tread life [km] |",
            "|---|---|---|---|---|---|---|"]
    for e in entries:
        for a in e.axles:
            km = f"{a.tread_life_km:,.0f}" if a.tread_life_km is not None else "no wear"
            rows.append(f"| {e.route} | {e.load_case} | {a.name} | {a.friction_work_per_km / 1000:.3g} | "
                        f"{a.friction_work_per_km_per_tyre / 1000:.3g} | {a.rubber_loss_g_per_1000km:.3g} | {km} |")
    return "\n".join(rows)


def wheel_table(entries: Sequence[RouteEntry]) -> str:
    """Each axle's outer and inner wheels (two-track model): lateral and longitudinal friction work per km."""
    rows = ["| route | load case | axle | outer: lateral [kJ/km] | outer: longitudinal [kJ/km] (twin scrub) "
            "| inner: lateral [kJ/km] | inner: longitudinal [kJ/km] (twin scrub) |", "|---|---|---|---|---|---|---|"]
    for e in entries:
        for a in e.wheel_friction_work or []:
            o, i = a.outer, a.inner
            rows.append(f"| {e.route} | {e.load_case} | {a.axle} | {o.lateral_per_km / 1000:.3g} | "
                        f"{o.longitudinal_per_km / 1000:.3g} ({o.twin_scrub_per_km / 1000:.3g}) | "
                        f"{i.lateral_per_km / 1000:.3g} | {i.longitudinal_per_km / 1000:.3g} "
                        f"({i.twin_scrub_per_km / 1000:.3g}) |")
    return ("Per wheel (two-track model, the design above): each axle's wheels on the outer and on the inner side of "
            "the turns (docs/routes.md); the two sides sum to the axle's friction work.\n\n" + "\n".join(rows))


def first_worn_text(entries: Sequence[RouteEntry], duty: RouteDutyCycle) -> str:
    worst = [f"- {e.route}, {e.load_case}: **{e.first_worn_axle}** first, after " + _km(e.first_worn_km) for e in entries]
    dl: DutyLife = getattr(duty.duty_cycle_life, entries[0].design)
    worst.append(f"- **the whole duty cycle** (shares of distance): **{dl.first_worn_axle}** first, after "
                 + _km(dl.first_worn_km))
    return (f"Which axle's tyres need replacing first ({entries[0].design}, central abrasion coefficient):\n"
            + "\n".join(worst))


def figure_links(duty: RouteDutyCycle) -> list[str]:
    parts = ["![tread life per axle, route and load case](route_tread_life.png)"]
    for r in duty.routes:
        if r.has_map:
            parts.append(f"![{r.name}: the route coloured by friction work rate](route_{r.name}_map.png)")
        parts.append(f"![{r.name}: friction work rate per axle and speed against distance](route_{r.name}_wear_rate.png)")
    return parts


def residual_text(duty: RouteDutyCycle) -> str | None:
    lost = [k for k, r in duty.station_residual.items() if not r < RESIDUAL_TOL] if duty.station_residual is not None else []
    if not lost:
        return None
    return (f"**No steady state at every station** for {', '.join(lost)}: some stations' equilibrium residual "
            f"exceeds {RESIDUAL_TOL:g} of M g, so their wear is not a steady state's (results.json "
            "`route_duty_cycle.station_residual`).")


def low_speed_text(entries: Sequence[RouteEntry], study: Study) -> str:
    rows = ["| route | load case | friction work below 15 m radius | distance below 15 m | friction work below 20 km/h "
            "| distance below 20 km/h |", "|---|---|---|---|---|---|"]
    for e in entries:
        sh = e.low_speed_share
        rows.append(f"| {e.route} | {e.load_case} | {100 * sh.radius_below_15_m:.1f} % | "
                    f"{100 * sh.distance_share_radius_below_15_m:.1f} % | {100 * sh.speed_below_20_kmh:.1f} % | "
                    f"{100 * sh.distance_share_speed_below_20_kmh:.1f} % |")
    return (f"Where the friction work is done ({entries[0].design}, kinematics `{study.vehicle.kinematics}`; "
            "docs/kinematics.md): the share of each route's friction work from its tight and its slow stations, beside "
            "their share of the distance.\n\n" + "\n".join(rows))


def markdown(entries: Sequence[RouteEntry], duty: RouteDutyCycle, study: Study) -> str:
    """The report's section on the routes, from the stage's typed results."""
    parts = [TITLE, *routes_texts(duty)]
    parts.append("Load cases: " + "; ".join(f"**{c.name}** ({c.mass:.0f} kg, share {c.share:g})" for c in duty.load_cases) + ".")
    parts.append(abrasion_text(duty, study))
    if duty.designs.duty_optimum is not None:
        parts += duty_texts(duty, study)
    parts.append(axle_table(entries))
    if any(e.wheel_friction_work is not None for e in entries):
        parts.append(wheel_table(entries))
    parts += figure_links(duty)
    parts.append(first_worn_text(entries, duty))
    residual = residual_text(duty)
    parts += [residual] if residual else []
    parts.append(low_speed_text(entries, study))
    return "\n\n".join(parts)


def lead(duty: RouteDutyCycle, study: Study) -> str:
    """The report's first lines: tread life per axle over the duty cycle and the first tyres to replace
    (``optim.core._life``), then the duty cycle's answer (the question of a route study is the duty cycle): the
    design of least wear, its first tyres to replace against the baseline's, and the design that keeps
    them longest. Both read ``duty_cycle_life``, so they name the same tyres and distances."""
    t, lives = duty.tyres, duty.duty_cycle_life
    kg = tread_mass(1.0, np.array(t.tread_depth), np.array(t.tread_width), np.array(t.diameter), t.density)
    designs = {}
    for k in ("duty_optimum", "tread_life_optimum", "circle_optimum", "baseline"):
        d: DutyLife | None = getattr(lives, k)
        if d is None:
            continue
        designs[k.replace("_", " ")] = [
            life.AxleLife(a, float(n), float(w) / 1000.0 / n, float(m), km, list(band))
            for a, n, w, m, km, band in zip(d.axles, t.count, d.friction_work_per_km, kg, d.tread_life_km,
                                            d.tread_life_km_range)]
    basis = ("Basis: lateral and longitudinal friction work over the duty cycle (routes and load cases by their shares "
             "of distance).")
    text = life.lead(designs, study.block("route").abrasion.resolved(), is_heavy(study.vehicle), basis)
    answer = answer_text(duty)
    return text if answer is None else f"{text}\n\n{answer}"


def _first(x: DutyLife | None) -> str:
    return f"{x.first_worn_axle}'s, after {x.first_worn_km:,.0f} km" if x is not None and x.first_worn_km else "none"


def answer_text(duty: RouteDutyCycle) -> str | None:
    """The duty cycle's answer: the design of least wear against the baseline (None: nothing optimised)."""
    d, f, lives = duty.designs, duty.objective, duty.duty_cycle_life
    if d.duty_optimum is None:
        return None
    assert d.baseline is not None and f.baseline is not None and f.duty_optimum is not None  # every run has its baseline
    what = "worst-axle" if duty.measure == "max_axle" else "total"
    design = "; ".join(f"**{k} = {v:.4f}** (original {d.baseline[k]:.4f})" for k, v in d.duty_optimum.items())
    pct = 100.0 * (f.duty_optimum / f.baseline - 1.0) if f.baseline else float("nan")
    answer = (f"**Over the duty cycle** ({', '.join(r.name for r in duty.routes)}; load cases "
              f"{', '.join(c.name for c in duty.load_cases)}) the least {what} wear is at {design}: "
              f"{f.baseline:.5g} -> {f.duty_optimum:.5g} J/m ({pct:+.2f} %). Its first tyres to replace are "
              f"{_first(lives.duty_optimum)} (at the baseline: {_first(lives.baseline)})")
    longest = lives.tread_life_optimum
    if d.tread_life_optimum is not None and longest is not None and longest.first_worn_km:
        answer += ("; the design that keeps the first tyres longest, "
                   + ", ".join(f"{k} = {v:.4f}" for k, v in d.tread_life_optimum.items())
                   + f", replaces them after {longest.first_worn_km:,.0f} km")
    answer += "."
    if f.circle_optimum is not None:
        answer += (f" The optimum below is the core maneuver's (the circle's), not the duty cycle's: over the duty cycle "
                   f"it wears {100 * (f.circle_optimum / f.duty_optimum - 1):.2f} % more.")
    return answer
