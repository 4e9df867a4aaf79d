"""``report.html`` of a run folder: report.md's sections with interactive plotly figures.

``python -m optim.web.report RUN_DIR`` (``tyrewear report``) rebuilds it from the folder's results.json, report.md, PNGs and
sweep chunks alone; the run's write phase calls ``write_html(out, results)`` with the results it is
about to write. The page works offline: plotly.js is embedded, PNGs without an interactive
counterpart are embedded as data.
"""
from __future__ import annotations

import argparse
import html
import json
import os
import stat
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from optim.inputs._errors import StudyError
from optim.rundir import MANIFEST, read_manifest
from optim.runtime._output import _clean, atomic_write
from optim.stages.registry import STAGES
from optim.web import _page as page
from optim.web._load import load_run

if TYPE_CHECKING:
    from optim.web._load import Run

NAME = "report.html"

SWEEP_JS = """
<script>
(function(){
  var gd = document.getElementById("fig-sweep_heat_maps-0");
  var data = JSON.parse(document.getElementById("sweep-data").textContent);
  var ps = document.getElementById("sweep-pair"), qs = document.getElementById("sweep-quantity");
  function show(){
    var key = ps.value + "|" + qs.value, m = data.maps[key];
    if (!m) return;
    Plotly.restyle(gd, {x: [m.x], y: [m.y], z: [m.z], zmin: [m.zmin], zmax: [m.zmax]}, [0]);
    var names = Object.keys(data.marks);
    for (var k = 0; k < names.length; k++) {
      var d = data.marks[names[k]];
      Plotly.restyle(gd, {x: [[d[m.pair[0]]]], y: [[d[m.pair[1]]]]}, [k + 1]);
    }
    Plotly.relayout(gd, {"xaxis.title.text": m.xlabel, "yaxis.title.text": m.ylabel});
    gd.setAttribute("data-shown", key);
  }
  ps.addEventListener("change", show); qs.addEventListener("change", show);
})();
</script>
"""


def _sweep_controls(data: dict) -> str:
    def select(eid: str, label: str, options: Iterable[str]) -> str:
        opts = "".join(f'<option value="{html.escape(o)}">{html.escape(o)}</option>' for o in options)
        return f'<label for="{eid}">{label}</label><select id="{eid}">{opts}</select>'

    return ('<div class="controls">' + select("sweep-pair", "variable pair", data["pairs"])
            + select("sweep-quantity", "quantity", data["quantities"]) + "</div>")


def run_figures(folder: Path | str) -> set[str]:
    """The figures a run wrote, as its manifest lists them: top-level PNGs of ``run.json``'s artefacts."""

    arts = (read_manifest(Path(folder) / MANIFEST) or {}).get("artefacts") or {}
    return {name for name in arts if isinstance(name, str) and "/" not in name and name.endswith(".png")}


