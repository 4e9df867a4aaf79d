"""Rendering of the run's figures: lazily, and in a separate process while the run computes on.

A plot function decorated with ``@figure`` is called by the stages as before. With no
``Renderer`` active it draws at once and returns the PNG bytes (tests, scripts). Inside
``with Renderer():`` (``optim.run``) the call returns at once with a handle: the drawing is
sent to one forked worker process (matplotlib is imported there, never in the run's own
process), which draws while the stages go on computing, at a lower scheduling priority
(``NICENESS``); ``png(handle)`` waits for its bytes.
``Renderer(enabled=False)`` (``--no-figures``) draws nothing: the handle is ``SKIPPED``. A figure
asked again with the same data is drawn once, so a caller may ask early, on data that may yet
change, and again at the end.

``plt`` is ``matplotlib.pyplot`` (Agg backend) imported on first use, so modules that plot can
import it at the top without paying for matplotlib until a figure is drawn. Its ``subplots`` makes
figures at the PNG's resolution (``DPI``).
"""
from __future__ import annotations

import functools
import gc
import importlib
import multiprocessing as mp
import os
import pickle
import sys
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Literal, TypeAlias, cast

from optim.reporting._colours import COLOURS  # noqa: F401 - re-exported: the figures' colours (optim.reporting._plots)
from optim.runtime._procs import die_with_parent

SKIPPED = None  # what a figure call returns under Renderer(enabled=False)
Drawn: TypeAlias = "bytes | _Handle | _Inline | None"  # what a figure call returns: the PNG, one being drawn, or nothing

_ACTIVE: list = []  # process state, not a cache: the renderers active in this process (innermost last)
DPI = 110  # dots per inch of every PNG; figures are made at it (plt.subplots) as well as saved at it
# how much lower the figure worker's scheduling priority is than the run's (os.nice): the run's process and the
# search's trials are its critical path, the figures are not (drawn while it computes, most done before they are
# asked for); where three processes want two cores, the figures yield (the main study: 0.12 s less wall time)
NICENESS = 10


class _LazyPyplot:
    """``matplotlib.pyplot`` with the Agg backend, imported on the first attribute access."""

    def __getattr__(self, name: str):  # noqa: ANN204  # pyplot's functions, whatever they are
        if name.startswith("_"):  # inspect, copy, pickle and pytest ask for these: no reason to import matplotlib
            raise AttributeError(name)  # (0.65 s of CPU: inspect.unwrap(plt) did, asking for __wrapped__)
        import matplotlib  # start-up time: matplotlib loads only when used (python -X importtime)

        matplotlib.use("Agg")
        import matplotlib.pyplot as pyplot  # start-up time: matplotlib loads only when used (python -X importtime)

        if name == "subplots":
            # made at the saved resolution: the layout and the draw then share one renderer and its cache of
            # text extents (made at 100 dpi, savefig measures every text again at 110), and the layout is
            # computed from the very text extents that are drawn
            return functools.partial(pyplot.subplots, dpi=DPI)
        return getattr(pyplot, name)


plt = _LazyPyplot()


def _function(module: str, qualname: str) -> Callable[..., bytes]:
    obj: object = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return cast("Callable[..., bytes]", getattr(obj, "__wrapped__", obj))  # a plot function of the engine



def _draw(module: str, qualname: str, args: tuple, kwargs: dict) -> bytes:
    return _function(module, qualname)(*args, **kwargs)


def figure(fn: Callable) -> Callable:
    """Decorator of a plot function returning PNG bytes: drawn now, elsewhere, or not at all."""
    @functools.wraps(fn)
    def call(*args: object, **kwargs: object) -> Drawn:
        if not _ACTIVE:
            return fn(*args, **kwargs)
        return _ACTIVE[-1].submit(fn.__module__, fn.__qualname__, args, kwargs)
    return call


def _warm() -> None:
    """Worker initializer: die with the run, and import matplotlib while the run's process computes."""
    die_with_parent()
    os.nice(NICENESS)  # a forked worker, so POSIX; raising one's own niceness needs no privilege
    # the objects inherited from the run's process (its modules, the study) are never garbage here: out of the
    # collector's sight, matplotlib's many collections no longer walk them (half of this process's GC time)
    # nor touch their memory, which the fork shares with the run until written
    gc.freeze()
    import matplotlib  # start-up time: matplotlib loads only when used (python -X importtime)
    import matplotlib.artist

    matplotlib.use("Agg")
    # matplotlib writes every Artist subclass's property table into its set() docstring as the class is
    # made (artist.kwdoc: each setter's docstring parsed), 0.1-0.2 s of its import's CPU; this process
    # reads no docstring, and the set() signatures and the drawing do not depend on it
    matplotlib.artist.kwdoc = _no_kwdoc
    # likewise each subclass's set() signature, built from its setters as the class is made (0.08 s); set() itself,
    # which takes **kwargs, is unchanged
    if hasattr(matplotlib.artist.Artist, "_update_set_signature_and_docstring"):
        setattr(matplotlib.artist.Artist, "_update_set_signature_and_docstring", classmethod(_no_kwdoc))  # noqa: B010 - private, not in the stubs
    import matplotlib.pyplot  # noqa: F401  # start-up time: matplotlib loads only in this process

    _first_text()
    # matplotlib's modules are as permanent as the inherited objects: frozen too, so that the collections during the
    # figures walk only the figures' objects (a full one walked all of matplotlib's: 0.035 s)
    gc.freeze()


