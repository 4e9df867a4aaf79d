"""Progress goes to stderr: a tqdm bar on a terminal, plain lines (no carriage returns) in a log,
the search's trials included; nothing when disabled.

Reference: the written text itself, and a search run's stderr written to a file.
"""
from __future__ import annotations

import io

from optim.runtime._progress import Lines, bar, is_progress
from tests.optim.sweep.test_resume import VEHICLE
from tests.optim.test_rundir_concurrency import Writer


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_plain_lines_off_a_terminal():
    out = io.StringIO()
    b = bar(total=200, desc="optuna trials", unit="trial", stream=out, leave=False)
    assert isinstance(b, Lines)
    for _ in range(200):
        b.update(1)
    b.close()
    text = out.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert all(is_progress(line) for line in lines) and not is_progress("error: sweep: no such file")
    assert lines[0].startswith("optuna trials: 0/200 trials (0 %), ") and lines[-1].startswith("optuna trials: 200/200 trials (100 %), ")


def test_iterating_a_range_and_a_line_every_interval():
    out = io.StringIO()
    seen = list(Lines(range(5), desc="pareto trials", unit="trial", stream=out, every=0.0))
    assert seen == [0, 1, 2, 3, 4]
    assert out.getvalue().splitlines()[-1].startswith("pareto trials: 5/5 trials (100 %)")
    assert len(out.getvalue().splitlines()) == 7  # the start, one per item (every=0), the end


def test_a_bar_on_a_terminal_and_nothing_when_disabled():
    from tqdm import tqdm

    tty = Tty()
    b = bar(total=3, desc="sweep", unit="row", stream=tty)
    assert isinstance(b, tqdm)
    b.update(3)
    b.close()
    assert "sweep" in tty.getvalue()
    quiet = io.StringIO()
    off = bar(range(3), desc="x", disable=True, stream=quiet)
    assert list(off) == [0, 1, 2] and quiet.getvalue() == ""


def test_a_search_in_a_log_reports_its_trials(tmp_path):
    study = tmp_path / "s.yaml"
    # the heavy vehicle's numbers without its tyre files: no tyres stage (cvxpy's import and the Magic Formula
    # solves, most of the run's CPU); the search's and the Pareto's progress lines are what is tested
    study.write_text("""
study: logged
""" + VEHICLE.format() + """\
maneuver: {kind: fixed_path, radius: 150.0, speeds_kmh: [30, 60, 90]}
design:
  variables: [{name: steer, axle: front2, bounds: [0.3, 1.0]}]
objective: {measure: max_axle}
search: {trials: 8, multistart: 0, polish: 0}
pareto: {handling: understeer_gradient_change, trials: 10}
""")
    # python -m optim.run with its stderr in a file (a log), forked from the test with the engine imported
    proc = Writer([study, "--out", tmp_path / "out", "--no-figures"], tmp_path / "stderr.log")
    assert proc.wait(timeout=300) == 0, proc.stderr()[-2000:]
    stderr = proc.stderr()
    assert "\r" not in stderr
    err = stderr.splitlines()
    assert any(line.startswith("optuna trials: 8/8 trials (100 %)") for line in err), stderr
    assert any(line.startswith("pareto trials: 10/10 trials (100 %)") for line in err), stderr
