"""Bounds that hold: the memory estimate against the peak a run really reaches, workers capped at the
cores, byte caps on input files, a time limit on the Pareto search.

Truth for memory: ``resource.getrusage`` of child processes running the study (their peak resident
set), never the estimate's own arithmetic.
"""
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from models.presets import light_commercial_vehicle
from optim.cli import run_main
from optim.inputs import _limits as limits
from optim.pipeline import load_study
from optim.runtime._progress import is_progress
from tests.optim.sweep.test_resume import VEHICLE

ROOT = Path(__file__).resolve().parents[3]
GRID_STUDY = "study: grid_mem\n" + VEHICLE.format() + textwrap.dedent("""\
    maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
    design:
      variables:
        - {name: steer, axle: front2, bounds: [0.3, 1.0]}
        - {name: Lt, bounds: [1.1, 2.0]}
    objective: {measure: total}
    search: {trials: 2, sampler: random, multistart: 0, polish: 0, grid_points: N}
    """)
# runs the studies given as (study, out) pairs one after another, printing the process's peak after each: the
# high-water mark only grows, so with the smaller study first the second peak is the larger study's
PEAK = textwrap.dedent("""\
    import resource, sys
    from optim.cli import run_main
    for study, out in zip(sys.argv[1::2], sys.argv[2::2]):
        assert run_main([study, "--out", out, "--no-figures"]) == 0
        print("peak", max(own_peak(), resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024), flush=True)
    """)
# this process's own high-water mark: ru_maxrss of RUSAGE_SELF would keep the peak of the process that exec'd
# it (Linux carries it across execve), so a child of a large test process would report that one's peak
OWN_PEAK = textwrap.dedent("""\
    def own_peak():
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    """)
PEAK = OWN_PEAK + PEAK
WORKER = OWN_PEAK + textwrap.dedent("""\
    import sys
    import optuna  # noqa: F401 - what a search worker imports
    from optim.pipeline import load_study
    from optim.problem import build_problem
    from optim.search import _worker as worker  # noqa: F401
    problem = build_problem(load_study(sys.argv[1]))
    problem.outputs_function()
    print(own_peak())
    """)


def grid_study(folder: Path, n: int) -> Path:
    path = folder / f"grid{n}.yaml"
    path.write_text(GRID_STUDY.replace("grid_points: N", f"grid_points: {n}"))
    return path


