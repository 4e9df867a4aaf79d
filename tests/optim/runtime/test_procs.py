"""optim.runtime._procs.die_with_parent: a worker never outlives the run that started it, even when the run
is killed (kill -9) before the worker has got as far as asking for its parent's death signal."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# The run: start a worker, report its pid, then wait to be killed. The worker waits until the
# test says go (after the run is dead), and only then calls die_with_parent, as a pool worker's
# initializer does when its run was killed while it was being forked.
RUN = textwrap.dedent("""
    import multiprocessing as mp, os, sys, time
    from optim.runtime._procs import die_with_parent

    def worker(go):
        deadline = time.monotonic() + 60
        while not os.path.exists(go) and time.monotonic() < deadline:
            time.sleep(0.01)
        die_with_parent()
        time.sleep(60)  # an orphan would sit here, holding the run's stdout open

    if __name__ == "__main__":
        child = mp.get_context(sys.argv[2]).Process(target=worker, args=(sys.argv[1],))
        child.start()
        print(child.pid, flush=True)
        time.sleep(60)
""")


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[-1][0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_worker_whose_run_died_before_it_asked_ends(tmp_path, method):
    script, go = tmp_path / "run.py", tmp_path / "go"
    script.write_text(RUN)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(p) for p in sys.path if p]))
    run = subprocess.Popen([sys.executable, str(script), str(go), method], stdout=subprocess.PIPE, text=True,
                           env=env, cwd=tmp_path)
    worker = int(run.stdout.readline())
    run.send_signal(signal.SIGKILL)
    run.wait()  # the run is dead before the worker asks: its parent is now init (or a subreaper)
    go.touch()
    deadline = time.monotonic() + 30  # a safety bound only: the wait is on the worker's state
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.02)
    ended = not _alive(worker)
    if not ended:
        os.kill(worker, signal.SIGKILL)
    run.stdout.close()
    assert ended, "the worker outlived its killed run"
