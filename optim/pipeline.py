"""The run of a study: validate every block, then the core and the stages in dependency order.

``load_study(path | dict)`` validates the core study and, right after it, every optional block
(each stage checks its own against the validated ``Study``), and raises one ``StudyError`` listing
every problem found. ``run(study)`` computes, in this order:

1. the core's baseline and IPOPT optimum (``optim.core._optimize``), and what depends on the
   optimum: the scan through it and the kind x measure comparison;
2. the stages that may find a better optimum (the search), each given the optimum so far;
3. when one did, the scan and the comparison again, through the better optimum (the comparison
   started from it too);
4. the other stages, given the final core results;

then writes ``results.json``, ``report.md``, ``report.html``, ``study_resolved.json`` and the
figures, after all computing is done. Everything goes into the run's staging folder, published
at the end (``optim.rundir``): bad input writes nothing, and a crash, kill or full disk leaves
the previous complete run as it was. Figures are drawn in another process while the stages
compute (``optim.reporting._figures``).
"""
from __future__ import annotations

import dataclasses
import multiprocessing as mp
import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, cast

from optim import report, rundir
from optim.core import _optimize as optimize
from optim.inputs import _limits as limits
from optim.inputs._errors import StudyError, key_path
from optim.reporting._figures import SKIPPED, Renderer, png, without_images
from optim.reporting._mdtext import printable
from optim.results import RunResult, SolveResult, plain
from optim.rundir import disk_full
from optim.runtime._caches import Caches
from optim.runtime._options import RunOptions
from optim.runtime._output import atomic_write, provenance, write_json
from optim.runtime._procs import die_with_parent
from optim.stages import RunContext
from optim.stages.registry import STAGES, Registry
from optim.study import Study, load_core, messages

if TYPE_CHECKING:
    from optim.results import StageResult
    from optim.schema import CoreSpec
    from optim.stages._search import Started


def load_study(source: str | Path | dict, stages: Registry = STAGES) -> Study:
    """A study file (path) or dict -> validated ``Study``; raises ``StudyError`` with every problem.

    ``stages``: the registry whose blocks the study may hold (``optim.stages.registry``)."""
    # study_schema is pydantic's create_model with __base__=CoreSpec: a subclass of CoreSpec
    study, errors, (where, lines) = load_core(source, cast("type[CoreSpec]", stages.study_schema()))
    if study is not None:
        study = dataclasses.replace(study, resumable=stages.resumable())
        for stage in stages:
            if study.block(stage.key) is not None:
                errors += messages(where, lines, stage.check(study))
    if errors or study is None:  # load_core gives no study only with its problems
        raise StudyError(errors)
    return study


def solve(study: Study | str | Path | Mapping, caches: Caches | None = None) -> SolveResult:
    """The core of a study (a ``Study``, path or dict): baseline, optimum, per-axle wear, handling.
    ``caches``: as ``run``'s."""
    return optimize.solve(_as_study(study), caches)


def run_options(options: RunOptions | None = None, **flags: object) -> RunOptions:
    """``RunOptions`` from an object or a mapping of its fields, with ``flags`` on top (None: not given)."""
    base = options if isinstance(options, RunOptions) else RunOptions(**dict(options or {}))
    given = {k: v for k, v in flags.items() if v is not None}
    return RunOptions(**{**base.__dict__, **given})


def start(study: Study, out: Path, options: RunOptions, stages: Registry = STAGES, caches: Caches | None = None) -> dict:
    """key -> what an optimum stage started ahead of the core (the search's trials, forked), on ``caches``."""
    caches = caches if caches is not None else Caches()
    begun = {stage.key: stage.start(study, out, options, caches) for stage in stages
             if stage.finds_optimum and stage.applies(study)}
    return {key: b for key, b in begun.items() if b is not None}


def compute(study: Study, out: Path, options: RunOptions, on_core: Callable | None = None, started: dict[str, Started] | None = None,
            stages: Registry = STAGES, caches: Caches | None = None) -> tuple[SolveResult, dict]:
    """The core and every stage that applies: (core results, key -> StageResult).

    ``on_core(core)`` is called with the core's results as soon as they are known (the core's own
    optimum), and again if a stage found a better one, before the later stages. ``started``:
    from ``start`` (else each stage starts its own work when it runs). ``caches``: the owner of the
    problems and solvers the core and the stages share (``optim.runtime._caches``; None: one for this run).
    """
    started = started or {}
    try:
        return _compute(study, out, options, on_core, started, stages, caches if caches is not None else Caches())
    finally:
        for begun in started.values():
            begun.stop()  # collected by its stage (a no-op), unless the run failed first


