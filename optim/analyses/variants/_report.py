"""Report section and figures of the ``variants`` stage, from its results data alone."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from models.maneuvers import KINDS as MANEUVER_KINDS
from models.roll import ROLL_ANGLE_RANGE
from optim.reporting._figures import figure
from optim.reporting._mdtext import md_cell, md_code, md_text
from optim.reporting._plots import COLOURS, at_least, plt, to_png

if TYPE_CHECKING:
    from optim.analyses.variants._stage import VariantsSection

KIND_TEXT = {"step_steer": "the paper's comparison", "fixed_path": "the fair comparison"}
MODEL_TEXT = {"linear": "linear tyres", "magic_formula": "Magic Formula tyres"}
STYLES = ["-", "--", "-.", (0, (5, 1.5, 1, 1.5, 1, 1.5))]


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _kind_param(data: dict[str, Any], kind: str) -> str:
    kind_ = MANEUVER_KINDS[kind]
    if kind_.FIELD != "radius":
        return kind_.describe(data[kind_.FIELD])
    r = data["radii"]
    if max(r) - min(r) < 1e-9 * max(r):
        return f"radius {r[0]:g} m"
    return ("radius at each speed the original's step-steer circle: "
            + ", ".join(f"{v * 3.6:g} km/h {x:.0f} m" for v, x in zip(data["speeds"], r)))


def _cell(holds: bool | None, checks: list[dict[str, str | bool]]) -> str:
    if holds is None:
        return "-"
    return ("holds" if holds else "fails") + f" ({sum(bool(c['holds']) for c in checks)}/{len(checks)} checks)"


def _by_model(data: dict, models: dict[str, dict]) -> list[str]:
    """The verdict, the checks and each case's change under every tyre model, side by side."""
    kinds = data["kinds"]
    parts = ["### The verdict under each tyre model"]
    rows = [[MODEL_TEXT[m]] + [_cell(r["holds"].get(k), r["checks"][k]) for k in kinds] + [f"**{r['verdict']}**", r["rests_on"]]
            for m, r in models.items()]
    parts.append(_table(["tyres"] + [f"`{k}`" for k in kinds] + ["verdict", "what it rests on"], rows))
    first = next(iter(models.values()))["checks"]
    if any(first.values()):
        rows = []
        for i, c in enumerate(first[kinds[0]]):
            row = [c["case"], c["check"]]
            for r in models.values():
                for k in kinds:
                    ck = r["checks"][k][i]
                    row.append(f"{'holds' if ck['holds'] else 'fails'}: {ck['value']}")
            rows.append(row)
        parts += ["### Checks of the claim, under each tyre model",
                  _table(["case", "expectation"] + [f"{MODEL_TEXT[m]}, `{k}`" for m in models for k in kinds], rows)]
        differ = []
        names = list(models)
        for i, c in enumerate(first[kinds[0]]):
            for k in kinds:
                got = [models[m]["checks"][k][i] for m in names]
                if len({g["holds"] for g in got}) > 1:
                    differ.append(f"`{c['case']}` under `{k}`, {c['check']}: "
                                  + "; ".join(f"{MODEL_TEXT[m]} {'holds' if g['holds'] else 'fails'} ({g['value']})" for m, g in zip(names, got)))
        if differ:
            parts.append("Where the tyre model changes the outcome:\n" + "\n".join(f"- {d}" for d in differ))
        else:
            parts.append("Every check has the same outcome under both tyre models.")
    for m, r in list(models.items())[1:]:
        rows = []
        for name, per_kind in r["cases"].items():
            row = [f"`{name}`"]
            for k in kinds:
                c = per_kind[k]
                design = ", ".join(f"{lab} = {v:.4f}" for lab, v in c.get("design", {}).items())
                lost = [f"{v * 3.6:g}" for v, why in zip(data["speeds"], c.get("steady_state_reason", [])) if why]
                if lost:  # a sum over speeds that include points past the steady state is no number to show
                    row.append((f"{design}: " if design else "") + f"no steady state at {', '.join(lost)} km/h")
                    continue
                row.append((f"{design}: " if design else "") + f"{c['total_change_percent']:+.1f} % ("
                           + ", ".join(f"{n} {x:+.1f} %" for n, x in zip(data["axles"], c["axle_wear_change_percent"])) + ")")
            rows.append(row)
        parts += [f"### {MODEL_TEXT[m][0].upper() + MODEL_TEXT[m][1:]}: each case's wear change against `{data['reference']}`",
                  _table(["case"] + [f"`{k}`: optimised design, total (per axle)" for k in kinds], rows)]
    return parts


