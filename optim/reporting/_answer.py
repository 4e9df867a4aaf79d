"""The run's answer in two lines, printed when ``python -m optim.run`` ends.

The first line is what the study asks (for a route study: the duty cycle's optimum and its first
tyres to replace, since the duty cycle is the question and the circle only its core maneuver); the
second says what the answer rests on and where the report is.
"""
from __future__ import annotations

from types import SimpleNamespace
from typing import TYPE_CHECKING, cast

from optim.objectives import MEASURES, every_axle_value
from optim.results import RunResult

if TYPE_CHECKING:
    from optim.analyses.variants._stage import VariantsSection
    from optim.results import SolveResult
    from optim.stages._route import RouteDutyCycle
    from optim.study import Objective


def _pct(new: float, old: float) -> str:
    return f"{100.0 * (new - old) / old:+.2f} %" if old else "-"


def _design(design: dict, original: dict | None = None) -> str:
    text = ", ".join(f"{k} = {v:.5g}" for k, v in design.items())
    if original:
        text += " (original " + ", ".join(f"{original[k]:.5g}" for k in design) + ")"
    return text


WHAT = {"total": "total wear", "max_axle": "worst-axle wear", "friction_work": "friction work",
        "max_axle_friction_work": "worst axle's friction work", "max_tyre_friction_work": "worst friction work per tyre",
        "tread_life": "worst friction work per kg of tread"}


def _what(measure: str) -> str:
    return WHAT.get(measure, measure)


def _unit(measure: str, per_metre: bool = False) -> str:
    """The measure's unit (``optim.objectives``); a duty cycle's Eq. 11 index is per metre driven (S = 1 m): J/m."""

    unit = MEASURES[measure].UNIT if measure in MEASURES else "N m"
    return "J/m" if per_metre and unit == "N m" else unit


def _axle_values(core: SolveResult) -> list:
    """Each axle's sum under the core's measure at the baseline (``optim.objectives.every_axle_value``)."""


    spec, base = core.objective_spec, core.baseline
    objective = cast("Objective", SimpleNamespace(tyres=spec.tyres, tread_mass=spec.tread_mass))  # its per-axle parts
    return list(every_axle_value(spec.measure, base.axle_wear, base.extra.get("axle_friction_work"), objective))


def route_lines(duty: RouteDutyCycle, report: str) -> list[str] | None:
    """The duty cycle's answer (``RouteDutyCycle``), or None when the route block did not optimise."""
    d, f = duty.designs, duty.objective
    life = duty.duty_cycle_life.duty_optimum  # given with the optimum, as its objective
    if d.duty_optimum is None or life is None or f.duty_optimum is None or f.baseline is None:
        return None
    first = (f"first tyres to replace: {life.first_worn_axle}'s, after {life.first_worn_km:,.0f} km"
             if life.first_worn_km else "no tyre wears out")
    line1 = (f"answer: over the duty cycle, {_design(d.duty_optimum, d.baseline)}: {_what(duty.measure)} "
             f"{f.baseline:.5g} -> {f.duty_optimum:.5g} {_unit(duty.measure, per_metre=True)} "
             f"({_pct(f.duty_optimum, f.baseline)}); {first}")
    rest = []
    if d.tread_life_optimum is not None:
        longest = duty.duty_cycle_life.tread_life_optimum
        if longest is not None and longest.first_worn_km:
            rest.append(f"{_design(d.tread_life_optimum)} keeps the first tyres longest ({longest.first_worn_km:,.0f} km)")
    if d.circle_optimum is not None and f.circle_optimum is not None:
        rest.append(f"the circle's optimum wears {100 * (f.circle_optimum / f.duty_optimum - 1):.2f} % more here")
    return [line1, "; ".join([*rest, f"report: {report}"])]


def core_lines(core: SolveResult, report: str) -> list[str]:
    """The core's answer: the optimum against the original, or the baseline without a design block."""
    measure = core.objective_spec.measure
    base = core.baseline
    opt = core.optimum
    if opt is None:
        names = core.vehicle.axle_names
        values = _axle_values(core)
        worst = max(range(len(names)), key=lambda i: values[i])
        return [f"answer: {_what(measure)} {base.objective:.6g} {_unit(measure)} under {core.maneuver.kind}; the worst axle is "
                f"{names[worst]} ({values[worst]:.6g} {_unit(measure)})", f"report: {report}"]
    line1 = (f"answer: {_design(opt.design, opt.design_baseline)}: {_what(measure)} {base.objective:.6g} -> "
             f"{opt.objective:.6g} {_unit(measure)} ({_pct(opt.objective, base.objective)}) under {core.maneuver.kind}, "
             f"IPOPT {opt.solver.status}")
    b = opt.beyond_bounds
    crit = opt.evaluation.handling.critical_speed
    rests = f"it oversteers (critical speed {crit:.3g} m/s); " if crit is not None else ""
    if b is not None and b.success and b.objective < opt.objective * (1 - 1e-9):
        rests += (f"it sits on a bound of the study file: past it, {_design(b.design)} gives "
                 f"{b.objective_change_percent:+.2f} %; ")
    elif opt.solver.active_bounds:
        rests += "it sits on a bound of the study file, and nothing better lies past it; "
    return [line1, f"{rests}report: {report}"]


def verdict_lines(section: VariantsSection, report: str) -> list[str] | None:
    """A finding's verdict (a variants or transient stage: the study judges a claim of the seed paper)."""
    verdict = getattr(section, "verdict", "")
    if not verdict:
        return None
    finding = getattr(section, "finding", None) or "the claim"
    claim = " ".join(str(section.claim or "").split())  # one line, however the study file wrapped it
    return [f"answer: {finding}: {verdict}", f"claim: {claim}; report: {report}"]


def lines(done: RunResult) -> list[str]:
    """Two lines: the answer, and what it rests on with the report's path."""
    report = str(done.out / "report.md")
    for key in ("variants", "transient"):  # a study that judges a finding answers with its verdict
        stage = done.stages.get(key)
        found = verdict_lines(stage.data, report) if stage is not None else None
        if found is not None:
            return found
    route = done.stages.get("route")
    duty = route.sections.get("route_duty_cycle") if route is not None and route.sections else None
    if duty is not None:
        found = route_lines(duty, report)
        if found is not None:
            return found
    return core_lines(done.core, report)