def _compute(study: Study, out: Path, options: RunOptions, on_core: Callable | None, started: dict[str, Started], stages: Registry, caches: Caches) -> tuple[SolveResult, dict[str, StageResult]]:
    ctx = RunContext(out=out, options=options, started=started, caches=caches)
    core = optimize.baseline_of(study, caches)
    # the core's figures need only the optimum's wear and the scan: they are asked for before the
    # objective spread (whose Sobol sample imports scipy.stats, about 0.5 s) and compare are computed
    optimum = optimize.optimum_of(study, spread=False, caches=caches)
    if on_core is not None:
        on_core(optimize.derived(study, core, optimum, compare=False, caches=caches))
    optimum = optimize.with_spread(study, optimum, caches)
    # what follows from the core's own optimum, before the search: it stands unless the search improves
    # on it (the usual case)
    final = optimize.derived(study, core, optimum, caches=caches)
    done, improved = {}, False
    for stage in stages:
        if stage.finds_optimum and stage.applies(study):
            result = stage.run(study, core.replace(optimum=optimum), ctx)
            done[stage.key] = result
            if result.optimum is not None:
                optimum, improved = result.optimum, True
    if improved:
        final = optimize.derived(study, core, optimum, improved, caches=caches)
        if on_core is not None:
            on_core(final)
    core = final
    later = [stage for stage in stages if not stage.finds_optimum and stage.applies(study)]
    # stages with static figures (images in report.html too, no interactive twin) are computed first, so
    # their figures draw while the others compute and the page need not wait; results keep the registry's order
    results = {stage.key: stage.run(study, core, ctx) for stage in sorted(later, key=lambda stage: not stage.static_figures)}
    done.update((stage.key, results[stage.key]) for stage in later)
    return core, done


def run(study: Study | str | Path | Mapping, out: str | Path | None = None, options: RunOptions | None = None, *, caches: Caches | None = None, **flags: object) -> RunResult:
    """Run every stage of a study (a ``Study``, path or dict) and write its run folder.

    ``out``: the folder (default ``results/<study>/``); ``options``: a ``RunOptions`` (or a mapping
    of its fields); ``flags``: its fields by name (``seed=1, workers=2, resume=True, ...``), over
    ``options``; ``caches``: the owner of the problem graphs, problems and solvers the run builds
    (``optim.runtime._caches``; None: one for this run), which a process running many studies passes to each to
    reuse what they share. Raises ``StudyError`` on bad input.
    """

    options = run_options(options, **flags)
    rundir.check_options(options, Path(out) if out else None)  # flags and --out before any work
    # the figure process is forked first: it imports matplotlib while this process validates the study and readies
    # its stages and the search's trials, when the second core has nothing else to do (bad input ends it unused)
    with Renderer(enabled=options.figures):
        valid = _as_study(study)
        folder = Path(out) if out else Path("results") / valid.name
        rundir.check_options(options, folder)
        rundir.check_storage(options.storage, folder)
        options = _bounded_workers(valid, options)
        with rundir.RunDir(folder, valid, options) as rd:
            for note in rd.notes:
                print(note, file=sys.stderr)
            staged = _write(valid, rd.staging_path(), options, caches)
    return dataclasses.replace(staged, out=folder, results_json=folder / "results.json", report=folder / "report.md",
                               figures={name: folder / name for name in staged.figures})  # where publishing put them


def _bounded_workers(study: Study, options: RunOptions) -> RunOptions:
    """``--workers`` beyond this machine's cores is capped at them, with a one-line note (unless the study asks
    for more with ``workers_beyond_cores: true``, or a Dask scheduler runs them); the memory estimate is then
    checked for the workers the run will start."""

    workers = options.workers
    n = limits.cores()
    beyond = bool(study.config is not None and getattr(study.config, "workers_beyond_cores", False))
    if workers is not None and workers > n and not options.scheduler and not beyond:
        print(f"note: --workers {workers} capped at the {n} core{'s' * (n != 1)} of this machine (a study may ask for more with "
              "workers_beyond_cores: true)", file=sys.stderr)
        options = dataclasses.replace(options, workers=n)
    if options.workers is not None and study.config is not None:
        errors = limits.check(study.config, options.workers)
        if errors:
            where = study.source.get("path") or "(study)"
            raise StudyError([f"{where}: {key_path(loc)}: {msg}" for loc, msg in errors])
    return options