def _first_text() -> None:
    """Measure a text and a mathtext once (a log axis's tick labels are mathtext): the font is then loaded and
    mathtext's grammar built while the run's process still imports, not in the first figure asked for."""
    from matplotlib.backends.backend_agg import RendererAgg  # start-up time: matplotlib loads only in this process
    from matplotlib.font_manager import FontProperties  # start-up time: as above

    renderer = RendererAgg(1, 1, DPI)
    for text, math in (("0", False), (r"$\mathdefault{10^{1}}$", True)):
        renderer.get_text_width_height_descent(text, FontProperties(), ismath=math)


def _no_kwdoc(artist: object) -> str:  # also the classmethod that would set a class's set() signature
    return ""


class _Inline:
    """A figure drawn in this process (the worker process broke, or there is no fork)."""

    def __init__(self, job: tuple) -> None:
        self.job = job

    def result(self) -> bytes:
        return _draw(*self.job)


class Renderer:
    """Context manager: figure calls inside it go to one worker process (or are skipped)."""

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.pool: ProcessPoolExecutor | None = None
        self.jobs: dict = {}  # pickled job -> handle: the same figure asked again is drawn once

    def __enter__(self) -> Renderer:
        if self.enabled and "fork" in mp.get_all_start_methods() and sys.platform != "darwin":
            # fork: the worker starts with this process's modules already loaded (those it lacks, such as a stage's
            # plot module, it imports when a figure asks for them)
            self.pool = ProcessPoolExecutor(1, mp_context=mp.get_context("fork"), initializer=_warm)
            self.pool.submit(int)  # start it now, so it imports matplotlib while the run computes
        _ACTIVE.append(self)
        return self

    def submit(self, module: str, qualname: str, args: tuple, kwargs: dict[str, object]) -> Drawn:
        if not self.enabled:
            return SKIPPED
        job = (module, qualname, args, kwargs)
        if self.pool is None:
            return _Inline(job)
        key = pickle.dumps(job)
        if key not in self.jobs:
            try:
                self.jobs[key] = _Handle(self.pool.submit(_draw, *job), job)
            except (BrokenProcessPool, RuntimeError):
                return _Inline(job)
        return self.jobs[key]

    def __exit__(self, *exc: object) -> Literal[False]:
        _ACTIVE.remove(self)
        if self.pool is not None:
            failed = exc[0] is not None
            if failed:
                # the run failed: no figure is wanted, and its worker may still be importing matplotlib (1-2 s of
                # CPU, the process reaped whenever it ends): ended now, so a failed run leaves no process behind
                # SIGKILL: the worker holds nothing to clean up (a SIGTERM would end it too: optim.rundir holds it
                # blocked across the fork until the child's handler is the default)
                workers = list(self.pool._processes.values())
                for proc in workers:
                    proc.kill()
                for proc in workers:
                    proc.join()
            # waited for in both cases: after the kill, the pool's manager thread may reap the worker first, so the
            # join above can return before the exit code is known (os.waitpid's ECHILD); shutdown joins that thread
            self.pool.shutdown(wait=True, cancel_futures=failed)
        return False


class _Handle:
    def __init__(self, fut: Future, job: tuple) -> None:
        self.fut, self.job = fut, job

    def result(self) -> bytes:
        try:
            return self.fut.result()
        except BrokenProcessPool:  # the worker died (e.g. out of memory): draw it here instead
            return _draw(*self.job)


def png(value: Drawn) -> bytes | None:
    """The PNG bytes of what a figure call returned (waits for a figure being drawn elsewhere)."""
    if value is None or isinstance(value, (bytes, bytearray)):
        return value
    return value.result()


def without_images(markdown: str, figures: dict) -> str:
    """The report without the image links of figures that were not drawn (``--no-figures``)."""
    skipped = {name for name, data in figures.items() if data is None}
    keep = [line for line in markdown.split("\n")
            if not (line.startswith("![") and line.rstrip().endswith(")") and line.rstrip()[line.rfind("(") + 1:-1] in skipped)]
    return "\n".join(keep)
