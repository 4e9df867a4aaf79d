"""A script that calls ``optim.run(..., workers=2)`` at module level, without an
``if __name__ == "__main__":`` guard, runs once: the engine's worker processes (the optuna trials,
forked from the run where the platform forks, and the IPOPT multistart, spawned) do not import the
calling script again.

Reference: the script's own output (it prints a line each time its module body runs) and the
trial counts its run wrote.
"""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import yaml

# the heavy vehicle's numbers without tyre files: no tyres stage, whose cvxpy import and Magic Formula solves
# would take the script half its CPU; the workers are what is tested
from tests.optim.sweep.test_resume import VEHICLE

SCRIPT = textwrap.dedent("""
    from optim import run

    import os

    print("module body ran in", os.getpid(), flush=True)
    spec = {
        "study": "unguarded",
        "vehicle": VEHICLE,
        "maneuver": {"kind": "fixed_path", "radius": 150.0, "speeds_kmh": [30, 90]},  # small: the workers are tested
        "design": {"variables": [{"name": "steer", "axle": "front2", "bounds": [0.3, 1.0]}]},
        "objective": {"measure": "max_axle"},
        "search": {"trials": 6, "multistart": 2, "polish": 1},
    }
    done = run(spec, out="runs/unguarded", seed=1, workers=2, figures=False)  # figures fork, they spawn nothing
    print("optimum", done.optimum.design, flush=True)
""").replace("VEHICLE", repr(yaml.safe_load(VEHICLE.format())["vehicle"]))


def test_an_unguarded_script_with_two_workers_runs_once(tmp_path):
    (tmp_path / "script.py").write_text(SCRIPT)
    proc = subprocess.run([sys.executable, "script.py"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.count("module body ran") == 1  # the workers did not run the script again
    assert proc.stdout.count("optimum") == 1
    res = json.loads((tmp_path / "runs" / "unguarded" / "results.json").read_text())
    search = res["search"]
    assert search["settings"]["workers"] == 2 and search["trial_counts"]["complete"] == 6
    script_pid = int(proc.stdout.split("module body ran in")[1].split()[0])
    pids = {int(t["worker"].split(":")[1]) for t in search["trials"]}
    assert pids and script_pid not in pids  # worker processes did the trials
    assert len(search["multistart"]) == 2


def test_the_main_module_is_restored_after_the_workers_start():
    from optim.runtime._procs import spawn_without_main

    main = sys.modules["__main__"]
    before = (getattr(main, "__file__", None), getattr(main, "__spec__", None))
    with spawn_without_main():
        assert getattr(main, "__file__", None) is None and main.__spec__ is None
    assert (getattr(main, "__file__", None), getattr(main, "__spec__", None)) == before
    assert Path(__file__).is_file()
