"""Runs against each other and against kill -9 / SIGTERM: one wins, nothing mixes, results.json never lies.

Every wait is on the file system's state (a staging folder, a number of chunks), never on time; the
deadline only ends a run that is stuck.

The run that is stopped, killed or signalled is a process of its own, forked from the test with the
engine already imported: what is tested is a writer that dies (kill -9) or ends on SIGTERM at any
moment, not an interpreter's start-up, which a fork spares. It runs ``optim.cli.run_main`` with the
arguments of ``python -m optim.run`` and exits with its code.
"""
import json
import multiprocessing
import os
import random
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from optim import StudyError, run, rundir
from optim.cli import run_main
from optim.sweep._sampling import samples
from tests.optim.sweep.test_resume import VEHICLE, recorded  # a vehicle without tyre files

ROOT = Path(__file__).resolve().parents[2]
STUCK = 600  # s
STUDY = """\
study: sweep_race
""" + VEHICLE + """\
maneuver: {{kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}}
design:
  variables:
    - {{name: steer, axle: front2, bounds: [0.3, 1.0]}}
    - {{name: Lt, bounds: [1.1, 2.0]}}
sweep: {{method: sobol, points: {points}, seed: {seed}, chunk_size: 8, backend: casadi}}
"""
BOUNDS = [(0.3, 1.0), (1.1, 2.0)]


def study(tmp_path, seed, points=800, name="s"):
    p = tmp_path / f"{name}{seed}.yaml"
    p.write_text(STUDY.format(points=points, seed=seed))
    return p


def _child(args, err, env, setup):  # the forked run: stdout discarded, stderr to a file the test reads (its fd and sys.stderr)
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - the process's streams until it exits
    sys.stderr = open(err, "w", buffering=1)  # noqa: SIM115
    os.dup2(sys.stdout.fileno(), 1)
    os.dup2(sys.stderr.fileno(), 2)
    os.environ.update(env or {})
    if setup is not None:
        setup()
    sys.exit(run_main(args))


class Writer:
    """``optim.cli.run_main(args)`` in a forked process, used as ``subprocess.Popen``: ``env`` is added to its
    environment and ``setup`` runs in it first (as ``preexec_fn``); its stderr is kept in the file ``err``."""

    def __init__(self, args, err, env=None, setup=None):
        self.err = Path(err)
        self.proc = multiprocessing.get_context("fork").Process(target=_child, args=(list(map(str, args)), str(err), env, setup))
        self.proc.start()
        self.pid = self.proc.pid

    def poll(self):
        return self.proc.exitcode

    def send_signal(self, sig):
        os.kill(self.pid, sig)

    def kill(self):
        self.send_signal(signal.SIGKILL)

    def wait(self, timeout=None):
        self.proc.join(timeout)
        return self.proc.exitcode

    def stderr(self) -> str:
        return self.err.read_text() if self.err.exists() else ""


def popen(path, out):
    return Writer([path, "--out", out, "--workers", 0, "--no-figures"], Path(out).parent / f"stderr-{time.monotonic_ns()}.txt")


def staged_chunks(out) -> int:
    st = rundir.active_staging(out)
    return len(list(st.glob("sweep/chunks/part-*.parquet"))) if st else 0


def wait_for(cond, proc=None):
    deadline = time.monotonic() + STUCK
    while not cond():
        if proc is not None and proc.poll() is not None:
            return False
        if time.monotonic() > deadline:
            pytest.fail("stuck")
        time.sleep(0.005)
    return True


def designs(out) -> np.ndarray:
    t = pq.ParquetDataset(sorted(str(p) for p in (out / "sweep" / "chunks").glob("part-*.parquet"))).read()
    idx = t["design_index"].to_numpy()
    first = np.unique(idx, return_index=True)[1]
    return np.column_stack([t["steer[front2]"].to_numpy()[first], t["Lt"].to_numpy()[first]])


def test_two_runs_into_one_folder_one_wins_nothing_mixed(tmp_path, capsys):
    out = tmp_path / "out"
    a = popen(study(tmp_path, 2, points=240), out)
    try:
        assert wait_for(lambda: staged_chunks(out) >= 2, a), a.stderr()  # A holds the lock and is writing
        a.send_signal(signal.SIGSTOP)  # A stays in the middle of its run however long B takes to start
        b = run_main([str(study(tmp_path, 3, points=240)), "--out", str(out), "--workers", "0", "--no-figures"])  # in-process
        a.send_signal(signal.SIGCONT)
        assert b == 2
        assert capsys.readouterr().err.strip() == (f"error: --out {out}: another run (pid {a.pid}) is writing into this folder; "
                                                   "wait for it to finish or choose another --out")
        assert a.wait(timeout=STUCK) == 0, a.stderr()
    finally:
        if a.poll() is None:
            a.kill()
    assert rundir.state(out)[0] == "complete"
    got = designs(out)
    assert len(got) == 240
    np.testing.assert_allclose(got, samples("sobol", BOUNDS, 240, None, 2), rtol=0, atol=1e-12)  # all A's (seed 2) ...
    assert not np.allclose(got, samples("sobol", BOUNDS, 240, None, 3))  # ... none of B's


