"""``python -m optim.compare RUN_DIR... [--out FILE]``: one web page putting runs side by side.

``python -m optim.compare results`` compares every run below ``results/`` into ``results/index.html``.

For each run (its results.json): the objective, the optimum design, each axle's wear change and the
handling changes, the solver status, a link to its report; the duty cycle's answer of route studies;
the paper verdicts of runs that judge a
finding, linking to the verdict's section of each run's report.html; and the differences between the
runs' resolved studies (study_resolved.json), key by key. Default output: ``index.html`` in the runs'
common parent folder. Works offline (plotly.js embedded).
"""
from __future__ import annotations

import argparse
import html
import json
import os
import sys
from collections.abc import Iterable
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, cast

from optim.inputs._errors import StudyError
from optim.objectives import MEASURES, axle_scale
from optim.runtime._output import atomic_write
from optim.web import _page as page
from optim.web._figures import COLOURS, figure, layout, trace
from optim.web._load import Run, load_run
from optim.web.report import NAME as REPORT
from optim.web.report import VERDICT_HEADER, verdict_rows

if TYPE_CHECKING:
    from optim.study import Objective

HANDLING = (("understeer_gradient", "rad s^2/m"), ("equivalent_wheelbase", "m"), ("characteristic_speed", "m/s"),
            ("critical_speed", "m/s"))


def _e(v: object) -> str:
    return html.escape(str(v))


def _f(v: float | str | None, digits: int = 5) -> str:
    if v is None:
        return "-"
    if isinstance(v, str):
        return _e(v)
    return f"{v:.{digits}g}"


def _pct(new: float | str | None, old: float | str | None) -> str:
    try:  # a results.json value: None gives "-"
        new, old = float(new), float(old)  # type: ignore[arg-type]

    except (TypeError, ValueError):
        return "-"
    if not (old and abs(old) != float("inf") and abs(new) != float("inf")):
        return "-"
    return f"{100 * (new - old) / old:+.2f} %"


def _label(run: Run, runs: list[Run]) -> str:
    """A run's column name: its study, with the folder where two runs share a study name."""
    name = run.results["study"]
    same = [r for r in runs if r.results["study"] == name]
    return name if len(same) == 1 else f"{name} ({run.folder.name})"


def _link(run: Run, out_dir: Path, fragment: str = "") -> str:
    target = run.folder / REPORT if (run.folder / REPORT).is_file() else run.folder / "report.md"
    return html.escape(os.path.relpath(target, out_dir)) + (f"#{fragment}" if fragment else "")


def runs_table(runs: list[Run], labels: list[str], out_dir: Path) -> str:
    rows = []
    for run, lab in zip(runs, labels):
        r = run.results
        opt = r.get("optimum")
        sol = (opt or {}).get("solver") or {}
        prov = r.get("provenance") or {}
        rows.append([f'<a href="{_link(run, out_dir)}">{_e(lab)}</a>', f"<code>{_e(r['maneuver']['kind'])}</code>",
                     f"<code>{_e(r['objective_spec']['measure'])}</code>", _f(r["baseline"]["objective"], 7),
                     _f(opt["objective"], 7) if opt else "-",
                     _pct(opt["objective"], r["baseline"]["objective"]) if opt else "-",
                     (f"{_e(sol.get('status'))}" + ("" if sol.get("success") else " (<b>not a success</b>)")) if sol else "not optimised",
                     _e(opt.get("found_by") or "IPOPT from the baseline") if opt else "-",
                     f"<code>{_e(str(prov.get('git_commit') or '-')[:12])}</code>"])
    return page.table(["run", "maneuver", "measure", "baseline objective [N m]", "optimum objective [N m]", "change",
                       "solver status", "optimum found by", "git commit"], rows)


def _wide(table: str) -> str:
    """A table with a column per run: scrolls sideways rather than squeezing the columns."""
    return f'<div class="wide">{table}</div>'


