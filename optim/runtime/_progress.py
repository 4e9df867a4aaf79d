"""Progress of the long stages, always on stderr.

On a terminal it is a tqdm bar. Elsewhere (a log file, a pipe, CI) a bar's carriage returns are
noise, so it is plain lines instead: ``optuna trials: 50/200 (25 %), 3.1 s``, one at the start, then
at most one every ``every`` seconds, and one at the end. ``bar(...)`` takes tqdm's arguments that
the engine uses (``total``, ``initial``, ``desc``, ``unit``, ``disable``, ``unit_scale``, ...).
"""
from __future__ import annotations

import re
import sys
import time
from collections.abc import Iterable, Iterator, Sized
from typing import Protocol, TextIO, cast

from tqdm import tqdm

EVERY = 10.0  # s between plain lines
LINE = re.compile(r"[^:\n]+: \d+(/\d+)? \S+( \(\d+ %\))?, \d+\.\d s")  # what Lines writes


def is_progress(line: str) -> bool:
    """Whether a line of stderr is a progress line (so that a reader, or a test, can set them aside)."""
    return LINE.fullmatch(line) is not None


def _tty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


class Lines:
    """tqdm's ``update``/``close``/``n``/iteration, written as plain lines."""

    def __init__(self, iterable: Iterable | None = None, total: int | None = None, initial: int = 0, desc: str = "", unit: str = "it",
                 stream: TextIO | None = None, every: float = EVERY) -> None:
        self.iterable = iterable
        self.total = total if total is not None else (len(iterable) if isinstance(iterable, Sized) else None)
        self.n: float = initial
        self.desc = desc or "progress"
        self.unit = unit
        self.stream = stream if stream is not None else sys.stderr
        self.every = every
        self.start = self.last = time.perf_counter()
        self.closed = False
        self._write()

    def _write(self) -> None:
        if self.total:
            done = f"{self.n}/{self.total} {self.unit}s ({100.0 * self.n / self.total:.0f} %)"
        else:
            done = f"{self.n} {self.unit}s"
        print(f"{self.desc}: {done}, {time.perf_counter() - self.start:.1f} s", file=self.stream, flush=True)

    def update(self, n: float = 1) -> None:
        self.n += n
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.last = now
            self._write()

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self._write()

    def __iter__(self) -> Iterator:
        try:
            for item in cast(Iterable, self.iterable):  # None: a bar that is only updated
                yield item
                self.update(1)
        finally:
            self.close()

    def __enter__(self) -> Lines:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Off:
    n: float = 0


    def __init__(self, iterable: Iterable | None = None, initial: int = 0) -> None:
        self.iterable, self.n = iterable, initial

    def update(self, n: float = 1) -> None:
        self.n += n

    def close(self) -> None:
        pass

    def __iter__(self) -> Iterator:
        return iter(cast(Iterable, self.iterable))  # None: a bar that is only updated

    def __enter__(self) -> _Off:
        return self

    def __exit__(self, *exc: object) -> None:
        pass


class Bar(Protocol):
    """What ``bar`` gives: tqdm's ``update``/``close``/``n``, iteration and a context."""

    @property
    def n(self) -> float: ...

    def update(self, n: float = 1) -> bool | None: ...

    def close(self) -> None: ...

    def __iter__(self) -> Iterator: ...


def bar(iterable: Iterable | None = None, *, total: int | None = None, initial: int = 0, desc: str = "", unit: str = "it",
        disable: bool = False, stream: TextIO | None = None, **tqdm_kw: object) -> Bar:
    """A tqdm bar on a terminal, plain lines elsewhere, nothing with ``disable``; on stderr."""
    stream = stream if stream is not None else sys.stderr
    if disable:
        return _Off(iterable, initial)
    if _tty(stream):

        return tqdm(iterable, total=total, initial=initial, desc=desc, unit=unit, file=stream, **tqdm_kw)
    return Lines(iterable, total=total, initial=initial, desc=desc, unit=unit, stream=stream)
