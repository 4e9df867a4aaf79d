"""``tyrewear``, the console script (``optim.cli``, declared in pyproject.toml's ``[project.scripts]``):
each subcommand as a user types it. References: the run folder's own check (``optim.rundir.state``), the
files each command writes, and the one-line messages of bad input.

The installed script runs as a process where the process is what is checked (its commands, a run, a
failed check of the run folder, exit codes); rebuilding the report, comparing, the messages of ``check``
and each command's help come from ``optim.cli.main`` in-process, the function the script calls."""
from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from optim import cli, rundir
from tests.optim.sweep.test_resume import VEHICLE

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = shutil.which("tyrewear", path=str(Path(sys.executable).parent)) or shutil.which("tyrewear")
STUDY = """\
study: cli_study
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
"""

# the study the script runs: the heavy vehicle's numbers without tyre files (no tyres stage, whose cvxpy import and
# Magic Formula solves would take the run's process half its CPU); the commands are what is tested
RUN_STUDY = STUDY.replace("vehicle: {preset: heavy_passenger_vehicle}\n", VEHICLE.format())


def tyrewear(*args, cwd=ROOT):
    assert SCRIPT, "the tyrewear console script is not installed (pip install -e .)"
    return subprocess.run([SCRIPT, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=600)


def test_the_script_lists_its_commands():
    proc = tyrewear("--help")
    assert proc.returncode == 0
    for command in ("run", "report", "compare", "paper", "check"):
        assert f"tyrewear {command} " in proc.stdout
    proc = tyrewear("optimise")
    assert proc.returncode == 2 and proc.stderr.strip() == "error: unknown command 'optimise' (commands: run, report, compare, paper, check)"


def test_check_names_a_bad_study_and_writes_nothing(tmp_path, monkeypatch, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(STUDY.replace("bounds: [0.3, 1.0]", "bounds: [1.0, 0.3]"))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["check", str(bad)]) == 2
    out = capsys.readouterr()
    assert out.err.strip() == f"error: {bad}:6: design.variables[0]: bounds [1.0, 0.3] are inverted or empty (need lower < upper)"
    assert out.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_run_report_check_and_compare_a_study(tmp_path, capsys):
    study, out = tmp_path / "s.yaml", tmp_path / "out"
    study.write_text(RUN_STUDY)
    proc = tyrewear("run", study, "--out", out, "--no-figures")  # the script: a run, exit 0
    assert proc.returncode == 0, proc.stderr
    assert rundir.state(out)[0] == "complete"
    html = (out / "report.html").read_text()
    (out / "report.html").unlink()
    # report, check and compare: the function the script calls, in this process (the script's exit codes
    # are checked by the run above, the failed check below and the command listing)
    assert cli.main(["report", str(out)]) == 0
    assert (out / "report.html").read_text() == html  # rebuilt from the folder alone
    assert cli.main(["check", str(out)]) == 0  # rebuilt byte for byte: the run is as its manifest says
    assert cli.main(["compare", str(out), "--out", str(tmp_path / "index.html")]) == 0
    assert "cli_study" in (tmp_path / "index.html").read_text()
    capsys.readouterr()
    (out / "study_resolved.json").unlink()
    proc = tyrewear("check", out)  # the script: a failed check, exit 1
    assert proc.returncode == 1 and "study_resolved.json: missing" in proc.stdout


def test_check_lists_the_blocks_not_the_scalar_keys(tmp_path, capsys):
    study, plain = tmp_path / "s.yaml", tmp_path / "plain.yaml"
    study.write_text(STUDY + "workers_beyond_cores: true\ndescription: a study\n")
    plain.write_text(STUDY)
    assert cli.main(["check", str(study), str(plain)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        f"{path}: valid study 'cli_study' (vehicle, maneuver, design, objective, solver)" for path in (study, plain)]


@pytest.mark.parametrize("command", ["run", "report", "compare", "paper", "check"])
def test_each_command_has_its_help(command, capsys):
    try:
        code = cli.main([command, "--help"])
    except SystemExit as exc:  # argparse's --help exits 0 after printing
        code = exc.code
    assert code == 0 and "usage:" in capsys.readouterr().out


def test_python_m_optim_run_stays():
    proc = subprocess.run([sys.executable, "-m", "optim.run", "--help"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and "usage: python -m optim.run" in proc.stdout


def _imports_of_optim_run(path: Path) -> list[int]:
    """Lines of ``path`` that import the module ``optim.run`` (``import optim.run``, ``from optim.run import ...``,
    ``importlib.import_module("optim.run")``); ``from optim import run`` imports the function."""
    text = path.read_text()
    if not re.search(r"optim\s*\.\s*run\b", text):  # a file that never names the module imports it nowhere:
        return []  # only those that do are parsed (parsing every file costs over a second of CPU)
    lines = []
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, ast.Import) and any(a.name == "optim.run" for a in node.names):
            lines.append(node.lineno)
        elif isinstance(node, ast.ImportFrom) and node.module == "optim.run":
            lines.append(node.lineno)
        elif (isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant)
              and node.args[0].value == "optim.run"):
            lines.append(node.lineno)
    return lines


def test_no_module_imports_optim_run_the_command_line_file():
    found = [f"{path.relative_to(ROOT)}:{line}" for folder in ("optim", "tests", "benchmarks")
             for path in sorted((ROOT / folder).rglob("*.py")) for line in _imports_of_optim_run(path)]
    assert not found, "imports optim.run as a module (call optim.cli.run_main): " + ", ".join(found)


def test_from_optim_import_run_is_the_pipelines_run_in_a_fresh_process():
    code = ("import optim.pipeline, optim.cli\nfrom optim import run\n"
            "assert run is optim.pipeline.run, run\nassert 'optim.run' not in __import__('sys').modules\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr


def test_tyrewear_run_is_the_command_line_of_python_m_optim_run():
    assert cli.COMMANDS["run"] is cli.run_main


# A fresh process that records each environment variable set (the os.putenv audit event) and whether numpy was
# loaded by then, then runs a command's entry point as its own (runpy: as `python -m` and the script start it).
_ENTRY = """\
import runpy, sys
seen = []
sys.addaudithook(lambda event, args: event == "os.putenv" and seen.append((args[0].decode(), args[1].decode(), "numpy" in sys.modules)))
sys.argv = [{name!r}, *{argv!r}]
try:
    {start}
except SystemExit:
    pass
print(seen, file=sys.stderr)
"""
_ENTRIES = {"python -m optim.run": ("optim.run", ["--help"], "runpy.run_module('optim.run', run_name='__main__')"),
            "tyrewear": ("tyrewear", ["run", "--help"], "sys.exit(__import__('optim.cli').cli.main())")}


def _without_blas_counts() -> dict:
    return {k: v for k, v in os.environ.items() if k not in cli.BLAS_THREADS}


@pytest.mark.parametrize("entry", list(_ENTRIES))
def test_the_commands_set_one_blas_thread_before_numpy_is_imported(entry):
    """Both command lines set each BLAS library's thread count to 1 before numpy is imported (where it takes
    effect), and keep a count the user set."""
    name, argv, start = _ENTRIES[entry]
    code = _ENTRY.format(name=name, argv=argv, start=start)
    env = _without_blas_counts()
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    seen = ast.literal_eval(proc.stderr.strip().splitlines()[-1])
    assert [(var, value, numpy) for var, value, numpy in seen if var in cli.BLAS_THREADS] == \
        [(var, "1", False) for var in cli.BLAS_THREADS], proc.stderr
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env={**env, "OPENBLAS_NUM_THREADS": "3"},
                          capture_output=True, text=True, timeout=120)
    seen = ast.literal_eval(proc.stderr.strip().splitlines()[-1])
    assert "OPENBLAS_NUM_THREADS" not in {var for var, _, _ in seen}, proc.stderr


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="counts threads in /proc (Linux)")
def test_one_blas_thread_means_numpy_and_scipy_start_no_thread():
    """What the setting is for: with it numpy's and scipy's OpenBLAS start no thread of their own (each would spin
    beside the run's other processes); without it, on a machine of two cores or more, they do."""
    code = ("import os, sys\nfrom optim.cli import single_threaded_blas\n"
            "if sys.argv[1] == 'set': single_threaded_blas()\n"
            "import numpy, scipy.linalg\nnumpy.ones((64, 64)) @ numpy.ones((64, 64))\n"
            "print(len(os.listdir('/proc/self/task')))\n")
    env = _without_blas_counts()
    threads = {how: int(subprocess.run([sys.executable, "-c", code, how], cwd=ROOT, env=env, capture_output=True,
                                       text=True, timeout=120, check=True).stdout)
               for how in ("set", "unset")}
    assert threads["set"] == 1
    if len(os.sched_getaffinity(0)) >= 2:
        assert threads["unset"] > 1  # the control: the count is what makes the difference
