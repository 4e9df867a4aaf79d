"""``python -m optim.paper [--studies DIR] [--out DIR]``: rerun the seed paper, figure by figure.

Runs every study file in ``studies/paper/`` (``optim.pipeline.run``: each writes
its report, plots and results.json into ``<out>/<study>/``) and then writes
``<out>/README.md``: the paper's findings against the engine's verdicts,
built from the results.json files just written. Default out:
``results/paper/``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from tqdm import tqdm

from optim.inputs._errors import StudyError
from optim.pipeline import run as run_study
from optim.reporting._anchor import anchor
from optim.runtime._caches import Caches
from optim.runtime._output import atomic_write

ORDER = ["fig2a", "fig2b", "fig3", "fig4", "fig5a", "fig5b", "fig6", "fig8"]

INTRO = """# The seed paper, figure by figure

Cunha, da Silva & Costa Neto, *Modeling and qualitative analysis of tire wear for steady state
cornering maneuvers* (DINAME 2007), rerun with this engine on the shipped presets
(`light_commercial_vehicle`, `heavy_passenger_vehicle`: the paper's idealisations, with every
number from a cited public source or an estimate; the paper's own parameters are not public).
Regenerate everything here with

    python -m optim.paper

Each finding is judged under the paper's comparison (`step_steer`: every design gets the same
1 deg steering input) and under a fair one (`fixed_path`: every design drives the same circle at
each speed - the circle the original vehicle drives under the step steer), and with both tyre
models of the preset's tyre file: **linear** (the paper's model: the file linearised at each static
load, the stiffness fixed when a variant moves the loads) and **Magic Formula** (the file's PAC2002
formula: stiffness and peak follow the loads, saturation, load transfer where the CG is high). A
verdict is computed from the numbers by the expectations in the study file
(`studies/paper/<figure>.yaml`): *holds* (both comparisons), *holds only under the fixed-input
comparison*, *holds only under the fair comparison*, *does not hold*. Each report gives the
numbers, the physical reason, the checks under each tyre model side by side, what each verdict
rests on, and, where the verdict rests on a preset number the paper does not give, a sensitivity
sweep of that number.
"""

MODELS = ("linear", "magic_formula")


def _changes(cases: dict, reference: str) -> str:
    """Each variant's total wear change step / path (and its optimised design) in one cell."""
    cells = []
    for n, k in cases.items():
        if n == reference:
            continue
        design = ""
        if "design" in k.get("step_steer", {}):
            design = " at " + "/".join(f"{list(k[kk]['design'].values())[0]:.3f}" for kk in ("step_steer", "fixed_path") if kk in k)
        cells.append(f"{n}{design}: " + " / ".join(
            "no steady state" if any(k[kk].get("steady_state_reason") or []) else f"{k[kk]['total_change_percent']:+.1f} %"
            for kk in ("step_steer", "fixed_path") if kk in k))
    return "; ".join(cells)


def key_numbers(res: dict) -> str:
    """The numbers behind a verdict in one cell: worst axles, or each variant's total wear change, per tyre model."""
    names = [a["name"] for a in res["vehicle"]["axles"]]
    if "variants" in res:
        v = res["variants"]
        if not [n for n in v["cases"] if n != v["reference"]]:
            base = v["cases"]["original"]["kinds"]["step_steer"]
            worst = sorted({names[max(range(len(w)), key=w.__getitem__)] for w in base["wear"]})
            share = [100 * w / sum(base["axle_wear"]) for w in base["axle_wear"]]
            out = f"worst axle {', '.join(worst)}; wear shares " + ", ".join(f"{n} {s:.0f} %" for n, s in zip(names, share))
            mf = v.get("tyre_models", {}).get("magic_formula")
            if mf:
                w = mf["cases"]["original"]["step_steer"]["axle_wear"]
                out += " (Magic Formula: " + ", ".join(f"{n} {100 * x / sum(w):.0f} %" for n, x in zip(names, w)) + ")"
            return out
        by_model = v.get("tyre_models") or {"linear": {"cases": {n: e["kinds"] for n, e in v["cases"].items()}}}
        return "total wear change step / path: " + " ".join(
            f"{'linear' if m == 'linear' else 'Magic Formula'}: {_changes(r['cases'], v['reference'])}." for m, r in by_model.items())
    t = res["transient"]
    per_speed = []
    for run in t["runs"]:
        w = run["settled_wear_power"]
        c = run["cumulative_wear"]
        per_speed.append(f"{run['speed'] * 3.6:g} km/h: settled worst {names[w.index(max(w))]}, cumulative worst {names[c.index(max(c))]}")
    settled = res.get("tyres", {}).get("settled_claim", {}).get("magic_formula")
    if settled:
        per_speed.append("Magic Formula settled worst " + ", ".join(sorted(set(settled["worst_axle"]))))
    return "; ".join(per_speed)


