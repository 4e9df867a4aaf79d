"""No escape through links: the engine writes and deletes under a run folder only along real folders.

``guard(root)`` marks a run folder for the life of a run: every write of ``optim.runtime._output.atomic_write``
under it, and every folder a stage prepares there, first checks each path component below the root
with ``lstat``; a symbolic link on the way raises ``LinkError`` (exit 2, naming the link). Files are
then opened with ``O_NOFOLLOW`` where the engine opens them itself.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import stat
from collections.abc import Iterator
from pathlib import Path

from optim.inputs._errors import StudyError

_ROOTS: list[Path] = []  # process state, not a cache: the run folders this process writes (inherited by forked workers)


class LinkError(StudyError):
    """A symbolic link inside a run folder."""

    def __init__(self, link: Path) -> None:
        self.link = Path(link)
        super().__init__(f"{link}: a symbolic link inside the run folder; the engine never writes, reads or deletes "
                         "through links: remove it (or choose another --out)")


def first_link(path: Path, root: Path) -> Path | None:
    """The first component of ``path`` below ``root`` (``path`` included) that is a symbolic link, or None."""
    root, path = Path(os.path.abspath(root)), Path(os.path.abspath(path))
    try:
        rel = path.relative_to(root)
    except ValueError:
        return None
    step = root
    for part in rel.parts:
        step = step / part
        try:
            if stat.S_ISLNK(os.lstat(step).st_mode):
                return step
        except FileNotFoundError:
            return None
    return None


def links_under(folder: Path) -> list[Path]:
    """Every symbolic link at or under ``folder`` (never followed)."""
    folder = Path(folder)
    try:
        if stat.S_ISLNK(os.lstat(folder).st_mode):
            return [folder]
    except FileNotFoundError:
        return []
    found = []
    for dirpath, dirnames, filenames in os.walk(folder):  # os.walk lists a linked folder but never enters it
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            if p.is_symlink():
                found.append(p)
    return sorted(found)


def check(path: Path) -> None:
    """Raise ``LinkError`` if ``path`` lies in a guarded run folder behind (or is) a symbolic link."""
    for root in _ROOTS:
        link = first_link(path, root)
        if link is not None:
            raise LinkError(link)


def refuse_links(folder: Path) -> None:
    """Raise ``LinkError`` naming the first link at or under ``folder``."""
    found = links_under(folder)
    if found:
        raise LinkError(found[0])


def make_dir(path: Path) -> None:
    """``mkdir -p`` that refuses a link on the way (in a guarded run folder)."""
    check(path)
    Path(path).mkdir(parents=True, exist_ok=True)
    check(path)


def remove_tree(path: Path) -> None:
    """Delete a file or folder tree that must not be (or hold) a link."""
    path = Path(path)
    refuse_links(path)
    check(path)
    if path.is_dir():

        shutil.rmtree(path)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


@contextlib.contextmanager
def guard(root: Path) -> Iterator[None]:
    root = Path(os.path.abspath(root))
    _ROOTS.append(root)
    try:
        yield
    finally:
        with contextlib.suppress(ValueError):
            _ROOTS.remove(root)
