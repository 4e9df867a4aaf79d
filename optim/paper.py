"""``python -m optim.paper [--studies DIR] [--out DIR]``: rerun the seed paper, figure by figure.

Runs every study file in ``studies/paper/`` (``optim.run.run``: each writes
its report, plots and results.json into ``<out>/<study>/``) and then writes
``<out>/README.md``: the paper's findings against the engine's verdicts,
built from the results.json files just written. Default out:
``results/paper/``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from optim.errors import StudyError

ORDER = ["fig2a", "fig2b", "fig3", "fig4", "fig5a", "fig5b", "fig6", "fig8"]

INTRO = """# The seed paper, figure by figure

Cunha, da Silva & Costa Neto, *Modeling and qualitative analysis of tire wear for steady state
cornering maneuvers* (DINAME 2007), rerun with this engine on the shipped presets
(`light_commercial_vehicle`, `heavy_passenger_vehicle`; the paper's own parameters are not
public). Regenerate everything here with

    python -m optim.paper

Each finding is judged under the paper's comparison (`step_steer`: every design gets the same
1 deg steering input) and under a fair one (`fixed_path`: every design drives the same circle at
each speed - the circle the original vehicle drives under the step steer). A verdict is computed
from the numbers by the expectations in the study file (`studies/paper/<figure>.yaml`):
*holds* (both), *holds only under the fixed-input comparison*, *does not hold*. Each report
gives the numbers, the physical reason, and, where the verdict rests on a preset number the
paper does not give, a sensitivity sweep of that number.
"""


def anchor(heading: str) -> str:
    """GitHub's anchor of a markdown heading: lower case, punctuation dropped, spaces to hyphens."""
    keep = "".join(c for c in heading.lower() if c.isalnum() or c in " -_")
    return keep.replace(" ", "-")


def key_numbers(res) -> str:
    """The numbers behind a verdict in one cell: worst axles, or each variant's total wear change."""
    names = [a["name"] for a in res["vehicle"]["axles"]]
    if "variants" in res:
        v = res["variants"]
        cases = [(n, e) for n, e in v["cases"].items() if n != v["reference"]]
        if not cases:
            base = v["cases"]["original"]["kinds"]["step_steer"]
            worst = sorted({names[max(range(len(w)), key=w.__getitem__)] for w in base["wear"]})
            share = [100 * w / sum(base["axle_wear"]) for w in base["axle_wear"]]
            return (f"worst axle {', '.join(worst)}; wear shares " + ", ".join(f"{n} {s:.0f} %" for n, s in zip(names, share)))
        cells = []
        for n, e in cases:
            k = e["kinds"]
            design = ""
            if "design" in k.get("step_steer", {}):
                design = " at " + "/".join(f"{list(k[kk]['design'].values())[0]:.3f}" for kk in ("step_steer", "fixed_path") if kk in k)
            cells.append(f"{n}{design}: " + " / ".join(f"{k[kk]['total_change_percent']:+.1f} %" for kk in ("step_steer", "fixed_path") if kk in k))
        return "total wear change step / path: " + "; ".join(cells)
    t = res["transient"]
    out = []
    for run in t["runs"]:
        w = run["settled_wear_power"]
        c = run["cumulative_wear"]
        out.append(f"{run['speed'] * 3.6:g} km/h: settled worst {names[w.index(max(w))]}, cumulative worst {names[c.index(max(c))]}")
    return "; ".join(out)


def summary(out: Path, names) -> str:
    rows = []
    for name in names:
        res = json.loads((out / name / "results.json").read_text())
        block = res.get("variants") or res.get("transient")
        holds = block.get("holds", {})
        checks = block.get("checks")
        if isinstance(checks, list):  # transient: the claim is the first (settled) check, the same under both
            checks = {k: checks[:1] for k in holds}

        def cell(k):
            if holds.get(k) is None:
                return "-"
            cs = checks.get(k, [])
            return ("holds" if holds[k] else "fails") + f" ({sum(c['holds'] for c in cs)}/{len(cs)} checks)"

        sens = ""
        if res.get("variants", {}).get("sensitivity"):
            s = res["variants"]["sensitivity"]
            runs = []  # consecutive sweep values with the same verdict
            for r in s["rows"]:
                if runs and runs[-1][0] == r["verdict"]:
                    runs[-1][2] = r[s["key"]]
                else:
                    runs.append([r["verdict"], r[s["key"]], r[s["key"]]])
            sens = f"{s['label']}: " + "; ".join(
                f"{v} at {a:g}" + (f" to {b:g}" if b != a else "") for v, a, b in runs)
        claim = " ".join(block["claim"].split())
        numbers = key_numbers(res)
        heading = (f"{block['finding']}: the paper's claim and the verdict" if "variants" in res
                   else f"{block['finding']}: step response")
        rows.append(f"| [{block['finding']}]({name}/report.md#{anchor(heading)}) | {claim} | {cell('step_steer')} | {cell('fixed_path')} | "
                    f"{numbers} | **{block['verdict']}** | {sens or '-'} |")
    table = ("| finding | the paper's claim | `step_steer` | `fixed_path` | what the engine finds | verdict | "
             "sensitivity (verdicts over the sweep) |\n|---|---|---|---|---|---|---|\n" + "\n".join(rows))
    return INTRO + "\n## Findings and verdicts\n\n" + table + "\n"


def main(argv=None) -> int:
    from optim.output import atomic_write
    from optim.run import run

    ap = argparse.ArgumentParser(prog="python -m optim.paper", description=__doc__.splitlines()[0])
    ap.add_argument("--studies", default="studies/paper", help="folder of the paper's study files")
    ap.add_argument("--out", default="results/paper", help="output folder")
    args = ap.parse_args(argv)
    studies, out = Path(args.studies), Path(args.out)
    files = sorted(studies.glob("*.yaml"), key=lambda p: (ORDER.index(p.stem) if p.stem in ORDER else len(ORDER), p.stem))
    if not files:
        print(f"error: no study files in {studies}", file=sys.stderr)
        return 2
    try:
        from tqdm import tqdm
    except ImportError:  # progress is a nicety
        tqdm = lambda it, **kw: it  # noqa: E731
    names = []
    for f in tqdm(files, desc="paper studies", unit="study"):
        try:
            run(f, out / f.stem)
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
