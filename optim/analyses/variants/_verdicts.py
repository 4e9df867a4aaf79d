"""Verdicts of the paper's claims, computed from the numbers.

A claim's expectations (``expect`` blocks of the study file) are checked under
each comparison; the verdict follows from which comparisons they hold in::

    both                   -> holds
    step_steer only        -> holds only under the fixed-input comparison
    fixed_path only        -> holds only under the fair comparison
    neither                -> does not hold

``reason`` turns the numbers into the physical explanation: how much of a
step_steer change is the vehicle cornering harder or less (the same steering
input, a different lateral acceleration) and what is left on the same circle.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from models.maneuvers import KINDS as MANEUVER_KINDS
from models.presets import kinematic_steer_gain

if TYPE_CHECKING:
    from optim.analyses.variants._spec import ExpectSpec

AY_NOTED = 0.5  # % lateral-acceleration change below which a fixed-input optimum's turning is not remarked on
HOLDS = "holds"
FIXED_INPUT_ONLY = "holds only under the fixed-input comparison"
FAIR_ONLY = "holds only under the fair (fixed-path) comparison"
FAILS = "does not hold"


def _axes(expect: ExpectSpec, names: list[str]) -> list[str]:
    return list(expect.axles or names)


def check(expect: ExpectSpec | list[ExpectSpec], case: str, r: dict, names: list[str], speeds: tuple[float, ...]) -> list[dict]:
    """Each expectation (``optim.analyses.variants._spec.ExpectSpec``, or a list of them) of ``case`` against its result
    ``r`` under one comparison."""
    if isinstance(expect, list):
        return [c for e in expect for c in check(e, case, r, names, speeds)]
    out = []
    tol = expect.tolerance_percent
    if expect.worst_axle:
        wear = np.asarray(r["wear"])  # n_speeds x n_axles (or n_rows x n_axles)
        worst = [names[i] for i in wear.argmax(axis=1)]
        want = expect.worst_axle
        bad = [f"{v * 3.6:g} km/h: {w}" for v, w in zip(speeds, worst) if w != want]
        out.append({"case": case, "check": f"{want} wears most at every speed", "holds": not bad,
                    "value": "yes" if not bad else "no (" + ", ".join(bad) + ")"})
    if expect.change:
        want = expect.change
        axles = _axes(expect, names)
        pct = {a: r["axle_wear_change_percent"][names.index(a)] for a in axles}
        what = f"wear of {', '.join(axles)}"
        if expect.change_of == "total":
            idx = [names.index(a) for a in axles]
            new = sum(r["axle_wear"][i] for i in idx)
            old = sum(r["reference_axle_wear"][i] for i in idx)
            pct = {"total": 100.0 * (new - old) / old}
            what = f"total wear of {', '.join(axles)}" if expect.axles else "total wear"
        ok = {"lower": lambda c: c < -tol, "higher": lambda c: c > tol, "none": lambda c: abs(c) <= tol,
              "not_lower": lambda c: c >= -tol}[want]
        word = {"lower": f"below -{tol:g} %", "higher": f"above +{tol:g} %", "none": f"within +/-{tol:g} %",
                "not_lower": f"no improvement beyond -{tol:g} %"}[want]
        want = want.replace("_", " ")
        out.append({"case": case, "check": f"{what} {want} ({word})",
                    "holds": all(ok(c) for c in pct.values()),
                    "value": ", ".join(f"{a} {c:+.1f} %" for a, c in pct.items())})
    if expect.optimum:
        want = expect.optimum
        at_bound = {a["variable"]: f"{a['side']} bound {a['bound']:g}" for a in r.get("active_bounds", [])}
        parts, interior = [], True
        for label, x in r.get("design", {}).items():
            x0 = r["design_original"][label]
            rel = 100.0 * (x - x0) / abs(x0) if x0 else x - x0
            inside = label not in at_bound
            moved = rel < -0.5 if want == "below" else rel > 0.5
            interior = interior and inside and moved
            parts.append(f"{label} {x0:.4g} -> {x:.4g} ({rel:+.1f} %" + (f", at the {at_bound[label]})" if not inside else ")"))
        out.append({"case": case, "check": f"an interior optimum {want} the original", "holds": interior and bool(parts),
                    "value": "; ".join(parts) or "not optimised"})
    if expect.about_percent is not None:
        axles = _axes(expect, names)
        idx = [names.index(a) for a in axles]
        new = sum(r["axle_wear"][i] for i in idx)
        old = sum(r["reference_axle_wear"][i] for i in idx)
        c = 100.0 * (new - old) / old
        want = expect.about_percent
        out.append({"case": case, "check": f"total wear of {', '.join(axles)} changes by about {want:+g} % (+/-{tol:g})",
                    "holds": abs(c - want) <= tol, "value": f"{c:+.1f} %"})
    return out


def without_steady_state(checks: list[dict], r: dict, speeds: tuple[float, ...]) -> list[dict]:
    """``checks`` of one case, each failed with the reason where the case has no steady state at some speed."""
    missing = [f"{v * 3.6:g}" for v, why in zip(speeds, r.get("steady_state_reason", [])) if why]
    if not missing:
        return checks
    why = next(w for w in r["steady_state_reason"] if w)
    return [{**c, "holds": False, "value": f"no steady state at {', '.join(missing)} km/h: {why}"} for c in checks]


def overall(holds: dict) -> str:
    step, path = holds.get("step_steer"), holds.get("fixed_path")
    if step is None or path is None:
        only = step if path is None else path
        kind = "step_steer" if path is None else "fixed_path"
        return (HOLDS if only else FAILS) + f" (only {kind} evaluated)"
    if step and path:
        return HOLDS
    if step:
        return FIXED_INPUT_ONLY
    if path:
        return FAIR_ONLY
    return FAILS


def _pcts(values: Sequence[float], names: Sequence[str]) -> str:
    return ", ".join(f"{n} {v:+.1f} %" for n, v in zip(names, values))


def reason(data: dict[str, Any]) -> list[str]:
    """Physical explanation of the numbers, sentence by sentence (markdown bullets)."""
    names = data["axles"]
    cases = data["cases"]
    ref = data["reference"]
    kinds = data["kinds"]
    lines = []
    base = cases["original"]["kinds"][kinds[0]]
    # which axle wears most, and why: slip angle and load at the top speed
    wear = np.asarray(base["wear"])
    top = int(np.argmax(data["speeds"]))
    worst = int(np.argmax(wear[top]))
    alpha = np.abs(np.degrees(np.asarray(base["slip_angles"])[top]))
    loads = np.asarray(base["loads"])
    share = 100.0 * loads / loads.sum()
    lines.append(
        f"In the original vehicle `{names[worst]}` wears most at {data['speeds'][top] * 3.6:g} km/h: wear per axle is "
        f"C alpha^2 F_N/F_N0, and the slip angles there are "
        + ", ".join(f"{n} {a:.3f} deg" for n, a in zip(names, alpha))
        + " with load shares " + ", ".join(f"{n} {s:.1f} %" for n, s in zip(names, share))
        + f"; understeer gradient K = {base['understeer_gradient']:.3g} rad s^2/m "
        + ("(understeer: the front axles slip more)." if base["understeer_gradient"] > 0 else
           "(oversteer: the rear axles slip more)." if base["understeer_gradient"] < 0 else "(neutral)."))
    if "step_steer" in kinds and "fixed_path" in kinds:
        for name, entry in cases.items():
            if name == ref:
                continue
            s, p = entry["kinds"]["step_steer"], entry["kinds"]["fixed_path"]
            ay = s["lateral_acceleration_change_percent"]
            ts, tp = s["total_change_percent"], p["total_change_percent"]
            desc = [] if entry["description"] == "-" else [entry["description"]]
            expl = (f"`{name}` (" + ", ".join(desc)
                    + ((", " if desc else "") + "optimised: " + ", ".join(f"{k} = {v:.4f} under step_steer / {p['design'][k]:.4f} under fixed_path"
                                                   for k, v in s["design"].items()) if entry["optimise"] and "design" in s else "")
                    + f"): at the same steering input it corners with {ay:+.1f} % lateral acceleration "
                    f"(mean over speeds) and its total wear changes by {ts:+.1f} % "
                    f"({_pcts(s['axle_wear_change_percent'], names)}); on the same circle the change is {tp:+.1f} % "
                    f"({_pcts(p['axle_wear_change_percent'], names)}).")
            # forces scale with a_y, wear with their square: the share of the step change that is only cornering
            ay_only = 100.0 * ((1 + ay / 100.0) ** 2 - 1)
            if abs(ts) > 1 and (math.copysign(1, ts) != math.copysign(1, tp) or abs(tp) < 0.5 * abs(ts)):
                expl += (f" Cornering alone would change the wear by about {ay_only:+.0f} % (forces grow with a_y, "
                         "wear with their square), so the fixed-input change is mostly the variant turning "
                         f"{'less' if ay < 0 else 'more'}, not wearing less for the same turn.")
            elif abs(ts) > 1 or abs(tp) > 1:
                expl += " The change survives on the same circle: it is a change in wear per unit of cornering."
            else:
                expl += " Neither comparison shows a significant change."
            lines.append(expl)
    lines += _optimum_lines(data)
    return lines


def _optimum_lines(data: dict[str, Any]) -> list[str]:
    """Where the optimised cases' steering relations sit: at a bound, or near the kinematic relation."""
    names = data["axles"]
    out = []
    for name, entry in data["cases"].items():
        if not entry["optimise"]:
            continue
        for kind, r in entry["kinds"].items():
            fixed_input = MANEUVER_KINDS[kind].FIELD == "steer"  # designs get the same steering input, not the same path
            ay = r.get("lateral_acceleration_change_from_original_percent")
            for a in r.get("active_bounds", []):
                line = f"`{name}` under `{kind}`: the optimum {a['variable']} sits at its {a['side']} bound {a['bound']:g}"
                if fixed_input and ay is not None and ay < -AY_NOTED:
                    line += (f"; at the same steering input it corners with {ay:+.1f} % lateral acceleration (mean over "
                             f"speeds) against the original design, so part of its {r['total_change_from_original_percent']:+.1f} % "
                             "wear change is the vehicle turning less, and the bound, not an interior optimum, stops it.")
                else:
                    line += "."
                out.append(line)
            kinematic = _kinematic_line(name, kind, r, names)
            if kinematic:
                out.append(kinematic)
    return out