def test_the_grid_estimate_is_within_2x_of_the_measured_peak(tmp_path):
    """Two grid sizes run one after the other in a child process: the growth of its peak between them against
    the estimate's. One process, not one per size: the start-up, the imports and the problem's build are paid
    once. What the first run leaves behind (its caches, and freed memory the allocator keeps) makes the growth
    come out larger than between two fresh processes (about 108 MB against 90 MB for an estimate of 125 MB),
    which is the safe side: an estimate too small fails sooner."""
    sizes = (100, 450)  # 10 000 and 202 500 points
    args = [str(a) for n in sizes for a in (grid_study(tmp_path, n), tmp_path / f"out{n}")]
    p = subprocess.run([sys.executable, "-c", PEAK, *args], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    peak = dict(zip(sizes, (int(line.split()[1]) for line in p.stdout.splitlines() if line.startswith("peak "))))
    assert len(peak) == 2, p.stdout
    est = {n: dict(limits.estimates(load_study(grid_study(tmp_path, n)).config))[("search", "grid_points")] for n in sizes}
    grown, estimated = peak[450] - peak[100], est[450] - est[100]
    assert 0.5 < estimated / grown < 2.0, (grown, estimated)


def test_workers_are_counted_by_the_estimate_and_measured_per_process(tmp_path):
    spec = load_study(grid_study(tmp_path, 50)).config
    search_one = dict(limits.estimates(spec, 1))[("search", "trials")]
    search_eight = dict(limits.estimates(spec, 8))[("search", "trials")]
    assert search_eight - search_one == 7 * limits.WORKER_BYTES
    # what a spawned search worker holds: a fresh process with the worker's imports and the study's functions
    p = subprocess.run([sys.executable, "-c", WORKER, str(grid_study(tmp_path, 10))], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    child = int(p.stdout.split()[-1])
    assert 0.5 < limits.WORKER_BYTES / child < 2.0, child


def core_only_study(folder: Path) -> Path:
    """The grid study without its search: the cap is decided on the options before any stage runs, and no search
    workers (two spawned interpreters) are started for it."""
    path = grid_study(folder, 5)
    path.write_text("".join(line for line in path.read_text().splitlines(keepends=True) if not line.startswith("search:")))
    assert "search" not in yaml.safe_load(path.read_text())
    return path


def test_workers_beyond_the_cores_are_capped_with_a_note(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "cores", lambda: 2)
    path = core_only_study(tmp_path)
    assert run_main([str(path), "--out", str(tmp_path / "o"), "--no-figures", "--workers", "256"]) == 0
    # progress goes to stderr too (plain lines off a terminal): set aside, the note is the one other line
    lines = [line for line in capsys.readouterr().err.splitlines() if not is_progress(line)]
    assert len(lines) == 1 and "note: --workers 256 capped at the 2 cores of this machine" in lines[0]
    run_json = (tmp_path / "o" / "run.json").read_text()
    assert '"workers": 2' in run_json


def test_a_study_may_ask_for_more_workers_than_cores(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "cores", lambda: 1)
    path = core_only_study(tmp_path)
    path.write_text(path.read_text() + "workers_beyond_cores: true\n")
    assert run_main([str(path), "--out", str(tmp_path / "o"), "--no-figures", "--workers", "2"]) == 0
    assert "capped" not in capsys.readouterr().err
    assert '"workers": 2' in (tmp_path / "o" / "run.json").read_text()  # the run kept the workers it was asked for


def test_the_cap_note_counts_one_core_in_the_singular(tmp_path, capsys, monkeypatch):
    from optim import RunOptions
    from optim.pipeline import _bounded_workers

    monkeypatch.setattr(limits, "cores", lambda: 1)
    options = _bounded_workers(load_study(grid_study(tmp_path, 5)), RunOptions(workers=3))
    assert options.workers == 1
    assert "note: --workers 3 capped at the 1 core of this machine" in capsys.readouterr().err


def test_the_memory_estimate_refuses_too_many_workers_naming_the_flag(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "available_bytes", lambda: 3 * limits.WORKER_BYTES)
    monkeypatch.setattr(limits, "cores", lambda: 64)
    path = grid_study(tmp_path, 5)
    assert run_main([str(path), "--out", str(tmp_path / "o"), "--no-figures", "--workers", "16"]) == 2
    err = capsys.readouterr().err
    assert "search.trials: would need about" in err and "with --workers 16" in err
    assert not (tmp_path / "o").exists()


def test_input_files_have_byte_caps(tmp_path, monkeypatch):
    from optim.routes import RouteError
    from optim.routes import _csv_file as csv_file
    from optim.routes import _osm as osm

    big = tmp_path / "big.csv"
    big.write_text("x,y\n" + "1,2\n" * 1000)
    monkeypatch.setattr(csv_file, "MAX_BYTES", 1000)
    with pytest.raises(RouteError, match="more than the limit of 1000"):
        csv_file.read_columns(big)
    monkeypatch.setattr(osm, "MAX_MAP_BYTES", 10)
    pbf = tmp_path / "m.osm.pbf"
    pbf.write_bytes(b"\x00\x00\x00\x0d" + b"\x0a\x09OSMHeader" + b"\x00" * 100)
    with pytest.raises(RouteError, match="more than the limit of 10"):
        osm.check_pbf(pbf, pbf.name)
    from optim.inputs import _tyre_files as tyre_files
    from optim.inputs._safe_yaml import MAX_BYTES as STUDY_BYTES

    assert tyre_files.MAX_BYTES <= 10_000_000 and STUDY_BYTES <= 10_000_000


def test_the_pareto_search_stops_at_its_time_limit(tmp_path):
    data = yaml.safe_load((ROOT / "studies" / "light_commercial_vehicle.yaml").read_text())
    data["pareto"] = {"handling": "understeer_gradient_change", "trials": 100_000, "timeout_s": 0.5}
    del data["compare"]  # the search's limit is what is tested, not the other manoeuvres' answers
    # nor the tyres: the van's linear numbers without its tyre files (no tyres stage, no friction fields of the
    # Magic Formula), a fifth of the run's CPU; the Pareto trials run to the limit all the same
    van = light_commercial_vehicle()
    data["vehicle"] = {"mass": van.mass, "yaw_inertia": van.yaw_inertia, "axles": [
        {"name": a.name, "x": a.x, "cornering_stiffness": a.cornering_stiffness, "load": a.load, "steer": a.steer,
         "tyres": a.tyres} for a in van.axles]}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_utime
    assert run_main([str(path), "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_utime - before < 120  # not 100 000 trials
    import json

    res = json.loads((tmp_path / "o" / "results.json").read_text())["pareto"]
    assert 0 < res["n_trials"] < 100_000
    assert res["stopped"] == {"timeout_s": 0.5, "done": res["n_trials"], "total": 100_000, "unit": "trials"}
    assert (f"**Stopped at its time limit** (`timeout_s: 0.5`): the search ran {res['n_trials']} of 100000 trials"
            in (tmp_path / "o" / "report.md").read_text())


def test_the_documented_caps_are_the_engines():
    from optim.inputs import _tyre_files as tyre_files
    from optim.inputs._safe_yaml import MAX_BYTES as STUDY_BYTES
    from optim.routes import _csv_file as csv_file
    from optim.routes import _osm as osm
    from optim.schema import ParetoSpec

    doc = (ROOT / "docs" / "results-folder.md").read_text()
    assert (f"study {STUDY_BYTES // 1_000_000} MB, tyre file {tyre_files.MAX_BYTES // 1_000_000} MB, route CSV "
            f"{csv_file.MAX_BYTES // 1_000_000} MB, map\n  extract {osm.MAX_MAP_BYTES // 1_000_000_000} GB") in doc
    assert f"`pareto.timeout_s`, default {ParetoSpec.model_fields['timeout_s'].default / 3600:g} h" in doc
