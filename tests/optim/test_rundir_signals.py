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