def markdown(section: VariantsSection, study_name: str) -> str:
    data = section.to_dict()  # the section as results.json holds it
    names = data["axles"]
    kinds = data["kinds"]
    title = f"## {md_text(data['finding'])}: the paper's claim and the verdict" if data["finding"] else "## The paper's claim and the verdict"
    models = data.get("tyre_models") or {}
    under = "; ".join(f"{'Under' if i == 0 else 'under'} `{k}` the claim {'holds' if h else 'does not hold'}" for i, (k, h) in enumerate(data["holds"].items()))
    if len(models) > 1:
        verdict = "; ".join(f"**{r['verdict']}** with {MODEL_TEXT[m]}" for m, r in models.items())
        own = MODEL_TEXT[next(iter(models))]
        parts = [title, f"**Claim.** {md_text(data['claim'])}", f"**Verdict:** {verdict}. With {own} (the rest of this section): {under}."]
        parts += _by_model(data, models)
    else:
        parts = [title, f"**Claim.** {md_text(data['claim'])}", f"**Verdict: {data['verdict']}.** {under}."]
    parts.append("**Why (computed from the numbers):**\n" + "\n".join(f"- {line}" for line in data["reason"]))
    if data["note"]:
        parts.append(f"**Physics.** {md_text(data['note'])}")
    checks = data["checks"]
    if any(checks.values()) and len(models) <= 1:
        rows = []
        first = checks[kinds[0]]
        for i, c in enumerate(first):
            row = [c["case"], c["check"]]
            for k in kinds:
                ck = checks[k][i]
                row.append(f"{'holds' if ck['holds'] else 'fails'}: {ck['value']}")
            rows.append(row)
        parts += ["### Checks of the claim", _table(["case", "expectation"] + [f"`{k}`" for k in kinds], rows)]
    ref = data["reference"]
    for kind in kinds:
        parts.append(f"### `{kind}` - " + (f"{KIND_TEXT[kind]}: " if kind in KIND_TEXT else "") + MANEUVER_KINDS[kind].COMPARISON)
        parts.append(f"{_kind_param(data, kind)}. Wear sums over the speeds {', '.join(f'{v * 3.6:g}' for v in data['speeds'])} km/h "
                     f"[N m per metre, Eq. 11 with S = 1 m]; changes against `{ref}`.")
        rows = []
        srt = any("rollover" in entry["kinds"][kind] for entry in data["cases"].values())
        for name, entry in data["cases"].items():
            r = entry["kinds"][kind]
            design = ", ".join(f"{k} = {v:.4f}" for k, v in r.get("design", {}).items()) or "-"
            rows.append([md_code(name), md_cell(entry["description"]), design, f"{r['lateral_acceleration_change_percent']:+.1f} %"]
                        + [f"{w:.4g} ({c:+.1f} %)" for w, c in zip(r["axle_wear"], r["axle_wear_change_percent"])]
                        + [f"{r['total_change_percent']:+.1f} %"] + ([_srt_cell(r.get("rollover"))] if srt else []))
        parts.append(_table(["case", "modifications", "optimised design", "a_y change"] + [f"{n} wear (change)" for n in names]
                            + ["total change"] + (["SRT [g] (roll angle)"] if srt else []), rows))
        if srt:
            parts.append(_srt_note(data["cases"], kind))
        parts.append(f"![{kind}: wear per axle, normalised as the paper does](variants_{kind}.png)")
        parts.append(f"![{kind}: wear per axle, absolute](variants_{kind}_absolute.png)")
    if len(data["cases"]) > 1:
        parts.append("![per-axle wear change of each variant under both comparisons](variants_change.png)")
    sens = data.get("sensitivity")
    if sens:
        key = sens["key"]
        parts.append(f"### Sensitivity: {md_text(sens['label'])}")
        parts.append(f"The preset's number that the verdict depends on, swept; the whole comparison (variants, optima) "
                     f"is redone at each value{' under each tyre model' if len(models) > 1 else ''}. "
                     f"Numbers shown: case `{sens['focus']}`" + (f", {MODEL_TEXT[next(iter(models))]}." if len(models) > 1 else "."))
        rows = []
        for row in sens["rows"]:
            cells = [f"{row[key]:g}"]
            for k in kinds:
                n_fail = len(row["failed"][k])
                cells.append("holds" if row["holds"][k] else f"fails ({n_fail} check{'s' if n_fail > 1 else ''}: "
                             + "; ".join(sorted({c.split(': ', 1)[1] for c in row["failed"][k]})) + ")")
            if sens["focus"] == "original":
                cells += [", ".join(f"{n} {100 * w / sum(row['focus_axle_wear'][k]):.1f} %" for n, w in zip(names, row["focus_axle_wear"][k])) for k in kinds]
            else:
                cells += [", ".join(f"{n} {c:+.1f} %" for n, c in zip(names, row["focus_change_percent"][k])) for k in kinds]
            has_design = any(row["focus_design"][k] for k in kinds)
            if has_design:
                cells += [", ".join(f"{lab} = {v:.4f}" for lab, v in row["focus_design"][k].items()) for k in kinds]
            by_model = row.get("verdict_by_tyre_model") or {}
            cells += [by_model[m] for m in by_model] if len(by_model) > 1 else [row["verdict"]]
            rows.append(cells)
        what = "wear share" if sens["focus"] == "original" else "wear change"
        design_cols = [f"optimum `{k}`" for k in kinds] if any(r["focus_design"][k] for r in sens["rows"] for k in kinds) else []
        by_model = sens["rows"][0].get("verdict_by_tyre_model") or {}
        verdict_cols = [f"verdict, {MODEL_TEXT[m]}" for m in by_model] if len(by_model) > 1 else ["verdict"]
        parts.append(_table([md_cell(sens["label"])] + [f"`{k}`" for k in kinds] + [f"{what} `{k}`" for k in kinds] + design_cols + verdict_cols, rows))
        parts.append("![sensitivity of the verdict](variants_sensitivity.png)")
    return "\n\n".join(parts)


