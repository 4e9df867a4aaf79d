"""kill -9 in the middle of a sweep, then ``--resume``: every (design, speed) row exactly once,
finished chunks kept as they were; a changed study refuses to resume."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from optim import run
from optim.cli import run_main
from optim.rundir import active_staging

ROOT = Path(__file__).resolve().parents[3]

# The heavy passenger vehicle's numbers without its tyre files: the tyres stage (both tyre models side by
# side) does not apply, so each run, and each ``python -m optim.run`` started here, is the sweep and the
# run folder, which is what these tests are about.
VEHICLE = """\
vehicle:
  mass: 26000.0
  yaw_inertia: 300000.0
  axles:
    - {{name: front1, x: 3.6325, cornering_stiffness: 366200.0, steer: 1.0, load: 63765.0, tyres: 2}}
    - {{name: front2, x: 1.7025, cornering_stiffness: 366200.0, steer: 0.6937, load: 63765.0, tyres: 2}}
    - {{name: rear1, x: -1.9675, cornering_stiffness: 386324.0, steer: 0.0, load: 63765.0, tyres: 4}}
    - {{name: rear2, x: -3.3675, cornering_stiffness: 386324.0, steer: 0.0, load: 63765.0, tyres: 4}}
"""
STUDY = """
study: sweep_resume
""" + VEHICLE + """\
maneuver: {{kind: fixed_path, radius: {radius}, speeds_kmh: [20, 60, 100]}}
design:
  variables:
    - {{name: steer, axle: front2, bounds: [0.3, 1.0]}}
    - {{name: Lt, bounds: [1.1, 2.0]}}
sweep: {{method: sobol, points: {points}, seed: 2, chunk_size: 8, backend: casadi}}
"""
POINTS = 400  # 50 chunks of 8 designs: long enough to be killed in the middle (after KILL_AT)
KILL_AT = 10  # chunks finished (in the ledger) when the kill is sent
STUCK = 600  # s: only a stuck run hits this; the kill test waits on state, however loaded the machine


def cli(*args):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return [sys.executable, "-m", "optim.run", *map(str, args)], env


def running(marker: str) -> list[int]:
    """Processes whose command line mentions ``marker`` (Linux /proc)."""
    pids = []
    if not Path("/proc").is_dir():
        return pids
    for d in Path("/proc").iterdir():
        try:
            if d.name.isdigit() and marker in (d / "cmdline").read_bytes().decode(errors="ignore"):
                pids.append(int(d.name))
        except OSError:
            pass
    return pids


def recorded(sweep: Path) -> set[str]:
    """Chunk files whose sha256 the sweep's ledger (``sweep/chunks.sha256``) records; a torn last line is none."""
    ledger = sweep / "chunks.sha256"
    lines = ledger.read_text(encoding="ascii", errors="replace").splitlines() if ledger.is_file() else []
    return {Path(parts[1]).name for parts in map(str.split, lines) if len(parts) == 2 and len(parts[0]) == 64}


def test_kill_9_then_resume_loses_and_repeats_no_row(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(STUDY.format(points=POINTS, radius=200.0))
    out = tmp_path / "out"
    cmd, env = cli(study, "--out", out, "--workers", "2", "--no-figures")  # a process pool: its workers must not outlive it
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + STUCK  # waits on state; the deadline only ends a stuck run
        while len(recorded((active_staging(out) or out) / "sweep")) < KILL_AT:  # in the run's staging folder
            if time.monotonic() > deadline or proc.poll() is not None:
                pytest.fail(f"the sweep did not reach {KILL_AT} chunks while running")
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    deadline = time.monotonic() + STUCK
    while time.monotonic() < deadline and running(str(out)):  # /proc: Linux; elsewhere running() finds none
        time.sleep(0.1)
    assert not running(str(out)), "pool workers outlived the killed sweep"
    chunks = active_staging(out) / "sweep" / "chunks"
    # finished chunks: those the ledger records (a kill between a chunk's rename and its ledger line
    # loses that one chunk, by design: the resumed sweep computes it again)
    before = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in chunks.glob("part-*.parquet")
              if p.name in recorded(chunks.parent)}
    assert KILL_AT <= len(before) < POINTS // 8, "the kill must land in the middle of the sweep"
    assert not (out / "results.json").exists()

    # the resume in-process (the CLI's main): what is tested is the killed run's folder, not a second process
    assert run_main([str(study), "--out", str(out), "--workers", "0", "--no-figures", "--resume"]) == 0
    chunks = out / "sweep" / "chunks"  # published by renames: the same files
    summary = json.loads((out / "results.json").read_text())["sweep"]
    assert summary["chunks_resumed"] >= len(before)
    assert summary["chunks_resumed"] + summary["chunks_computed"] == POINTS // 8
    for name, stamp in before.items():  # kept, not rewritten
        p = chunks / name
        assert (p.stat().st_ino, p.stat().st_mtime_ns) == stamp
    table = pq.ParquetDataset(sorted(str(p) for p in chunks.glob("part-*.parquet"))).read(
        columns=["design_index", "speed"])
    keys = np.column_stack([table["design_index"].to_numpy(), table["speed"].to_numpy()])
    assert len(keys) == POINTS * 3
    assert len(np.unique(keys, axis=0)) == POINTS * 3  # no duplicates ...
    assert set(np.unique(keys[:, 0])) == set(range(POINTS))  # ... and no design missing
    assert not list(chunks.glob(".*.tmp"))


@pytest.mark.parametrize("change", [{"points": 72}, {"radius": 300.0}])  # the sweep block; the maneuver
def test_resume_refuses_chunks_of_another_sweep(tmp_path, capsys, change):
    study = tmp_path / "s.yaml"
    study.write_text(STUDY.format(points=64, radius=200.0))
    out = tmp_path / "out"
    run(study, out, {"workers": 0, "figures": False, "progress": False})
    study.write_text(STUDY.format(**{"points": 64, "radius": 200.0, **change}))
    assert run_main([str(study), "--out", str(out), "--workers", "0", "--resume"]) == 2  # the CLI's answer, in-process
    err = capsys.readouterr().err
    assert "different study" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