def design_table(runs: list[Run], labels: list[str]) -> str:
    names = []
    for run in runs:
        for k in (run.results.get("optimum") or {}).get("design", {}):
            if k not in names:
                names.append(k)
    rows = []
    for k in names:
        row = [f"<code>{_e(k)}</code>"]
        for run in runs:
            opt = run.results.get("optimum") or {}
            if k in opt.get("design", {}):
                x, x0 = opt["design"][k], opt["design_baseline"][k]
                change = _pct(x, x0) if x0 and x * x0 > 0 else f"{x - x0:+.4g}"  # a per cent means nothing across zero
                row.append(f"{_f(x0, 6)} &rarr; <b>{_f(x, 6)}</b> ({change})")
            else:
                row.append("-")
        rows.append(row)
    return _wide(page.table(["design variable [its unit]"] + [_e(lab) for lab in labels], rows)) if rows else \
        "<p>No run has design variables.</p>"


def _axles(runs: list[Run]) -> list[str]:
    names = []
    for run in runs:
        for a in run.results["vehicle"]["axles"]:
            if a["name"] not in names:
                names.append(a["name"])
    return names


def axle_measure(run: Run, which: str) -> tuple[list | None, str]:
    """Each axle's speed-weighted sum under the run's measure at ``which`` (``baseline`` or ``optimum``), and
    its unit: the paper's Eq. 11 index [N m] (``total``, ``max_axle``), or friction work [J/m] per axle, per
    tyre or per kg of one tyre's usable tread (the physical measures, ``optim.objectives.axle_scale``).
    None where the run does not hold it (no optimum; a physical measure without its friction work or tread)."""


    r = run.results
    evaluation = r.get(which)
    measure = r["objective_spec"]["measure"]
    m = MEASURES.get(measure)
    if evaluation is None or m is None:
        return None, ""
    if m.BASIS == "index":
        return list(evaluation["axle_wear"]), "N m"
    spec = r["objective_spec"]
    tyres = spec.get("tyres") or [a.get("tyres", 1) for a in r["vehicle"]["axles"]]
    tread = spec.get("tread_mass")
    work = evaluation.get("axle_friction_work")
    if work is None or (m.PER == "tread" and not tread):
        return None, m.UNIT
    scale = axle_scale(measure, cast("Objective", SimpleNamespace(tyres=tyres, tread_mass=tread or [1.0] * len(tyres))))  # its per-axle parts
    return [float(w * f) for w, f in zip(work, scale)], m.UNIT


def wear_change(run: Run) -> dict:
    """Axle name -> change of its speed-weighted sum under the run's measure from the baseline to the optimum [%]."""
    r = run.results
    base, _ = axle_measure(run, "baseline")
    opt, _ = axle_measure(run, "optimum")
    if base is None or opt is None:
        return {}
    names = [a["name"] for a in r["vehicle"]["axles"]]
    return {n: 100 * (o - b) / b for n, o, b in zip(names, opt, base) if b}


def wear_table(runs: list[Run], labels: list[str]) -> str:
    rows = []
    for name in _axles(runs):
        row = [_e(name)]
        for run in runs:
            r = run.results
            names = [a["name"] for a in r["vehicle"]["axles"]]
            if name not in names:
                row.append("-")
                continue
            i = names.index(name)
            base, unit = axle_measure(run, "baseline")
            opt, _ = axle_measure(run, "optimum")
            if base is None:
                row.append("-")
                continue
            b = base[i]
            row.append(f"{_f(b)} &rarr; {_f(opt[i])} ({_pct(opt[i], b)}) {_e(unit)}" if opt is not None else f"{_f(b)} {_e(unit)}")
        rows.append(row)
    return _wide(page.table(["axle: speed-weighted sum under the run's measure (the paper's Eq. 11 index, or friction work "
                             "per axle, per tyre or per kg of tread)"] + [_e(lab) for lab in labels], rows))


def handling_table(runs: list[Run], labels: list[str]) -> str:
    rows = []
    for key, unit in HANDLING:
        row = [f"{_e(key)} [{_e(unit)}]"]
        for run in runs:
            r = run.results
            hb = r["baseline"]["handling"].get(key)
            ho = (r.get("optimum") or {}).get("handling", {}).get(key)
            row.append(f"{_f(hb)} &rarr; {_f(ho)} ({_pct(ho, hb)})" if ho is not None else _f(hb))
        rows.append(row)
    return _wide(page.table(["handling metric"] + [_e(lab) for lab in labels], rows))


