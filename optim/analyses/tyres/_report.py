"""The tyres stage's report text, from its section as results.json holds it."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from optim.analyses.tyres._sections import TyresSection
    from optim.study import Maneuver


def _fmt(x: float | None, spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec)


def markdown(section: TyresSection, m: Maneuver) -> str:
    data = section.to_dict()  # as results.json holds it
    lines = ["## Tyres: linear against saturating (Magic Formula)", "",
             "Each axle's tyre file, linearised at its static load (the paper's linear model) and on its PAC2002 formula "
             "with lateral load transfer. Wear is the friction work W = Ab S (-F alpha) F_N/F_N0 under both; "
             f"points where the linear model's total wear differs by more than {100 * data['flag_threshold']:.0f} % are flagged. "
             "The friction limit is the largest a_y with a steady state on the same circle.", ""]
    for case in ("baseline", "optimum"):
        if case not in data:
            continue
        t = data[case]
        lines += [f"**{case}**", "", "| speed [km/h] | a_y [m/s^2] | limit, linear [m/s^2] | limit, saturating [m/s^2] | "
                  "friction use, saturating | total wear, linear [N m] | total wear, saturating [N m] | linear vs saturating | flag |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for j, V in enumerate(data["speeds"]):
            L, S = t["linear"], t["magic_formula"]
            d = t["linear_model_wear_difference"][j]
            lines.append(f"| {V * 3.6:g} | {L['lateral_acceleration'][j]:.2f} | {_fmt(L['friction_limit_lateral_acceleration'][j], '.2f')} | "
                         f"{_fmt(S['friction_limit_lateral_acceleration'][j], '.2f')} | "
                         f"{S['friction_utilisation'][j]:.2f} | {L['total_wear'][j]:.4g} | "
                         f"{S['total_wear'][j]:.4g}{'' if S['steady_state'][j] else ' (no steady state)'} | "
                         f"{'-' if d is None else f'{100 * d:+.1f} %'} | {'**> 5 %**' if t['flagged'][j] else ''} |")
        lines.append("")
    if "optimum_by_model" in data:
        lines += ["**The design under each tyre model** (each re-optimised from the study's start)", "",
                  "| tyre model | status | design | objective change [%] |", "|---|---|---|---|"]
        for model, r in data["optimum_by_model"].items():
            design = ", ".join(f"{k} = {v:.4g}" for k, v in r.get("design", {}).items())
            lines.append(f"| {model} | {r['status']} | {design or '-'} | {_fmt(r.get('objective_change_percent'), '+.2f')} |")
        lines.append("")
    if "bounds" in data:
        b = data["bounds"]
        lines += [f"**Convex bounds and the tyre model** (`{b['measure']}`, the {b['vehicle']}'s vehicle). The convex lower "
                  "bound is the linear model's: with linear tyres the slip kinematics make the per-speed problem convex, "
                  "and the bound holds for every fixed steering relation of the linearised vehicle. With saturating tyres "
                  "that problem is not convex and nothing shows the linear bound to bound the saturating model. What does: "
                  "|Fy| <= C(Fz) |alpha| for this PAC2002 file (no shifts, 0 <= Ey <= 1, Cy <= 2), so each axle's "
                  "friction work is at least F^2/C_eff (C_eff at the load transfer of each speed); minimised over the "
                  "forces that balance the path (every axle free, any steering: `optim/analyses/bound/_saturating.py`). It is "
                  "weaker than the linear bound, as it frees every axle.", "",
                  "| tyre model | bound [N m] | what it bounds | baseline [N m] | " + ("optimum [N m] | gap of the optimum |" if "optimum" in b["linear"]["objective"] else "gap of the baseline |"),
                  "|---|---|---|---|---|" + ("---|" if "optimum" in b["linear"]["objective"] else "")]
        for model, what in (("linear", f"every steering of {', '.join(b['linear']['steerable'])} (fixed or speed-dependent), linearised tyres"),
                            ("magic_formula", "every steering of any axles, saturating tyres")):
            r = b[model]
            value = r["bound"]
            objs = r["objective"]
            if value is None:  # a linear study: the bound stage's section has it
                cells = [f"{objs['baseline']:.6g}"] + ([f"{objs['optimum']:.6g}"] if "optimum" in objs else [])
                lines.append(f"| {model} | see \"Convex lower bound\" | {what} | " + " | ".join(cells) + " | see there |")
                continue
            if not np.isfinite(value):
                lines.append(f"| {model} | - | not available: {r.get('reason')} | {r['objective']['baseline']:.6g} | - |")
                continue
            last = objs.get("optimum", objs["baseline"])
            cells = [f"{objs['baseline']:.6g}"] + ([f"{objs['optimum']:.6g}"] if "optimum" in objs else [])
            lines.append(f"| {model} | {value:.6g} | {what} | " + " | ".join(cells) + f" | {100 * (last - value) / value:+.2f} % |")
        if b.get("basis") is not None:
            lines += ["", "Both bounds are built on the small-angle model, the objectives on the exact kinematics: they do "
                      "not bound these objectives (docs/kinematics.md)."]
        lines.append("")
    if "settled_claim" in data:
        lines += ["**The step response's claim under each tyre model** (its settled, steady-state wear rate; the step response "
                  "section's time history is the linear model's)", "",
                  "| tyre model | check | " + " | ".join(f"{v * 3.6:g} km/h: a_y [m/s^2], worst axle" for v in data["transient_speeds"])
                  + " | verdict |", "|---|---|" + "---|" * len(data["transient_speeds"]) + "---|"]
        for model, c in data["settled_claim"].items():
            cells = [f"{a:.2f}, {w}" if not why else "no steady state" for a, w, why in
                     zip(c["lateral_acceleration"], c["worst_axle"], c["steady_state_reason"])]
            lines.append(f"| {model} | {c['check']}: {c['value']} | " + " | ".join(cells)
                         + f" | **{'holds' if c['holds'] else 'does not hold'}** |")
        lines.append("")
    lines += ["![force-slip curves](tyres.png)", ""]
    return "\n".join(lines)