def rests_on(res: dict) -> str:
    """Preset, axle loads, CG height and the two comparisons of a study, in one cell."""
    veh, man = res["vehicle"], res["maneuver"]
    loads = " / ".join(f"{a['load'] / 9.81 / 1000:.2f}".rstrip("0").rstrip(".") for a in veh["axles"])
    out = f"`{veh['name']}`, {loads} t, CG height {veh.get('cg_height', 0):g} m; step_steer {math.degrees(man['steer']):g} deg"
    radii = res.get("variants", {}).get("radii")
    if radii:
        out += (f", fixed_path {radii[0]:g} m" if max(radii) - min(radii) < 1e-9 * max(radii)
                else ", fixed_path the original's step-steer circles")
    return out


def verdicts_of(res: dict) -> dict:
    """{tyre model: (holds per comparison, checks per comparison, verdict)} of a variants or transient study."""
    if "variants" in res:
        v = res["variants"]
        models = v.get("tyre_models") or {"linear": v}
        return {m: (r["holds"], r["checks"], r["verdict"]) for m, r in models.items()}
    t = res["transient"]
    holds = t.get("holds", {})
    out = {"linear": (holds, {k: t["checks"][:1] for k in holds}, t["verdict"])}  # the claim: the settled check
    settled = res.get("tyres", {}).get("settled_claim", {}).get("magic_formula")
    if settled:
        h = settled["holds"]
        out["magic_formula"] = ({k: h for k in holds}, {k: [settled] for k in holds}, "holds" if h else "does not hold")
    return out


def summary(out: Path, names: Sequence[str]) -> str:
    rows = []
    for name in names:
        res = json.loads((out / name / "results.json").read_text())
        block = res.get("variants") or res.get("transient")
        by_model = verdicts_of(res)

        def cells(model: str) -> list[str]:
            if model not in by_model:
                return ["-", "-"]
            holds, checks, verdict = by_model[model]
            parts = []
            for k in ("step_steer", "fixed_path"):
                cs = checks.get(k, [])
                parts.append("-" if holds.get(k) is None else
                             ("holds" if holds[k] else "fails") + f" ({sum(c['holds'] for c in cs)}/{len(cs)})")
            return [" / ".join(parts), f"**{verdict}**"]

        sens = ""
        if res.get("variants", {}).get("sensitivity"):
            s = res["variants"]["sensitivity"]
            parts = []
            for model in MODELS:
                runs: list[list[str | float]] = []  # [verdict, first value, last value] of consecutive sweep values with the same verdict
                for r in s["rows"]:
                    verdict = (r.get("verdict_by_tyre_model") or {"linear": r["verdict"]}).get(model)
                    if verdict is None:
                        continue
                    if runs and runs[-1][0] == verdict:
                        runs[-1][2] = r[s["key"]]
                    else:
                        runs.append([verdict, r[s["key"]], r[s["key"]]])
                if runs:
                    parts.append(("linear" if model == "linear" else "Magic Formula") + ": " + "; ".join(
                        f"{v} at {a:g}" + (f" to {b:g}" if b != a else "") for v, a, b in runs))
            sens = f"{s['label']}: " + ". ".join(parts)
        claim = " ".join(block["claim"].split())
        heading = (f"{block['finding']}: the paper's claim and the verdict" if "variants" in res
                   else f"{block['finding']}: step response")
        row = ([f"[{block['finding']}]({name}/report.md#{anchor(heading)})", claim] + cells("linear") + cells("magic_formula")
               + [key_numbers(res), rests_on(res), sens or "-"])
        rows.append("| " + " | ".join(row) + " |")
    table = ("| finding | the paper's claim | linear tyres: `step_steer` / `fixed_path` | verdict, linear tyres | "
             "Magic Formula tyres: `step_steer` / `fixed_path` | verdict, Magic Formula tyres | what the engine finds | "
             "what it rests on (preset, axle loads, comparisons) | sensitivity (verdicts over the sweep) |\n"
             "|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
    return INTRO + "\n## Findings and verdicts\n\n" + table + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m optim.paper", description=__doc__.splitlines()[0])
    ap.add_argument("--studies", default="studies/paper", help="folder of the paper's study files")
    ap.add_argument("--out", default="results/paper", help="output folder")
    args = ap.parse_args(argv)
    studies, out = Path(args.studies), Path(args.out)
    files = sorted(studies.glob("*.yaml"), key=lambda p: (ORDER.index(p.stem) if p.stem in ORDER else len(ORDER), p.stem))
    if not files:
        print(f"error: no study files in {studies}", file=sys.stderr)
        return 2
    names, caches = [], Caches()  # one owner for every study: those of one structure share graphs and solvers
    for f in tqdm(files, desc="paper studies", unit="study"):
        try:
            run_study(f, out / f.stem, caches=caches)
        except StudyError as exc:
            for line in exc.messages:
                print(f"error: {line}", file=sys.stderr)
            return 2
        names.append(f.stem)
    atomic_write(out / "README.md", summary(out, names))
    print(f"wrote {out}/README.md and {len(names)} study folders")
    return 0


if __name__ == "__main__":
    sys.exit(main())