def _srt_cell(r: dict[str, float | bool] | None) -> str:
    if r is None:
        return "-"
    return f"{r['srt']:.3f} ({math.degrees(r['roll_angle_at_srt']):.1f} deg{'' if r['roll_angle_within_range'] else ', past range'})"


def _srt_note(cases: dict[str, dict[str, Any]], kind: str) -> str:
    """What the SRT column is, and which cases reach it past the small-angle model's range."""

    past = [f"`{n}`" for n, e in cases.items() if not e["kinds"][kind].get("rollover", {}).get("roll_angle_within_range", True)]
    return ("SRT: each case's static rollover threshold (docs/roll.md), on its own roll stiffness and loads (the optimised "
            "design's where optimised), with the roll angle at it." + (
                f" **Past the small-angle range** ({math.degrees(ROLL_ANGLE_RANGE):.1f} deg, the linearised roll moment) "
                f"at {', '.join(past)}: there the SRT is an estimate." if past else ""))


@figure
def _case_grid(data: dict, kind: str, study_name: str, absolute: bool) -> bytes:
    """One panel per case (at most 3 a row); the reference case dotted in every other panel.

    Normalised as the paper does (the largest value over all cases of this comparison = 1), or absolute.
    """
    names = data["axles"]
    cases = list(data["cases"].items())
    ref = data["reference"]
    kmh = np.array(data["speeds"]) * 3.6
    n = len(cases)
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols + 0.6, 3.5 * nrows + 0.9), squeeze=False,
                             sharex=True, sharey=True)
    scale = 1.0 if absolute else max(np.max(e["kinds"][kind]["wear"]) for _, e in cases)
    ref_wear = np.asarray(data["cases"][ref]["kinds"][kind]["wear"])
    for j, (name, entry) in enumerate(cases):
        ax = axes[j // ncols, j % ncols]
        wear = np.asarray(entry["kinds"][kind]["wear"])
        for i, axle in enumerate(names):
            if name != ref:
                ax.plot(kmh, ref_wear[:, i] / scale, ":", color=COLOURS[i % len(COLOURS)], lw=1.3, alpha=0.8,
                        label=f"{axle} ({ref})" if j == 1 or (j == 0 and ref != "original") else None)
            ax.plot(kmh, wear[:, i] / scale, ls=STYLES[i % len(STYLES)], color=COLOURS[i % len(COLOURS)], marker="o", ms=3,
                    label=f"{axle}" if j == 0 else None)
        ax.grid(True, alpha=0.3)
        title = name if entry["description"] in ("-", name) else f"{name}: {entry['description']}"
        if "design" in entry["kinds"][kind]:
            title += "\n(" + ", ".join(f"{k} = {v:.3f}" for k, v in entry["kinds"][kind]["design"].items()) + ")"
        ax.set_title(title, fontsize=9)
        if j % ncols == 0:
            ax.set_ylabel("wear index [N m per m]" if absolute else "proportional to wear (largest = 1) [-]", fontsize=9)
        ax.set_xlabel("speed [km/h]")
        ax.tick_params(labelbottom=True)
    for j in range(n, nrows * ncols):
        axes[j // ncols, j % ncols].set_visible(False)
    handles, labels = [], []
    for ax in axes.ravel()[:min(n, 2)]:
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 8), fontsize=8)
    what = "absolute" if absolute else "normalised"
    fig.suptitle(f"{study_name}: wear per axle ({what}), {kind} - {KIND_TEXT[kind]}", fontsize=10)
    return to_png(fig, rect=(0, 0.06 if nrows == 1 else 0.04, 1, 1))


