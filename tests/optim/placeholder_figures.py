"""Figures drawn as a placeholder, for tests of a run's files and pages that do not look at what its PNGs show.

Inside ``placeholder_figures()`` a run's figures go through the machinery a user's run uses (the forked figure
process, its handles, the PNGs written under their names, report.html built from results.json beside them); only
the drawing is replaced: each plot function the stages ask for is looked up (it must exist) and ``PNG``, a 1 x 1
image, is returned instead of what matplotlib would draw. That saves the figure process's matplotlib import and
its 1-5 s of drawing per run. What the figures show is checked where it is the subject: tests/optim/reporting/
(the renderer, the layout of every text) and the main study's PNGs (``main_run``). A test of one stage's figures
names that stage's plot module (``drawn``): its figures are drawn by matplotlib as in a user's run, the others
are placeholders."""
from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator
from contextlib import contextmanager

import pytest


def _png() -> bytes:
    """A 1 x 1 white PNG, written by hand."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00\xff")) + chunk(b"IEND", b""))


PNG = _png()


_DRAWN: tuple[str, ...] = ()  # the plot modules whose figures matplotlib draws (set by placeholder_figures)


def _draw(module: str, qualname: str, args: tuple, kwargs: dict) -> bytes:
    """What the figure process does with a figure asked for: its plot function looked up, and drawn only if
    its module is one of ``_DRAWN``."""
    from optim.reporting import _figures

    function = _figures._function(module, qualname)  # the plot function a stage named is there
    return function(*args, **kwargs) if module in _DRAWN else PNG


@contextmanager
def placeholder_figures(drawn: tuple[str, ...] = ()) -> Iterator[None]:
    """Runs inside draw every figure they ask for as ``PNG`` (in the figure process, as their real figures),
    except those of the plot modules named in ``drawn``, which matplotlib draws."""
    import sys

    from optim.reporting import _figures

    with pytest.MonkeyPatch.context() as patch:  # module-level: the pool sends _draw by name to its forked worker
        patch.setattr(_figures, "_draw", _draw)
        patch.setattr(sys.modules[__name__], "_DRAWN", tuple(drawn))
        if not drawn:
            patch.setattr(_figures, "_warm", _figures.die_with_parent)  # the figure process imports no matplotlib
        yield
