"""Figures: drawn in another process while the run computes, the same bytes as drawn in-process;
``--no-figures`` draws none and links none; repeated multistarts in-process match worker processes."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}

SCRIPT = textwrap.dedent("""
    import sys
    from optim.reporting import _plots as plots
    from optim.reporting._figures import Renderer, png
    args = ("steer[front2]", "-", [0.3, 0.6, 1.0], [3.0e3, 2.9e3, 3.4e3], {"optimum": (0.6, 2.9e3)}, "scan")
    with Renderer() as r:
        handle = plots.objective_scan(*args)
        again = plots.objective_scan(*args)  # the same figure asked twice is drawn once
        assert again is handle and len(r.jobs) == 1
        assert "matplotlib" not in sys.modules, "the run's process imported matplotlib"
        elsewhere = png(handle)
    with Renderer(enabled=False):
        assert png(plots.objective_scan(*args)) is None
    here = plots.objective_scan(*args)  # no renderer: drawn in this process, now
    assert "matplotlib" in sys.modules
    assert elsewhere[:8] == b"\\x89PNG\\r\\n\\x1a\\n" and elsewhere == here
    print("ok")
""")


def test_renderer_draws_elsewhere_the_same_png():
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, cwd=ROOT, env=ENV, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr


def test_no_figures_writes_no_png_and_links_none(tmp_path):
    import yaml

    from optim.cli import run_main

    # the van's study at two speeds: each of its stages (scan, optimum, compare) still has its figures to skip
    spec = yaml.safe_load((ROOT / "studies" / "light_commercial_vehicle.yaml").read_text())
    spec["maneuver"]["speeds_kmh"] = [20, 80]
    (tmp_path / "van.yaml").write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    assert run_main([str(tmp_path / "van.yaml"), "--out", str(out), "--no-figures"]) == 0
    assert (out / "results.json").is_file() and not list(out.glob("*.png"))
    report = (out / "report.md").read_text()
    assert ".png)" not in report and "## " in report


def test_multistart_in_process_matches_worker_processes(tmp_path):
    from optim.pipeline import load_study
    from optim.problem import build_problem
    from optim.search._multistart import solve_starts, spread

    path = ROOT / "studies" / "heavy_passenger_vehicle.yaml"
    study = load_study(path)
    problem = build_problem(study)
    starts = spread(problem.lower, problem.upper, 3, "sobol", seed=5)
    here = solve_starts(study, starts, 1, problem)
    there = solve_starts(study, starts, 2)
    for a, b in zip(here, there):
        assert a["status"] == b["status"] == "Solve_Succeeded"
        assert a["x0"] == b["x0"] and a["iterations"] == b["iterations"]
        assert np.allclose(a["x"], b["x"], rtol=0, atol=1e-12) and a["feasible"] == b["feasible"]


def test_the_renderer_dies_with_the_run():
    script = textwrap.dedent("""
        import os, sys, time
        from optim.reporting._figures import Renderer
        r = Renderer().__enter__()
        (pid,) = [p.pid for p in r.pool._processes.values()]
        print(pid, flush=True)
        os._exit(0)  # the run's process ends without closing the renderer (as after kill -9)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, env=ENV, timeout=120)
    pid = int(proc.stdout.split()[0])
    import time

    for _ in range(600):  # waits on the process's state (at most a minute: only a stuck renderer takes that long)
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        if Path(f"/proc/{pid}/status").exists() and "zombie" in Path(f"/proc/{pid}/status").read_text():
            return
        time.sleep(0.1)
    os.kill(pid, 9)
    raise AssertionError("the renderer outlived the run")


def test_the_main_study_figures_are_not_clipped(main_run):
    """Every PNG of the main study has a blank frame all round (tight layout's padding): no title, label or legend
    runs off the image; and each is drawn at the PNG's resolution."""
    import io

    from PIL import Image

    from optim.reporting._figures import DPI

    pngs = sorted(main_run.glob("*.png"))
    assert {p.name for p in pngs} >= {"wear_vs_speed.png", "objective_scan.png", "roll_load_transfer.png", "search.png",
                                      "tyres.png", "bound_steer_relation.png", "pareto_front.png"}
    for path in pngs:
        image = Image.open(io.BytesIO(path.read_bytes()))
        assert round(image.info["dpi"][0]) == DPI, path.name
        ink = (np.asarray(image.convert("RGB")) < 250).any(axis=2)
        rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
        margins = (rows[0], ink.shape[0] - 1 - rows[-1], cols[0], ink.shape[1] - 1 - cols[-1])
        assert min(margins) >= 4, f"{path.name}: ink {margins} px from the top, bottom, left, right edge"


def test_the_figure_process_imports_a_plot_module_without_its_stage_engine():
    """The figure process imports a plot module to draw it; the tyres figure needs none of the stage's solvers."""
    code = "import sys, optim.analyses.tyres._plots; print('optim.analyses.tyres._engine' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=ENV, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip() == "False", proc.stderr


def test_asking_the_lazy_pyplot_for_a_private_name_imports_no_matplotlib(monkeypatch):
    """inspect.unwrap, copy and pytest ask an object for ``__wrapped__`` and the like: the answer is no, without
    importing matplotlib (with matplotlib made unimportable, an import would raise instead of answering)."""
    import copy
    import inspect

    from optim.reporting._figures import plt

    monkeypatch.setitem(sys.modules, "matplotlib", None)
    assert not hasattr(plt, "__wrapped__") and not hasattr(plt, "_pytestfixturefunction")
    assert inspect.unwrap(plt) is plt and copy.copy(plt) is not None


def test_the_figure_process_runs_at_a_lower_priority_than_the_run():
    """The figures are drawn beside the run's critical path: where the cores are short, they yield to it."""
    from optim.reporting._figures import NICENESS, Renderer

    with Renderer() as r:
        r.pool.submit(int).result()  # its initializer has run
        (pid,) = r.pool._processes
        assert os.getpriority(os.PRIO_PROCESS, pid) == min(19, os.getpriority(os.PRIO_PROCESS, 0) + NICENESS)
    assert NICENESS > 0


def test_a_failed_run_ends_its_figure_process():
    """A run that fails (a bad input found while it computes: exit 2) wants no figure: its figure process, maybe
    still importing matplotlib, is ended and reaped as the renderer closes, not left to finish."""
    import multiprocessing

    import pytest

    from optim.reporting._figures import Renderer

    with pytest.raises(RuntimeError, match="the run failed"), Renderer() as r:
        (proc,) = r.pool._processes.values()
        raise RuntimeError("the run failed")
    assert proc.exitcode is not None and proc not in multiprocessing.active_children()


def _ready_to_draw() -> tuple[bool, int]:
    """In the figure process: mathtext's grammar built? how many objects the collector still walks?"""
    import gc

    import matplotlib.mathtext

    return matplotlib.mathtext.MathTextParser._parser is not None, len(gc.get_objects())


def test_the_figure_process_readies_matplotlib_before_the_first_figure():
    """While the run's process still imports, the figure process builds what matplotlib makes on first use (the
    font measured, mathtext's grammar for a log axis's tick labels), and freezes matplotlib's own objects with the
    inherited ones: its collections during the figures walk the figures' objects only (some 50 000 more else)."""
    from optim.reporting._figures import Renderer

    with Renderer() as r:
        built, tracked = r.pool.submit(_ready_to_draw).result()
    assert built
    assert tracked < 1000