def test_killed_at_random_moments_then_rerun_fresh_never_leaves_a_lying_results_json(tmp_path):
    out = tmp_path / "out"
    run(study(tmp_path, 1, points=80), out, {"workers": 0, "figures": False, "progress": False})  # a complete run to start from
    rng = random.Random(11)
    for round_, what in enumerate(["locked", "chunks", "staged results", "published"]):  # every phase, once
        seed = 10 + round_
        path = study(tmp_path, seed, points=80)
        old_id = json.loads((out / "run.json").read_text())["run_id"]
        k = rng.randint(1, 8)  # of 10 chunks
        cond = {
            "locked": lambda: rundir.active_staging(out) is not None,
            "chunks": lambda: staged_chunks(out) >= k,
            "staged results": lambda: any(out.glob(".staging-*/results.json")),
            "published": lambda: (rundir.read_manifest(out / "run.json") or {}).get("run_id") != old_id,
        }[what]
        proc = popen(path, out)
        try:
            wait_for(cond, proc)
        finally:
            if proc.poll() is None:
                proc.send_signal(signal.SIGKILL)
            proc.wait()
        verdict, reasons = rundir.state(out)
        if (out / "results.json").exists():  # a results.json only ever beside the complete run that wrote it
            assert verdict == "complete", (what, reasons)
            m = json.loads((out / "run.json").read_text())
            res = json.loads((out / "results.json").read_text())
            assert res["sweep"]["n_designs"] == 80 and m["artefacts"]["results.json"]["sha256"]
        else:
            assert verdict == "incomplete", (what, reasons)
        run(path, out, {"workers": 0, "figures": False, "progress": False})  # fresh: a complete new run
        assert rundir.state(out)[0] == "complete" and rundir.active_staging(out) is None
        np.testing.assert_allclose(designs(out), samples("sobol", BOUNDS, 80, None, seed), rtol=0, atol=1e-12)


def test_sigterm_is_exit_143_with_a_message_and_resumable(tmp_path):
    out = tmp_path / "out"
    path = study(tmp_path, 4, points=160)
    proc = popen(path, out)
    try:
        assert wait_for(lambda: staged_chunks(out) >= 3, proc), proc.stderr()
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(timeout=STUCK)
        err = proc.stderr()
        assert rc == 143, err
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "terminated (SIGTERM): nothing published" in err and "--resume" in err and "Traceback" not in err
    staging = rundir.active_staging(out)
    assert json.loads((staging / "run.json").read_text())["status"] == "interrupted"
    kept = len(recorded(staging / "sweep"))  # finished chunks (a chunk renamed but not yet in the ledger is not)
    assert not (out / "results.json").exists()
    assert run_main([str(path), "--out", str(out), "--workers", "0", "--no-figures", "--resume"]) == 0  # resumed in-process
    summary = json.loads((out / "results.json").read_text())["sweep"]
    assert summary["chunks_resumed"] >= min(kept, 3) and summary["chunks_resumed"] + summary["chunks_computed"] == 20
    assert rundir.state(out)[0] == "complete"


def test_symlinked_sweep_folder_in_a_foreign_folder_is_refused_and_nothing_outside_changes(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    outside = tmp_path / "elsewhere"
    (outside / "chunks").mkdir(parents=True)
    for name in ("part-00000.parquet", "user-notes.txt"):
        (outside / "chunks" / name).write_text("keep me")
    (out / "sweep").symlink_to(outside, target_is_directory=True)
    with pytest.raises(StudyError, match="holds no run manifest"):
        run(study(tmp_path, 5, points=40), out, {"workers": 0, "figures": False, "progress": False})
    assert sorted(p.name for p in (outside / "chunks").iterdir()) == ["part-00000.parquet", "user-notes.txt"]
    assert all(p.read_text() == "keep me" for p in (outside / "chunks").iterdir())
    assert sorted(p.name for p in out.iterdir()) == ["sweep"] and (out / "sweep").is_symlink()