@figure
def _change_bars(data: dict, study_name: str) -> bytes:
    names = data["axles"]
    kinds = data["kinds"]
    ref = data["reference"]
    variants = [(n, e) for n, e in data["cases"].items() if n != ref]
    fig, axes = plt.subplots(1, len(kinds), figsize=(6.0 * len(kinds), 4.2), squeeze=False, sharey=True)
    width = 0.8 / len(names)
    x = np.arange(len(variants))
    for k, kind in enumerate(kinds):
        ax = axes[0, k]
        shown = []
        for i, axle in enumerate(names):
            # the change of each axle as a share of the reference's total wear: the bars add up to the total change,
            # and a large relative change of a negligible wear stays a small bar
            vals = [100.0 * (r["axle_wear"][i] - r["reference_axle_wear"][i]) / sum(r["reference_axle_wear"])
                    for r in (e["kinds"][kind] for _, e in variants)]
            shown += vals
            ax.bar(x + (i - (len(names) - 1) / 2) * width, vals, width, color=COLOURS[i % len(COLOURS)], label=axle)
        ax.axhline(0, color="k", lw=0.8)
        at_least(ax, shown)
        ticks = [n + ("\n(" + ", ".join(f"{v:.3f}" for v in e["kinds"][kind]["design"].values()) + ")"
                      if "design" in e["kinds"][kind] else "") for n, e in variants]
        ax.set_xticks(x, ticks, fontsize=8, rotation=15)
        ax.set_title(f"{kind}: {KIND_TEXT[kind]}", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
        if k == 0:
            ax.set_ylabel(f"wear change against {ref} [% of its total wear]")
        ax.legend(fontsize=8)
    fig.suptitle(f"{study_name}: per-axle wear change (speed-weighted sums), as a share of the reference's total", fontsize=10)
    return to_png(fig)


@figure
def _sensitivity(data: dict, study_name: str) -> bytes:
    sens = data["sensitivity"]
    names = data["axles"]
    kinds = data["kinds"]
    key = sens["key"]
    xs = [row[key] for row in sens["rows"]]
    fig, axes = plt.subplots(1, len(kinds), figsize=(6.0 * len(kinds), 4.2), squeeze=False, sharey=False)
    for k, kind in enumerate(kinds):
        ax = axes[0, k]
        for i, axle in enumerate(names):
            if sens["focus"] == "original":
                ys = [100 * row["focus_axle_wear"][kind][i] / sum(row["focus_axle_wear"][kind]) for row in sens["rows"]]
            else:  # the focus case's change of this axle as a share of the reference's total wear at that value
                ys = [_share_of_reference(row, kind, i) for row in sens["rows"]]
            ax.plot(xs, ys, ls=STYLES[i % len(STYLES)], marker="o", ms=4, color=COLOURS[i % len(COLOURS)], label=axle)
        held = [row[key] for row in sens["rows"] if row["holds"][kind]]
        if held:
            ax.plot(held, [ax.get_ylim()[0]] * len(held), "k^", ms=8, label="claim holds here")
        ax.set_xlabel(sens["label"])
        ax.set_title(kind, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_ylabel("share of the total wear [%]" if sens["focus"] == "original"
                      else f"wear change of '{sens['focus']}' [% of the reference's total wear]", fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle(f"{study_name}: sensitivity of the verdict to {sens['label']}", fontsize=10)
    return to_png(fig)


def _share_of_reference(row: dict, kind: str, i: int) -> float:
    """100 (W_i - W_i,ref) / sum_j W_j,ref of a sensitivity row, from the focus's wear and its per-cent changes."""
    w = np.asarray(row["focus_axle_wear"][kind], float)
    ref = w / (1.0 + np.asarray(row["focus_change_percent"][kind], float) / 100.0)
    return float(100.0 * (w[i] - ref[i]) / ref.sum())


def figures(section: VariantsSection, study_name: str) -> dict[str, bytes]:
    data = section.to_dict()
    figs = {}
    for kind in data["kinds"]:
        figs[f"variants_{kind}.png"] = _case_grid(data, kind, study_name, absolute=False)
        figs[f"variants_{kind}_absolute.png"] = _case_grid(data, kind, study_name, absolute=True)
    if len(data["cases"]) > 1:
        figs["variants_change.png"] = _change_bars(data, study_name)
    if data.get("sensitivity"):
        figs["variants_sensitivity.png"] = _sensitivity(data, study_name)
    return figs