def wear_figure(runs: list[Run], labels: list[str]) -> dict | None:
    fig = figure()
    for k, (run, lab) in enumerate(zip(runs, labels)):
        ch = wear_change(run)
        if ch:
            fig["data"].append(trace("bar", x=list(ch), y=list(ch.values()), name=lab, marker=dict(color=COLOURS[k % len(COLOURS)]),
                                 hovertemplate=f"{lab}<br>%{{x}}: %{{y:+.2f}} %<extra></extra>"))
    if not fig["data"]:
        return None
    return layout(fig, "Change of each axle's speed-weighted sum under its run's measure, optimum against baseline", "axle",
                   "change [%]", barmode="group")


def flatten(obj: object, prefix: str = "") -> dict:
    """Dotted keys to leaf values (lists of numbers stay one value)."""
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    if isinstance(obj, list) and any(isinstance(v, (dict, list)) for v in obj):
        out = {}
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}[{i}]"))
        return out
    return {prefix: obj}


CELL_CHARS = 120  # longer values are cut in the cell; the whole value is its tooltip


def _cell(text: str, same: bool) -> str:
    short = text if len(text) <= CELL_CHARS else text[:CELL_CHARS] + " ..."
    cls = ' class="same"' if same else ""  # as in the first run
    return f'<span title="{_e(text)}"{cls}>{_e(short)}</span>' if short != text or same else _e(text)


def study_diff(runs: list[Run], labels: list[str]) -> str:
    flat = [flatten(r.resolved) if r.resolved is not None else None for r in runs]
    have = [f for f in flat if f is not None]
    if len(have) < 2:
        return "<p>Fewer than two runs have a study_resolved.json: nothing to compare.</p>"
    keys = []
    for f in have:
        keys += [k for k in f if k not in keys]
    rows = []
    for k in keys:
        vals = [f.get(k, "(absent)") if f is not None else "(no study_resolved.json)" for f in flat]
        if len({json.dumps(v, sort_keys=True) for v in vals}) > 1:
            texts = [json.dumps(v) if not isinstance(v, str) else v for v in vals]
            cells = [_cell(t, same=k > 0 and t == texts[0]) for k, t in enumerate(texts)]
            rows.append([f"<code>{_e(k)}</code>"] + cells)
    same = len(keys) - len(rows)
    if not rows:
        return f"<p>The resolved studies are identical ({len(keys)} keys).</p>"
    return (f"<p>{len(rows)} of {len(keys)} keys differ ({same} are the same in every run); "
            "<code>spec</code> is the study file as validated, <code>resolved</code> the vehicle and maneuver it "
            "resolves to (SI), <code>provenance</code> where the run came from; grey: as in the first run.</p>"
            + '<div class="scroll">' + page.table(["key"] + [_e(lab) for lab in labels], rows) + "</div>")


def route_table(runs: list[Run], labels: list[str]) -> str:
    """The duty cycle's answer of each route study (results.json ``route_duty_cycle``): its optimum,
    the objective's change, the first tyres to replace, and what the core maneuver's optimum costs there."""
    rows = []
    for run, lab in zip(runs, labels):
        duty = run.results.get("route_duty_cycle")
        if not duty or "duty_optimum" not in duty.get("designs", {}):
            continue
        d, f, life = duty["designs"], duty["objective"], duty["duty_cycle_life"]

        def first(name: str) -> str:
            x = life.get(name) or {}
            return f"{_e(x['first_worn_axle'])} after {x['first_worn_km']:,.0f} km" if x.get("first_worn_km") else "-"

        circle = (f"{100 * (f['circle_optimum'] / f['duty_optimum'] - 1):+.2f} %" if "circle_optimum" in f and f["duty_optimum"]
                  else "-")
        rows.append([_e(lab), ", ".join(_e(r["name"]) for r in duty["routes"]), f"<code>{_e(duty['measure'])}</code>",
                     "<br>".join(f"{_e(k)} = <b>{_f(v)}</b>" for k, v in d["duty_optimum"].items()),
                     _f(f["baseline"]), _f(f["duty_optimum"]), _pct(f["duty_optimum"], f["baseline"]),
                     first("baseline"), first("duty_optimum"), first("tread_life_optimum"), circle])
    return page.table(["run", "routes", "measure", "duty-cycle optimum", "baseline [J/m]", "optimum [J/m]", "change",
                       "first tyres, baseline", "first tyres, optimum", "first tyres, longest-life design",
                       "core optimum over the duty cycle"], rows) if rows else ""