def _read_png(path: Path) -> bytes | None:
    """A figure's bytes, opened without following a link; None if it is not a regular file."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError:
        return None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            return None
        return fh.read()


class _Figures:
    """Builds each figure once, remembering the heat maps' control data for the page's script.

    ``allowed``: the figure file names the run wrote (its manifest, or the run itself while it writes):
    only those are ever read. An image report.md shows under any other name is not followed."""

    def __init__(self, run: Run, allowed: Iterable[str]) -> None:
        self.run = run
        self.allowed = set(allowed)
        self.sweep = None

    def __call__(self, src: str, alt: str) -> str:
        if src not in self.allowed:
            return f"<p><em>(image {html.escape(src)}: not a figure of this run, not shown)</em></p>"
        builder = STAGES.web_figures().get(src)
        stem = src.rsplit(".", 1)[0]
        note = ""
        if builder is not None:
            try:
                built = builder(self.run.results, self.run.folder)
            except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
                built = None  # results.json lacks what this figure needs: show the PNG, and say so
                note = (f'<p class="note">Static figure: the interactive one could not be drawn from results.json '
                        f"({html.escape(type(exc).__name__)}: {html.escape(str(exc))}).</p>")
            if isinstance(built, tuple):
                built, self.sweep = built
            if built:
                parts = [page.figure_html(fig, f"fig-{stem}-{k}") for k, fig in enumerate(built)]
                controls = _sweep_controls(self.sweep) if src == "sweep_heat_maps.png" and self.sweep else ""
                return f'<div class="figure" data-figure="{html.escape(src)}">{controls}' + "".join(parts) + "</div>"
        data = _read_png(self.run.folder / src) if "/" not in src else None
        if data is not None:
            return (f'<div class="figure static" data-figure="{html.escape(src)}">{note}'
                    f"{page.png_html(data, alt)}</div>")
        return f'{note}<p><em>(figure {html.escape(src)} is not in the run folder)</em></p>'


def verdict_rows(results: dict, link: Callable[[dict], str]) -> list:
    """Rows of the paper-verdict table for each block of ``results`` that judges a finding."""
    rows = []
    for block in results.values():
        if not (isinstance(block, dict) and block.get("verdict") and block.get("finding")):
            continue
        checks = block.get("checks") or {}
        if isinstance(checks, list):  # a stage that judges one manoeuvre (transient: the step steer)
            checks = {"step_steer": checks}
        cells = []
        for kind in ("step_steer", "fixed_path"):
            c = checks.get(kind) or []
            cells.append(f"{sum(bool(x.get('holds')) for x in c)}/{len(c)} checks hold" if c else "-")
        v = block["verdict"]
        rows.append([link(block), html.escape(block.get("claim", "")), *cells,
                     f'<span class="{page.verdict_class(v)}">{html.escape(v)}</span>'])
    return rows


VERDICT_HEADER = ["finding", "the paper's claim", "<code>step_steer</code>", "<code>fixed_path</code>", "verdict"]


def build_html(folder: Path | str, results: dict | None = None, figures: set | None = None) -> str:
    """The page; ``figures``: the figure names the run wrote (default: those its manifest lists)."""
    run = load_run(folder, results)
    res = run.results
    shown = _Figures(run, run_figures(folder) if figures is None else figures)
    body, sections, where = page.render_markdown(run.markdown, shown, {"paper-verdict"})
    verdicts = verdict_rows(res, lambda b: html.escape(b["finding"]))
    if verdicts:
        links = sorted(set(where.values()) - {""}, key=[s[1] for s in sections].index)
        titles = {sid: t for _, sid, t in sections}
        figs = ", ".join(f'<a href="#{sid}">{html.escape(titles[sid])}</a>' for sid in links)
        for row in verdicts:
            row.append(figs)
        block = ('<h2 id="paper-verdict">Paper verdict</h2>'
                 + page.table(VERDICT_HEADER + ["figures (their sections)"], verdicts))
        first = body.find("<h2")
        body = body[:first] + block + body[first:] if first >= 0 else body + block
        sections.insert(1, (2, "paper-verdict", "Paper verdict"))
    prov = res.get("provenance") or {}
    footer = (f"Generated by <code>python -m optim.web.report</code> from <code>results.json</code> of study "
              f"<code>{html.escape(res['study'])}</code> (study file {html.escape(str(prov.get('study_file') or 'unknown'))}, "
              f"git commit {html.escape(str(prov.get('git_commit') or 'unknown'))}). Units: SI unless an axis says otherwise.")
    scripts = ""
    if shown.sweep:
        scripts = page.json_script("sweep-data", shown.sweep) + SWEEP_JS
    return page.page(f"Study {res['study']}", body, sections, footer, scripts)


def write_html(folder: Path | str, results: dict | None = None, figures: set | None = None) -> Path:
    """Write ``report.html`` into the run folder; ``results``: the run's results (JSON-clean) if not yet written;
    ``figures``: the figure names the run writes (default: those its manifest lists)."""

    folder = Path(folder)
    if results is not None:

        results = json.loads(json.dumps(_clean(results)))  # exactly what results.json will hold
    text = build_html(folder, results, figures)
    atomic_write(folder / NAME, text)
    return folder / NAME


def main(argv: list[str] | None = None) -> int:

    ap = argparse.ArgumentParser(prog="python -m optim.web.report", description="(re)build report.html of a run folder")
    ap.add_argument("run_dir", help="a run folder (results.json, report.md, its PNGs)")
    ap.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    args = ap.parse_args(argv)
    try:
        path = write_html(args.run_dir)
    except StudyError as exc:
        for line in exc.messages:
            print(f"error: {line}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback, unless asked
        if args.debug:
            raise
        print(f"error: {args.run_dir}: results.json does not read as a run of this version "
              f"({type(exc).__name__}: {exc}); rerun with --debug for the traceback", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":  # python -m optim.web.report RUN_DIR (also tyrewear report)
    sys.exit(main())
