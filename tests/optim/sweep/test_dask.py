"""The same chunks on a Dask LocalCluster, on a scheduler and workers started as docs/sweep.md says,
and on the local process pool give exactly the rows of an in-process run."""
import json
import os
import shlex
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml

from optim.cli import run_main
from optim.pipeline import load_study
from optim.schema import SweepSpec
from optim.sweep._runner import run_sweep
from tests.optim.sweep.test_resume import VEHICLE

STUDY = """
study: sweep_dask
vehicle: {preset: heavy_passenger_vehicle}
maneuver: {kind: fixed_path, radius: 200.0, speeds_kmh: [20, 60, 100]}
design:
  variables:
    - {name: steer, axle: front2, bounds: [0.3, 1.0]}
    - {name: Ld, bounds: [1.5, 2.5]}
    - {name: Lt, bounds: [1.1, 2.0]}
"""
ROOT = Path(__file__).resolve().parents[3]
# 6 chunks of 50 designs on 2 radii: more chunks than pool workers, which may finish out of order; the rows
# are cheap, what costs here is starting executors
SPEC = SweepSpec(method="lhs", points=300, seed=7, chunk_size=50, radii=[80.0, 120.0])


def table(store) -> pa.Table:
    return store.read().sort_by([("design_index", "ascending"), ("radius", "ascending"), ("speed", "ascending")])


def test_dask_and_process_pool_equal_in_process(tmp_path):
    distributed = pytest.importorskip("distributed")
    path = tmp_path / "s.yaml"
    path.write_text(STUDY)
    study = load_study(path)
    _, local, _, _ = run_sweep(study, SPEC, tmp_path / "local", "fp", workers=0, progress=False)
    pooled, pool, _, _ = run_sweep(study, SPEC, tmp_path / "pool", "fp", workers=2, progress=False)
    assert pooled["executor"] == "process pool (2 workers)"
    # the cluster's worker in this process (one thread: a process's sweep kernels serve one chunk at a time):
    # the client's path (scatter, submit, as_completed, the workers' check) is what is tested here; worker
    # processes that import the installed package, over TCP, are the documented recipe's test below
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        summary, dask, _, _ = run_sweep(study, SPEC, tmp_path / "dask", "fp", scheduler=cluster.scheduler_address,
                                        progress=False)
    assert summary["executor"] == "dask" and summary["n_chunks"] == 6
    ref = table(local)
    assert ref.num_rows == 300 * 2 * 3
    assert table(pool).equals(ref)
    assert table(dask).equals(ref)


def _recipe() -> list[str]:
    """The shell commands of docs/sweep.md's "On a Dask cluster", as a user would type them."""
    text = (ROOT / "docs" / "sweep.md").read_text(encoding="utf-8")
    block = text[text.index("## On a Dask cluster"):]
    block = block[block.index("```sh\n") + 6: block.index("```", block.index("```sh\n") + 6)]
    return [line for line in block.splitlines() if line and not line.startswith("#")]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_documented_dask_recipe_runs_a_sweep_on_a_scheduler_and_workers(tmp_path):
    pytest.importorskip("distributed")
    install, scheduler, worker, run = _recipe()
    assert install.startswith("pip install") and "'.[dask]'" in install  # the workers need the package
    assert scheduler.startswith("dask scheduler") and worker.startswith("dask worker") and "--scheduler" in run
    dask = Path(sys.executable).with_name("dask")
    if not dask.is_file():
        pytest.skip("the dask command is not installed beside this Python")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    study = tmp_path / "sweep.yaml"
    spec = yaml.safe_load((ROOT / "studies" / "heavy_passenger_vehicle_sweep.yaml").read_text())
    # 4 chunks, so the worker sends results back one after another; the processes' start-up, not the rows,
    # is what costs here
    spec["sweep"].update(points=400, chunk_size=100)
    spec.pop("sensitivity", None)
    # the preset's linear numbers without its tyre files: no tyres stage in the run's own process (cvxpy's import
    # and the Magic Formula solves, most of its CPU); the sweep's chunks on the worker are what is tested
    spec["vehicle"] = yaml.safe_load(VEHICLE.format())["vehicle"]
    study.write_text(yaml.safe_dump(spec))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = []
    try:
        argv = shlex.split(scheduler.replace("--port 8786", f"--port {port}")) + ["--dashboard-address", ":0"]
        procs.append(subprocess.Popen([str(dask), *argv[1:]], cwd=tmp_path, env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        # one worker process (the documented line asks one per core): each further one would repeat the same
        # start-up and import of the package; and without its nanny, the process that would supervise it (and
        # restart it if it died, which no test here makes it do), so the worker is the command's own process
        assert "--nworkers 2" in worker
        argv = shlex.split(worker.replace("tcp://A:8786", address).replace("--nworkers 2", "--nworkers 1")) + [
            "--no-dashboard", "--no-nanny"]
        procs.append(subprocess.Popen([str(dask), *argv[1:]], cwd=tmp_path, env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        cmd = shlex.split(run.replace("tcp://A:8786", address).replace("studies/heavy_passenger_vehicle_sweep.yaml", str(study)))
        assert cmd[:3] == ["python", "-m", "optim.run"]
        # the command's entry point (python -m optim.run is run_main and nothing else) in this process:
        # the processes under test are the scheduler and the worker
        assert run_main([*cmd[3:], "--out", str(tmp_path / "dask"), "--no-figures"]) == 0
    finally:
        for p in reversed(procs):  # the worker first: it says goodbye to a scheduler that is still there
            os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:  # a worker stuck in its goodbye: no process outlives the test
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
    # the reference: the same study's sweep, in-process (the rows only: the run's other stages are not compared)
    local = load_study(study)
    run_sweep(local, local.block("sweep"), tmp_path / "local" / "sweep", "fp", workers=0, progress=False)
    res = json.loads((tmp_path / "dask" / "results.json").read_text())
    assert res["sweep"]["executor"] == "dask"

    def rows(folder):
        t = pq.ParquetDataset(tmp_path / folder / "sweep" / "chunks").read()
        return t.sort_by([("design_index", "ascending"), ("speed", "ascending")])

    assert rows("dask").equals(rows("local")) and rows("local").num_rows == 400 * 5


class _Client:
    def __init__(self, joined=True, has=None):
        self.joined, self.has = joined, has or {}

    def wait_for_workers(self, n, timeout):
        if not self.joined:
            raise TimeoutError

    def run(self, fn, arg):
        assert fn is eval and eval(arg) is True  # noqa: S307 - the probe is a constant of the engine
        return self.has


def test_a_worker_without_the_engine_or_no_worker_is_one_line():
    from optim.sweep import _runner as runner

    with pytest.raises(ValueError, match=r"^Dask worker\(s\) tcp://b:1 cannot import optim: install the package on every worker"):
        runner._check_workers(_Client(has={"tcp://a:1": True, "tcp://b:1": False}), "tcp://s:8786")
    with pytest.raises(ValueError, match=r"no Dask worker joined the scheduler at tcp://s:8786 .*dask worker tcp://s:8786"):
        runner._check_workers(_Client(joined=False), "tcp://s:8786")
    runner._check_workers(_Client(has={"tcp://a:1": True}), "tcp://s:8786")
