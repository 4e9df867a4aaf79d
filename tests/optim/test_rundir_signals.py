"""``optim.rundir.install_signal_handlers``: SIGTERM and SIGINT raise, a file-size limit gives EFBIG on write."""
from __future__ import annotations

import errno
import resource
import signal
import subprocess
import sys

import pytest

CHILD = """
import os, resource, signal
from optim import rundir
signal.signal(signal.SIGXFSZ, signal.SIG_DFL)  # as a host that embeds the engine may leave it (Python ignores it)
rundir.install_signal_handlers()
assert signal.getsignal(signal.SIGXFSZ) == signal.SIG_IGN
resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
try:
    with open(os.environ["TARGET"], "wb") as fh:
        fh.write(b"x" * 5000)
        fh.flush()
except OSError as exc:
    print(exc.errno)
"""


@pytest.mark.skipif(not hasattr(signal, "SIGXFSZ") or not hasattr(resource, "RLIMIT_FSIZE"), reason="no file-size limit here")
def test_a_file_size_limit_gives_efbig_instead_of_killing_the_run(tmp_path):
    proc = subprocess.run([sys.executable, "-c", CHILD], env={"TARGET": str(tmp_path / "big"), "PATH": ""},
                          capture_output=True, text=True, timeout=120, cwd=str(tmp_path.parent))
    assert proc.returncode == 0, proc.stderr  # not killed by SIGXFSZ (-25)
    assert proc.stdout.strip() == str(errno.EFBIG)


FORKED = """
import multiprocessing as mp, os, signal, time
from optim import rundir
rundir.install_signal_handlers()
ctx = mp.get_context("fork")
codes = []
for _ in range(20):
    p = ctx.Process(target=time.sleep, args=(30,), daemon=True)
    p.start()
    p.terminate()  # at once: the child may not have reached its at-fork hook yet
    p.join(10)  # a generous bound on a loaded machine: a child that ends does so at once, one that lives on never
    codes.append(p.exitcode)
    if p.exitcode is None:
        p.kill()
        p.join()
print(codes)
print(signal.SIGTERM in signal.pthread_sigmask(signal.SIG_BLOCK, []))  # the parent's mask as before the forks
try:
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(5)
except rundir.Terminated:
    print("parent raised Terminated")
"""


@pytest.mark.skipif("fork" not in __import__("multiprocessing").get_all_start_methods(), reason="no fork here")
def test_a_forked_child_terminated_at_once_ends_and_the_parent_keeps_its_handler():
    """The run's process forks its workers (figures, search trials, report.html) with its own SIGTERM handler
    installed. A SIGTERM that reached a child before the child reset that handler ran it there, its exception
    was lost, and the child lived on while the parent waited in join(): 19 of 20 children terminated just after
    start, before SIGTERM was held blocked across the fork."""
    proc = subprocess.run([sys.executable, "-c", FORKED], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("\n")[:3] == [str([-signal.SIGTERM] * 20), "False", "parent raised Terminated"]
