"""report.md and its figures, built from the core's typed results (``optim.results.SolveResult``: the
sections of results.json) and the stages' report sections."""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from models.maneuvers import KINDS as MANEUVER_KINDS
from models.roll import ROLL_ANGLE_RANGE
from optim.core._evaluate import VALIDITY_FLAG
from optim.core._optimize import FLAT_TOL
from optim.objectives import MEASURES
from optim.objectives import label as measure_label
from optim.reporting import _plots as plots
from optim.reporting._mdtext import md_text
from optim.results import SolveResult

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.results import Optimum


def _optimum(res: SolveResult) -> Optimum:
    """The optimum, for the parts of the report drawn only for a study that has one (design variables)."""
    if res.optimum is None:
        raise ValueError(f"study {res.study}: no optimum (no design variables)")
    return res.optimum


def _fmt(v: float | str | None, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if not math.isfinite(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:.{digits}g}"


def _pct(new: float, old: float) -> str:
    return f"{100.0 * (new - old) / old:+.2f} %" if old else "-"


def _change(new: float, old: float) -> str:
    """A design value's change: per cent of the original, or the signed difference where a per cent
    means nothing (the original is 0, or the value crosses zero, as a steer gain may)."""
    if not old or new * old < 0:
        return f"{new - old:+.4g}"
    return _pct(new, old)


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def figures(res: SolveResult) -> dict[str, bytes]:
    """PNG figures by file name."""
    names = res.vehicle.axle_names
    kmh = [v * 3.6 for v in res.maneuver.speeds]
    curves = {"baseline": res.baseline.wear}
    if res.optimum is not None:
        curves["optimum"] = res.optimum.evaluation.wear
    kind = res.maneuver.kind
    figs = {}
    if res.maneuver.curvature is None:  # a route's equivalent stations are no speed sweep: the route stage plots it
        figs["wear_vs_speed.png"] = plots.wear_vs_speed(kmh, names, curves, f"{res.study}: wear per axle, {kind}",
                                                        res.objective_spec.speed_weights, res.baseline.objective)
    if "rollover" in res.baseline.extra:
        transfer = {"baseline": res.baseline.extra["axle_load_transfer"]}
        if res.optimum is not None:
            transfer["optimum"] = res.optimum.evaluation.extra["axle_load_transfer"]
        figs["roll_load_transfer.png"] = plots.roll_load_transfer(kmh, names, transfer, res.baseline.extra["rollover"]["srt"],
                                                                  f"{res.study}: load transfer per axle",
                                                                  stations=res.maneuver.curvature is not None)
    if res.scan is not None:
        s, opt = res.scan, _optimum(res)  # a scan is made of a design variable
        marks = {
            "baseline": (opt.design_baseline[s.variable], res.baseline.objective),
            "IPOPT optimum (within the constraints)": (opt.design[s.variable], opt.objective),
        }
        figs["objective_scan.png"] = plots.objective_scan(
            s.variable, s.unit, s.grid, s.objective, marks,
            f"{res.study}: {res.objective_spec.measure} wear against {s.variable}", feasible=s.feasible,
            ylabel=f"{'worst-axle' if res.objective_spec.measure == 'max_axle' else 'total'} wear [N m]")
    return figs


def kinematics_note(vehicle: Vehicle) -> str:
    """The kinematics the results rest on, where it is not the seed's small-angle model (whose reports stay as they were)."""
    if vehicle.model == "two_track":
        return (" Model `two_track`, kinematics `exact`: each side of an axle (each tyre of a twin) is a wheel station "
                "of its own, with its load, Ackermann angle, slip angle atan2(sin(beta) + x kappa, cos(beta) - y kappa) - "
                "delta_w and force; per-wheel results, the traction that holds the turn and the twins' scrub are in "
                "results.json (`wheels`, `wheel_*`, `longitudinal_work`; docs/kinematics.md).")
    if vehicle.kinematics != "exact":
        return ""
    return (" Kinematics `exact`: each slip angle atan2(sin(beta) + x kappa, cos(beta)) - delta_i and the forces resolved "
            "through the wheel angles; the traction that holds the turn is in results.json (`longitudinal_forces`, and "
            "its friction work `longitudinal_work`; docs/kinematics.md).")


def vehicle_table(res: SolveResult) -> str:
    opt = res.optimum
    header = ["axle", "x [m]", "C [kN/rad]", "load [kN]", "steer gain"]
    rows = []
    for i, a in enumerate(res.vehicle.axles):
        row = [a.name, _fmt(a.x), _fmt(a.cornering_stiffness / 1e3), _fmt(a.load / 1e3), _fmt(a.steer)]
        if opt:
            b = opt.vehicle.axles[i]
            row = [a.name] + [
                f"{_fmt(va)} -> {_fmt(vb)}" if abs(va - vb) > 1e-9 * max(1, abs(va)) else _fmt(va)
                for va, vb in ((a.x, b.x), (a.cornering_stiffness / 1e3, b.cornering_stiffness / 1e3),
                               (a.load / 1e3, b.load / 1e3), (a.steer, b.steer))
            ]
        rows.append(row)
    return _table(header, rows)


def handling_table(res: SolveResult) -> str:
    hb = res.baseline.handling
    ho = res.optimum.evaluation.handling if res.optimum is not None else None
    rows = []
    for key, unit in (("understeer_gradient", "rad s^2/m"), ("equivalent_wheelbase", "m"),
                      ("characteristic_speed", "m/s"), ("critical_speed", "m/s")):
        none = "none (no oversteer)" if key == "critical_speed" else "none (not understeering)"
        b, o = getattr(hb, key), getattr(ho, key) if ho else None
        row = [key, unit, _fmt(b) if b is not None else none]
        if ho:
            row += [_fmt(o) if o is not None else none, _pct(o, b) if b is not None and o is not None else "-"]
        rows.append(row)
    for k, v in enumerate(res.maneuver.speeds):
        row = [f"yaw_rate_gain at {v * 3.6:g} km/h", "1/s", _fmt(hb.yaw_rate_gain[k])]
        if ho:
            row += [_fmt(ho.yaw_rate_gain[k]), _pct(ho.yaw_rate_gain[k], hb.yaw_rate_gain[k])]
        rows.append(row)
    header = ["metric", "unit", "baseline"] + (["optimum", "change"] if ho else [])
    return _table(header, rows)


def oversteer_note(res: SolveResult) -> str:
    """A flag when the baseline or the optimum oversteers: above its critical speed no steady state is stable."""
    cases = [("the baseline", res.baseline)] + ([("the optimum", res.optimum.evaluation)] if res.optimum is not None else [])
    top = max(res.maneuver.speeds)
    found = [(who, case.handling.critical_speed) for who, case in cases if case.handling.critical_speed is not None]
    if not found:
        return ""
    text = "; ".join(f"{who}'s critical speed is {v:.3g} m/s ({3.6 * v:.0f} km/h)" for who, v in found)
    return (f"**The vehicle oversteers**: {text}. At or above it the vehicle has no stable steady state, and below it "
            f"the yaw response grows as it approaches it; the study's top speed is {top:.3g} m/s ({3.6 * top:.0f} km/h).")


def wear_table(res: SolveResult) -> str:
    names = res.vehicle.axle_names
    kmh = [v * 3.6 for v in res.maneuver.speeds]
    b = np.array(res.baseline.wear)
    opt = res.optimum
    o = np.array(opt.evaluation.wear) if opt is not None else None
    header = ["speed [km/h]"] + [f"{n} base" for n in names] + ([f"{n} opt" for n in names] if o is not None else [])
    rows = []
    for k, v in enumerate(kmh):
        row = [f"{v:g}"] + [_fmt(w) for w in b[k]]
        if o is not None:
            row += [_fmt(w) for w in o[k]]
        rows.append(row)
    sums = ["weighted sum"] + [_fmt(w) for w in res.baseline.axle_wear]
    if opt is not None:
        sums += [_fmt(w) for w in opt.evaluation.axle_wear]
    rows.append(sums)
    if opt is not None:
        rows.append(["change"] + [""] * len(names) + [_pct(n, p) for n, p in zip(opt.evaluation.axle_wear, res.baseline.axle_wear)])
    return _table(header, rows)


def design_table(res: SolveResult) -> str:
    opt = _optimum(res)
    active = {a.variable: a.side for a in opt.solver.active_bounds}
    rows = []
    for label, x in opt.design.items():
        x0 = opt.design_baseline[label]
        rows.append([label, _fmt(x0, 6), _fmt(x, 6), _change(x, x0), active.get(label, "-")])
    return _table(["variable", "baseline", "optimum", "change", "active bound"], rows)


def compare_table(res: SolveResult) -> str:
    """Per row the optimum under one maneuver x measure; the per-axle columns are the changes of the sums that
    row's measure reduces (the Eq. 11 index, or friction work per axle, per tyre or per kg of tread), and with a
    wear block the first tyres to replace at the row's optimum."""
    names = res.vehicle.axle_names
    compare = res.compare or []
    life = any(r.first_tyres for r in compare)
    rows = []
    for r in compare:
        change = r.axle_change_percent if r.axle_change_percent is not None else r.axle_wear_change_percent
        first = (r.first_tyres or {}).get("optimum")
        rows.append([r.kind, r.measure, ", ".join(f"{k} = {v:.4f}" for k, v in r.design.items()),
                     f"{r.objective_change_percent:+.2f} %", f"`{r.axle_measure or 'wear'}`"]
                    + [f"{c:+.1f} %" for c in change]
                    + ([(f"{first.axle} after {first.km:,.0f} km" if first and first.km else "never")] if life else [])
                    + [_pct(r.understeer_gradient, r.understeer_gradient_baseline), r.status])
    return _table(["maneuver", "measure", "optimal design", "objective change", "per axle"] + [f"{n}" for n in names]
                  + (["first tyres to replace"] if life else []) + ["understeer gradient change", "status"], rows)


def compare_summary(res: SolveResult) -> str:
    """Sentences on how the optimum depends on the comparison and the measure."""
    rows = {(r.kind, r.measure): r for r in res.compare or []}
    lines = []
    for (kind, measure), r in rows.items():
        d = ", ".join(f"{k} = {v:.4f}" for k, v in r.design.items())
        if r.objective_spread < FLAT_TOL:
            lines.append(f"- `{kind}` / `{measure}`: the objective does not depend on the design (it varies by less than "
                         f"{FLAT_TOL:g} relative over the bounds): every design in the bounds is optimal.")
            continue
        same = abs(r.objective_change_percent) < 1e-6
        tail = "the original design is already optimal for this measure." if same else \
            f"objective {r.objective_change_percent:+.2f} % against the original."
        lines.append(f"- `{kind}` / `{measure}`: optimum {d}; {tail}")
    kinds = {k for k, _ in rows}
    if {"step_steer", "fixed_path"} <= kinds:
        lines.append(
            "- Under `step_steer` every design gets the same steering input, so a design that turns the vehicle "
            "less (smaller yaw rate, smaller lateral acceleration) also wears less; under `fixed_path` every design "
            "drives the same circle, so only wear that is not bought with less cornering counts. Where the two "
            "optima differ, the `fixed_path` one is the answer for a designer.")
    return "\n".join(lines)


def solver_text(res: SolveResult) -> str:
    sol = _optimum(res).solver
    lines = [f"- solver `{sol.name}`: status **{sol.status}**, {sol.iterations} iterations"]
    if sol.active_bounds:
        lines.append("- active bounds: " + ", ".join(f"{a.variable} at {a.side} bound {a.bound:g}" for a in sol.active_bounds))
    else:
        lines.append("- active bounds: none")
    act = list(sol.active_constraints)
    if act:
        lines.append("- active constraints: " + ", ".join(
            a.constraint + (f" ({a.axle})" if a.axle is not None else f" {a.side or ''} {_fmt(a.bound if a.bound is not None else '')}")
            for a in act))
    else:
        lines.append("- active constraints: none")
    if not sol.success:
        lines.append(f"- **the solver did not succeed** ({sol.message}); the design shown is where it stopped.")
    return "\n".join(lines)


def beyond_bounds_text(res: SolveResult) -> str:
    """What lies past the bounds the optimum sits on (``Optimum.beyond_bounds``), or nothing."""
    opt = _optimum(res)
    b = opt.beyond_bounds
    if b is None:
        return ""
    where = ", ".join(f"{a.variable} from {a.bound:g} to {b.bounds[a.variable][0 if a.side == 'lower' else 1]:.4g}"
                      for a in opt.solver.active_bounds)
    one = len(opt.solver.active_bounds) == 1
    head = (f"**The optimum sits on {'a bound' if one else 'bounds'} of the study file.** With "
            f"{'that bound' if one else 'those bounds'} moved out by {'its' if one else 'each'} variable's range "
            f"({where}) and every constraint kept, IPOPT ({b.status}) finds ")
    found = ", ".join(f"{k} = {_fmt(v, 5)}" for k, v in b.design.items())
    gain = b.objective_change_percent
    if not b.success:
        return head + f"no better design ({found} where it stopped)."
    if b.objective >= opt.objective * (1 - 1e-9):
        return head + f"nothing better ({found}): the bound does not hide a better design within that range."
    still = f"; it sits on {', '.join(b.on_bound)} again, so the objective keeps falling past the moved bound" if b.on_bound else ""
    return head + (f"{found}: objective {_fmt(b.objective, 6)} N m ({gain:+.2f} % against the baseline, against "
                   f"{_pct(opt.objective, res.baseline.objective)} on the bound){still}. This answer rests on the bound: "
                   "whether a design past it can be built decides which one holds.")


LINEAR_LIMIT = 4.0  # m/s^2: the linear tyre and no-load-transfer model holds for low lateral acceleration


def validity_note(res: SolveResult) -> str:
    """How far the linear tyre is from the same files' Magic Formula here (the Tyres section's comparison),
    or, without tyre files to compare with, whether the lateral acceleration is low."""

    cases = [res.baseline] + ([res.optimum.evaluation] if res.optimum is not None else [])
    ay = max(abs(a) for case in cases for a in case.lateral_acceleration)
    diffs = [d for case in cases for d in (case.extra.get("linear_model_wear_difference") or []) if d is not None]
    head = f"Largest lateral acceleration {ay:.2f} m/s^2"
    if diffs:
        worst = max(diffs, key=abs)
        if abs(worst) > VALIDITY_FLAG:
            return (f"{head}: there the linear model's total wear is {100 * abs(worst):.1f} % "
                    f"{'below' if worst < 0 else 'above'} the same tyre files' Magic Formula with load transfer "
                    f"(points beyond {100 * VALIDITY_FLAG:g} % are flagged in the Tyres section).")
        return (f"{head}: the linear model's total wear is within {100 * abs(worst):.1f} % of the same tyre files' "
                "Magic Formula with load transfer at every speed.")
    if ay <= LINEAR_LIMIT:
        return (f"{head}, at most {LINEAR_LIMIT:g} m/s^2, where linear tyres and negligible load transfer (the seed's "
                "assumptions) are the usual description; no tyre file to compare them with.")
    return (f"**Caution**: lateral acceleration reaches {ay:.2f} m/s^2, above {LINEAR_LIMIT:g} m/s^2 where linear tyres "
            "and negligible load transfer (the seed's assumptions) stop being a fair description.")


def roll_section(res: SolveResult) -> str:
    """The static roll model's results (``optim.core._evaluate.roll_fields``): roll angle and each axle's load
    transfer per speed, and the static rollover threshold; empty without a roll model."""
    base = res.baseline.extra
    if "rollover" not in base:
        return ""
    names = res.vehicle.axle_names
    cases = [("baseline", base)] + ([("optimum", res.optimum.evaluation.extra)] if res.optimum is not None else [])
    header = ["speed [km/h]", "a_y [m/s^2]"]
    for label, _ in cases:
        header += [f"roll angle {label} [deg]"] + [f"{n} {label} [kN]" for n in names]
    rows = []
    for j, V in enumerate(res.maneuver.speeds):
        row = [f"{V * 3.6:g}", f"{res.baseline.lateral_acceleration[j]:.2f}"]
        for _, ex in cases:
            row += [f"{math.degrees(ex['roll_angle'][j]):.2f}"] + [f"{t / 1e3:.2f}" for t in ex["axle_load_transfer"][j]]
        rows.append(row)
    roll = res.vehicle.roll_setup()
    assert roll is not None, "a roll section without a roll model"  # the baseline has a rollover threshold (above)
    opt_roll = res.optimum.vehicle.roll_setup() if res.optimum is not None else None
    moved = opt_roll is not None and opt_roll.roll_stiffness != roll.roll_stiffness  # roll stiffness design variables
    axles = _table(["axle", "roll stiffness [kN m/rad]"] + (["optimum roll stiffness [kN m/rad]"] if moved else [])
                   + ["roll centre [m]", "unsprung mass [kg]", "unsprung CG [m]", "effective track [m]"],
                   [[n, _fmt(k / 1e3)] + ([_fmt(ko / 1e3)] if moved else []) + [_fmt(h), _fmt(m), _fmt(hu), _fmt(t)]
                    for n, k, ko, h, m, hu, t in zip(names, roll.roll_stiffness, (opt_roll or roll).roll_stiffness,
                                                     roll.roll_centre_height, roll.unsprung_mass, roll.unsprung_cg_height, roll.track)])
    beyond = [f"{V * 3.6:g}" for (_, ex) in cases for V, ok in zip(res.maneuver.speeds, ex["roll_angle_within_range"]) if not ok]
    caution = (f" **Caution**: the roll angle exceeds the small-angle model's {math.degrees(ROLL_ANGLE_RANGE):.1f} deg at "
               f"{', '.join(sorted(set(beyond), key=float))} km/h." if beyond else "")
    lines = ["## Roll and rollover",
             "Static roll model (docs/roll.md): each axle's lateral load transfer [kN, moved from its inner to its outer "
             "wheels] from its roll stiffness, roll centre and unsprung mass; the sprung mass's roll angle. An axle whose "
             f"transfer equals half its load has lifted its inner wheels. CG height {res.vehicle.cg_height:g} m (the whole "
             "vehicle's); rigid tyres." + caution + "\n\n" + axles,
             _table(header, rows), "![each axle's load transfer against speed](roll_load_transfer.png)"]
    for label, ex in cases:
        r = ex["rollover"]
        lifts = ", ".join(f"{n} at {a / 9.81:.3f} g" for n, a in zip(r["lift_order"], r["lift_lateral_acceleration"]))
        why = "the last inner wheel lifts" if r["reason"] == "last_wheel_lift" else \
            "the axles still on the ground cannot hold the body (the roll diverges)"
        binding = {"rollover": "rollover binds the friction limit (it comes before the tyres saturate)",
                   "saturation": "the tyres' saturation binds the friction limit (before rollover)"}.get(r["binding"], "no friction limit computed")
        past = (f" (past the small-angle model's {math.degrees(ROLL_ANGLE_RANGE):.1f} deg: an estimate)"
                if abs(r["roll_angle_at_srt"]) > ROLL_ANGLE_RANGE else "")
        lines.append(f"- {label}: static rollover threshold **{r['srt']:.3f} g** at roll angle "
                     f"{math.degrees(r['roll_angle_at_srt']):.2f} deg{past}, where {why}; inner wheels lift: {lifts}. "
                     f"{binding[0].upper() + binding[1:]}.")
    return "\n\n".join(lines[:4]) + "\n\n" + "\n".join(lines[4:])


def summary(res: SolveResult) -> str:
    """The answer in sentences: optimal design, and what it does to each axle's wear."""
    if res.optimum is None:
        return ""
    opt = res.optimum
    names = res.vehicle.axle_names
    design = "; ".join(f"**{k} = {v:.4f}** (original {opt.design_baseline[k]:.4f}, {_change(v, opt.design_baseline[k])})"
                       for k, v in opt.design.items())
    measure = res.objective_spec.measure
    key, what_per_axle = ("axle_wear", "Eq. 11 index") if MEASURES[measure].BASIS == "index" else ("axle_friction_work", "friction work")
    ours, base = (opt.evaluation.to_dict()[key], res.baseline.to_dict()[key])
    changes = ", ".join(f"{n} {_pct(o, b)}" for n, o, b in zip(names, ours, base))
    what = measure_label(measure)
    status = "" if opt.solver.success else f" The solver did not succeed ({opt.solver.status})."
    if opt.objective_spread < FLAT_TOL:
        status += (f" **The objective does not depend on the design** (relative spread {opt.objective_spread:.1e} over "
                   "the bounds): every design in the bounds is optimal, and the one shown is merely where IPOPT stopped.")
    if opt.found_by:
        status += f" This optimum was found by {opt.found_by} of the global search; IPOPT from the baseline stopped higher."
    return (f"Optimum under `{res.maneuver.kind}` / `{measure}`: {design}. Against the original it changes each "
            f"axle's speed-weighted {what_per_axle} by: {changes}; {what} (the objective) by "
            f"{_pct(opt.objective, res.baseline.objective)}.{status}")


def build_report(res: SolveResult, extra_sections: Sequence[str] = (), headline_sections: Sequence[str] = (), lead_sections: Sequence[str] = ()) -> str:
    m = res.maneuver
    kind = m.kind
    param = MANEUVER_KINDS[kind].describe(m.value)
    obj = res.objective_spec
    veh = res.vehicle
    route = m.route or {}  # the routes' stations, for a maneuver that has them (curvature given)
    parts = [
        f"# Study `{res.study}`",
        *lead_sections,  # a stage's lead (tread life, validation) comes first, above the description
        md_text(res.description or ""),
        summary(res) if not lead_sections or res.optimum is None else "On the core maneuver: " + summary(res),
        *headline_sections,
        "## Vehicle",
        f"Mass {veh.mass:g} kg, yaw inertia {veh.yaw_inertia:g} kg m^2, "
        f"reference load F_N0 {veh.resolved_reference_load:.6g} N. x is positive ahead of the CG."
        + (f" Lifted off the road (no load, no force, no wear; the loads follow from the statics of the others): "
           f"{', '.join(veh.lifted)}." if veh.lifted else "")
        + (" Arrows show the optimum's values." if res.optimum is not None else "")
        + kinematics_note(veh),
        vehicle_table(res),
        "## Maneuver and objective",
        f"`{kind}`, {param}, speeds {', '.join(f'{v * 3.6:g}' for v in m.speeds)} km/h, distance S = {m.distance:g} m, "
        f"abrasion Ab = {m.abrasion:g}. Objective `{obj.measure}` ({measure_label(obj.measure)}) over axles {', '.join(obj.axles)}, "
        f"speed weights {', '.join(f'{w:g}' for w in obj.speed_weights)}.",
        "## Wear per axle",
        "Wear index W_i = Ab C_i alpha_i^2 S F_N,i/F_N0 [N m] (seed Eq. 11) at each speed. " + validity_note(res),
        wear_table(res),
        "![wear per axle against speed](wear_vs_speed.png)" if m.curvature is None else
        f"The rows are the routes' {route['distinct_stations']} distinct curved stations (curvature and speed), each "
        f"weighted by the distance it stands for: their weighted wear is that of all {route['stations']} stations of the "
        "routes on the exact kinematics (docs/routes.md, \"The route kind\"). The route stage below plots the wear along "
        "each route." if route.get("distinct_stations") else
        f"The rows are the route's equivalent stations: for linear tyres their weighted wear equals, exactly, that of "
        f"all {route['stations']} stations of the routes (rows of weight 0: the fastest curved station and the one of "
        "the largest lateral acceleration, for the constraints; docs/routes.md, \"The route kind\"). The route stage "
        "below plots the wear along each route.",
    ]
    if res.optimum is not None:
        opt = res.optimum
        parts += [
            "## Optimum",
            f"Objective {_fmt(res.baseline.objective, 6)} -> {_fmt(opt.objective, 6)} N m "
            f"({_pct(opt.objective, res.baseline.objective)}).",
            design_table(res),
            solver_text(res),
            beyond_bounds_text(res),
            "![objective against the scanned variable](objective_scan.png)",
        ]
    parts += ["## Handling", handling_table(res), oversteer_note(res), roll_section(res)]
    if res.compare is not None:
        parts += ["## How the answer depends on the comparison and the measure",
                  "Per axle: the change from the original of each axle's speed-weighted sum under the row's measure "
                  "(`wear`: the paper's Eq. 11 index; `friction_work`, `friction_work_per_tyre`, "
                  "`friction_work_per_tread_kg`: friction work per axle, per tyre, per kg of one tyre's tread)"
                  + ("; first tyres to replace: their tread life at the row's optimum, taken as the Tread life section "
                     "takes it." if any(r.first_tyres for r in res.compare) else "."),
                  compare_table(res), compare_summary(res)]
    parts += list(extra_sections)
    return "\n\n".join(p for p in parts if p) + "\n"


if __name__ == "__main__":  # not a command: say which one rebuilds what
    import sys

    print("error: optim.report writes report.md during a run and rebuilds nothing; rebuild report.html with "
          "python -m optim.web.report RUN_DIR (tyrewear report RUN_DIR)", file=sys.stderr)
    sys.exit(2)