def verdict_table(runs: list[Run], out_dir: Path) -> str:
    rows = []
    for run in runs:
        def link(b: dict, run: Run = run) -> str:  # report.html's verdict table, which links on to the figures' sections
            fragment = "paper-verdict" if (run.folder / REPORT).is_file() else ""
            return f'<a href="{_link(run, out_dir, fragment)}">{_e(b["finding"])}</a>'
        rows += verdict_rows(run.results, link)
    return page.table(VERDICT_HEADER, rows) if rows else ""


def build_index(folders: Iterable[Path], out: Path) -> str:
    runs, errors = [], []
    for folder in folders:
        try:
            runs.append(load_run(folder))
        except StudyError as exc:
            errors += exc.messages
    if errors:
        raise StudyError(errors)
    labels = [_label(r, runs) for r in runs]
    out_dir = out.parent
    parts, sections = [], [(1, "runs-compared", "Runs compared")]

    def section(sid: str, title: str, content: str) -> None:
        sections.append((2, sid, title))
        parts.append(f'<h2 id="{sid}">{html.escape(title)}</h2>\n{content}')

    parts.append(f'<h1 id="runs-compared">Runs compared</h1><p>{len(runs)} runs; each name links to its report.</p>')
    section("runs", "Objective and solver", runs_table(runs, labels, out_dir))
    section("design", "Optimum design", design_table(runs, labels))
    fig = wear_figure(runs, labels)
    section("wear", "Wear per axle", wear_table(runs, labels)
            + (f'<div class="figure" data-figure="wear_change">{page.figure_html(fig, "fig-wear_change-0")}</div>' if fig else ""))
    section("handling", "Handling", handling_table(runs, labels))
    routes = route_table(runs, labels)
    if routes:
        section("routes", "Duty cycles on real routes",
                "<p>Each route study's answer: the design that wears least over its duty cycle, and its first tyres "
                "to replace (tread life at the central abrasion coefficient).</p>" + _wide(routes))
    verdicts = verdict_table(runs, out_dir)
    if verdicts:
        section("paper-verdicts", "Paper verdicts", "<p>Each finding links to its verdict's section.</p>" + verdicts)
    section("study-diff", "Differences of the resolved studies", study_diff(runs, labels))
    footer = "Generated by <code>python -m optim.compare</code> from each run's results.json and study_resolved.json."
    return page.page("Runs compared", "\n".join(parts), sections, footer)


MAX_DEPTH = 3  # a folder of runs: run folders this deep below it


def expand(folders: Iterable[str | Path]) -> list[Path]:
    """Run folders: each given folder, or where it holds no run itself, the run folders below it
    (results.json within MAX_DEPTH levels), e.g. ``results/`` for every shipped study."""
    out = []
    for folder in map(Path, folders):
        found = []
        if folder.is_dir() and not (folder / "results.json").exists() and not (folder / "report.md").exists():
            found = sorted({p.parent for depth in range(1, MAX_DEPTH + 1)
                            for p in folder.glob("/".join(["*"] * depth) + "/results.json")})
        out += found or [folder]
    return out


def main(argv: list[str] | None = None) -> int:

    ap = argparse.ArgumentParser(prog="python -m optim.compare", description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="run folders (each with results.json), or folders of runs (e.g. results/)")
    ap.add_argument("--out", help="the page to write (default: index.html in the runs' common parent folder)")
    ap.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    args = ap.parse_args(argv)
    folders = expand(args.runs)
    if args.out:
        out = Path(args.out)
    elif len(args.runs) == 1 and folders != [Path(args.runs[0])]:
        out = Path(args.runs[0]) / "index.html"  # a folder of runs: its index
    else:
        try:
            out = Path(os.path.commonpath([f.resolve().parent for f in folders])) / "index.html"
        except ValueError:
            out = Path("index.html")
    try:
        text = build_index(folders, out)
    except StudyError as exc:
        for line in exc.messages:
            print(f"error: {line}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback, unless asked
        if args.debug:
            raise
        print(f"error: a run's results.json does not read as a run of this version ({type(exc).__name__}: {exc}); "
              "rerun with --debug for the traceback", file=sys.stderr)
        return 2
    atomic_write(out, text)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