def _kinematic_line(name: str, kind: str, r: dict, names: Sequence[str]) -> str | None:
    """The optimal second-axle steer gain on the same circle against the kinematic relation of the geometry.

    Only for a vehicle whose second axle is ahead of the CG (a second front axle) and that has a rear
    group (the axles behind the CG, ``optim.variables._groups``) without steer: the turn centre then lies
    on the rear group's centre line, x_c = the mean of its axles' positions.
    """

    label = f"steer[{names[1]}]" if len(names) >= 3 else None
    if MANEUVER_KINDS[kind].FIELD != "radius" or label not in r.get("design", {}):
        return None
    x, gains = r["x"], r["steer_gains"]
    rear = [i for i, xi in enumerate(x) if xi < 0]
    if not x[1] > 0 or not rear or any(gains[i] != 0 for i in rear):
        return None
    centre = float(np.mean([x[i] for i in rear]))
    kin = kinematic_steer_gain(x[0], x[1], centre)
    got = r["design"][label]
    group = "tandem's centre line" if len(rear) > 1 else "rear axle"
    return (f"`{name}` on the same circle: optimal {label} = {got:.4f}; the kinematic relation of its geometry (turn "
            f"centre on the {group}, x = {centre:+.3f} m) is {kin:.4f} ({100 * (got - kin) / kin:+.1f} %).")
