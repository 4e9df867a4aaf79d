"""Worker processes that never outlive the run that started them."""
from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator


def die_with_parent() -> None:
    """Call in a child process: it ends when its parent dies, even by kill -9.

    Linux: the kernel sends SIGKILL (PR_SET_PDEATHSIG). Elsewhere a daemon thread
    polls the parent's pid, since a pool worker blocked on its task pipe holds that
    pipe's write end too and so never sees end-of-file.
    """
    # the pid multiprocessing recorded in the parent before it started this process: a child that
    # asked os.getppid() here would get 1 (init) if the parent was killed before this line ran, and
    # so would take init for its parent and outlive the run (a hung kill -9 test showed it)
    started_by = multiprocessing.parent_process()
    parent = started_by.pid if started_by is not None else os.getppid()
    if sys.platform.startswith("linux"):

        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
            if os.getppid() == parent:  # the parent may have died before prctl took effect
                return
        except OSError:
            pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.2)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


@contextlib.contextmanager
def spawn_without_main() -> Iterator[None]:
    """Spawned engine workers do not import the calling script again.

    ``multiprocessing``'s spawn start method re-imports the parent's ``__main__`` file in every
    child (as ``__mp_main__``) so that functions defined there can be unpickled. An engine worker
    needs nothing of it (its target and arguments live in ``optim``), and a script that calls
    ``optim.run(..., workers=2)`` at module level, without an ``if __name__ == "__main__":`` guard,
    would run the whole study again in every worker (which then finds the results folder locked).
    So while engine workers are started, the main module's file is hidden from the spawn
    preparation; it is restored before anything else runs.
    """
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    spec = getattr(main, "__spec__", None)
    if main is None or (path is None and spec is None):
        yield
        return
    with _MAIN_LOCK:
        had_file = hasattr(main, "__file__")
        try:
            if had_file:
                del main.__file__
            main.__spec__ = None
            yield
        finally:
            if had_file:
                main.__file__ = path
            main.__spec__ = spec


_MAIN_LOCK = threading.Lock()  # process state, not a cache: one process's __main__ is swapped by one thread at a time