def _write(study: Study, out: Path, options: RunOptions, caches: Caches | None = None) -> RunResult:
    """Compute and write every file of the run into ``out`` (its staging folder), inside the run's ``Renderer``."""
    caches = caches if caches is not None else Caches()  # this run's, unless the caller owns one
    # the modules of the stages the study runs, imported (STAGES imports a stage when it applies) before the search's
    # trials are forked: they inherit them, not import them again (the figure process, forked before, imports the
    # plot modules of the figures it is asked for)
    for stage in STAGES:
        stage.applies(study)
    started = start(study, out, options, caches=caches)
    # the core's figures are asked for early, so they are drawn while the later stages compute
    core, stages = compute(study, out, options, on_core=report.figures, started=started, caches=caches)
    results = core.to_dict()
    sections: list[str] = []
    headlines: list[str] = []
    leads: list[str] = []
    for key, result in stages.items():
        results.update({k: plain(v) for k, v in result.sections.items()})
        results[key] = result.section()
        if result.lead:
            leads.append(result.lead)
        if result.markdown:
            (headlines if result.headline else sections).append(result.markdown)
    figures = {**report.figures(core), **{k: v for r in stages.values() for k, v in r.figures.items()}}
    text = report.build_report(core, sections, headlines, leads)
    results["provenance"] = provenance(study)
    if not options.figures:
        text = without_images(text, {name: SKIPPED for name in figures})
    resolved = {"spec": study.spec, "resolved": {"vehicle": results["vehicle"], "maneuver": results["maneuver"]},
                "provenance": results["provenance"]}
    # the figures report.html embeds as images first (it redraws the others from the results), so
    # the page is built while the others still draw
    static = [name for name in figures if name not in STAGES.web_figures()]
    written = _write_pngs(out, {name: png(figures[name]) for name in static})
    write_json(out / "study_resolved.json", resolved)
    atomic_write(out / "report.md", printable(text))  # no control character reaches report.md
    page = _Page(out, results, set(figures), forked=options.figures and len(static) < len(figures))
    try:
        later = _write_pngs(out, {name: png(fig) for name, fig in figures.items() if name not in static})
        # written while the page is built (its order in the staging folder is free: optim.rundir publishes it last)
        write_json(out / "results.json", results)  # checked finite
    except BaseException:
        page.stop()
        raise
    html = page.text()
    written.update(later)
    if html is not None and any(f"(figure {name} is not in the run folder)" in html for name in later):
        _write_html(out, results, set(figures))  # an interactive figure fell back to its image: now there
    return RunResult(out=out, results_json=out / "results.json", report=out / "report.md",
                     figures={name: out / name for name in written}, core=core, stages=stages, results=results)


def _write_pngs(out: Path, pngs: dict) -> dict:
    """Write the drawn figures (``--no-figures``: none); return those written."""
    written = {name: data for name, data in pngs.items() if data is not None}
    for name, data in written.items():
        atomic_write(out / name, data)
    return written


class _Page:
    """report.html written by a forked process while this one waits for the figures (or here).

    The fork dies with the run (``optim.runtime._procs``). If it fails, ``text`` writes the page here, so a
    warning or a full disk is reported as the run's own.
    """

    def __init__(self, out: Path, results: dict, figures: set, forked: bool) -> None:
        self.out, self.results, self.figures, self.proc = out, results, figures, None
        if forked and "fork" in mp.get_all_start_methods() and sys.platform != "darwin":
            self.proc = mp.get_context("fork").Process(target=_page_child, args=(out, results, figures), daemon=True,
                                                       name="report-html")
            self.proc.start()

    def text(self) -> str | None:
        if self.proc is not None:
            self.proc.join()
            if self.proc.exitcode == 0:
                return (self.out / "report.html").read_text()  # optim.web.report.NAME
        return _write_html(self.out, self.results, self.figures)

    def stop(self) -> None:
        if self.proc is not None and self.proc.is_alive():
            self.proc.terminate()
            self.proc.join()


def _web_report() -> ModuleType:
    """``optim.web.report``, imported by the process that writes the page."""
    # imported here for start-up time: the page's markdown parser (markdown_it) costs 0.03 s of CPU to import
    # (python -X importtime -c "import optim.run"), paid by the forked process that writes report.html, not the run
    from optim.web import report
    return report


def _page_child(out: Path, results: dict, figures: set) -> None:
    die_with_parent()
    try:
        _web_report().write_html(out, results, figures)
    except BaseException:  # noqa: BLE001 - quietly: the run writes the page itself and reports why
        os._exit(1)


def _write_html(out: Path, results: dict, figures: set) -> str | None:
    """report.html from what results.json will hold (``figures``: the names this run draws); its text, or None."""
    try:
        return _web_report().write_html(out, results, figures).read_text()
    except Exception as exc:  # noqa: BLE001 - a derived page: the run's results stand without it

        if disk_full(exc):
            raise
        print(f"warning: report.html not written ({type(exc).__name__}: {exc}); "
              "rebuild it with python -m optim.web.report OUT", file=sys.stderr)
        return None


def _as_study(study: Study | str | Path | Mapping) -> Study:
    if isinstance(study, Study):
        return study
    if isinstance(study, (str, Path, Mapping)):
        return load_study(dict(study) if isinstance(study, Mapping) else study)
    raise StudyError(f"a study is a Study, a file path or a dict, not {type(study).__name__}")
