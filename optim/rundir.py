"""The results folder (``--out``): one run at a time, complete or clearly not, never outside its place.

The guarantees (the folder is the engine's, only what it made is removed and by name, staging and
publish, no links, no secrets, bad input writes nothing), the layout of ``OUT`` and the order of
operations are stated once, in docs/results-folder.md.
"""
from __future__ import annotations

import contextlib
import datetime
import errno
import fcntl
import hashlib
import json
import os
import re
import shutil
import signal
import socket
import sys
import threading
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Literal, cast
from urllib.parse import unquote

from optim.inputs._errors import StudyError
from optim.runtime._fingerprint import run_fingerprint
from optim.runtime._nofollow import LinkError, guard, links_under, refuse_links
from optim.runtime._output import write_json

if TYPE_CHECKING:
    from types import FrameType, TracebackType

    from optim.runtime._options import RunOptions
    from optim.study import Study

LOCK = ".lock"
MANIFEST = "run.json"
RESULTS = "results.json"
STAGING = ".staging-"
OLD = ".old"  # inside a staging folder: the previous run's artefacts, moved out while publishing
WORK = ("sweep", "search")  # working-state folders of the stages (resumable)
LOCK_WAIT = 10.0  # s: after kill -9, pool workers of the dead run may hold the lock a moment longer
_ARTEFACT = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")  # a top-level name a run may publish or remove
_TMP = re.compile(r"\.[A-Za-z0-9_.-]+\.[A-Za-z0-9_]+\.tmp")  # optim.runtime._output.atomic_write's temporary files (never deleted by it)
_STAGING_ID = re.compile(r"\.staging-(\d{8}T\d{6}Z-[0-9a-f]{8})")  # the engine's own staging names (run ids)
# names the engine writes at the top of OUT itself (``atomic_write``'s temporary names are ``.NAME.XXXXXXXX.tmp``)
_OWN_TMP = re.compile(r"\.(?:run|results)\.json\.[A-Za-z0-9_]{8}\.tmp")
# a folder of an earlier report without a manifest (a report committed to git): only top-level files of these kinds
LEGACY_SUFFIXES = (".md", ".png", ".html", ".json")
OWN_NAMES = (MANIFEST, RESULTS, "report.md", "report.html", "study_resolved.json")  # top-level files every run writes
DISK_FULL = (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)
MAX_WORKERS = 256
MAX_SEED = 2**32 - 1


# process state, not caches: what this process's signal handlers and run-folder locks hold
_TERM_INSTALLED = False  # whether this process installed its signal handlers
SIGNALLED: list[int] = []  # signals received by install_signal_handlers' handlers
_HELD: set[int] = set()  # lock fds of this process: closed in forked children (below)
_FORK_MASK = threading.local()  # per thread (a signal mask is a thread's): its mask before it forks (below)


def _close_held_in_child() -> None:
    # A forked pool worker shares the lock's open file description: were it to outlive a killed run it
    # would hold the flock for ever. Its copy is closed at once; the parent's lock is unaffected.
    for fd in list(_HELD):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD.clear()
    if _TERM_INSTALLED:  # a forked worker ends on SIGTERM at once, and takes Ctrl-C as Python does by default
        with contextlib.suppress(ValueError, OSError):
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            signal.signal(signal.SIGINT, signal.default_int_handler)
    _restore_mask()  # a SIGTERM sent since the fork (held pending) ends the worker now, by the default action


# A SIGTERM that reached a forked child before the hook above reset its handler ran the run's handler in the
# child instead: its exception was lost in the at-fork hook or the child's start, and the child lived on while
# its parent's terminate() and join() waited for it (19 of 20 children terminated just after start). So SIGTERM
# is blocked while the run's process forks and held pending in the child until its handler is the default one.
def _block_term() -> None:
    if _TERM_INSTALLED:
        _FORK_MASK.saved = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})


def _restore_mask() -> None:
    saved = getattr(_FORK_MASK, "saved", None)
    if saved is not None:
        _FORK_MASK.saved = None
        signal.pthread_sigmask(signal.SIG_SETMASK, saved)


if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_block_term, after_in_parent=_restore_mask, after_in_child=_close_held_in_child)


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C."""


# ---------------------------------------------------------------- checks before any work
def _get(options: RunOptions | dict, name: str) -> bool | int | str | None:
    """A run option from ``RunOptions`` or a mapping (None when not given)."""
    return options.get(name) if isinstance(options, dict) else getattr(options, name, None)


def _count(options: RunOptions | dict, name: str) -> int | None:
    """``seed`` or ``workers``: RunOptions types them int (the CLI parses them so)."""
    return cast("int | None", _get(options, name))


def check_options(options: RunOptions | dict, out: Path | None) -> None:
    """CLI flags and the output folder, before the study is even read. Raises StudyError (exit 2)."""
    errors = []
    seed = _count(options, "seed")
    if seed is not None and not 0 <= seed <= MAX_SEED:
        errors.append(f"--seed {seed}: must be an integer from 0 to {MAX_SEED}")
    workers = _count(options, "workers")
    if workers is not None and not 0 <= workers <= MAX_WORKERS:
        errors.append(f"--workers {workers}: must be an integer from 0 (in-process) to {MAX_WORKERS}")
    if out is not None:
        problem = out_problem(out)
        if problem:
            errors.append(f"--out {out}: {problem}")
    if errors:
        raise StudyError(errors)


def out_problem(out: Path) -> str | None:
    out = Path(out)
    if out.is_symlink() and not out.exists():
        return "a dangling symlink (its target does not exist)"
    if out.exists() and not out.is_dir():
        return "exists and is not a folder"
    where = Path(os.path.realpath(out))
    for name, place in (("the filesystem root", Path("/")), ("the home folder", Path.home()), ("the working folder", Path.cwd())):
        with contextlib.suppress(OSError):
            if where == Path(os.path.realpath(place)):
                return f"is {name}: give a folder of its own for the run (a new or empty one)"
    foreign = foreign_entry(out)
    if foreign is not None:
        return (f"exists, is not empty and holds no run manifest ({MANIFEST}) of this engine (it holds {foreign}); "
                "choose a new or empty folder (--force does not change this: empty the folder to reuse it)")
    for parent in out.absolute().parents:  # the first existing ancestor must be a folder we can write in
        if parent.exists():
            if not parent.is_dir():
                return f"{parent} is not a folder"
            if not out.exists() and not os.access(parent, os.W_OK | os.X_OK):
                return f"cannot create it: {parent} is not writable"
            break
    if out.exists() and not os.access(out, os.W_OK | os.X_OK):
        return "not writable"
    return None


def _engine_staging(p: Path) -> bool:
    """A staging folder this engine made: its name is a run id and its own manifest names that run."""
    m = _STAGING_ID.fullmatch(p.name)
    if m is None or p.is_symlink() or not p.is_dir():
        return False
    manifest = read_manifest(p / MANIFEST)
    return manifest is not None and manifest.get("run_id") == m.group(1)


def _published_staging(p: Path, published: dict | None) -> bool:
    """The staging folder of the published run, left by a publish killed after its manifest moved out."""
    m = _STAGING_ID.fullmatch(p.name)
    return bool(m and published and published.get("run_id") == m.group(1) and p.is_dir() and not p.is_symlink())


def _unborn_staging(p: Path) -> bool:
    """A staging folder of a run killed between its ``mkdir`` and its manifest: empty, or only that manifest's
    temporary file."""
    if _STAGING_ID.fullmatch(p.name) is None or p.is_symlink() or not p.is_dir():
        return False
    return all(_OWN_TMP.fullmatch(n) and (p / n).is_file() and not (p / n).is_symlink() for n in os.listdir(p))


def _legacy_report(out: Path, names: list[str]) -> bool:
    """An earlier report of the engine without its manifest (as committed to git): report.md that starts
    with the engine's title, beside plain files of the kinds a run writes, no folders."""
    report = out / "report.md"
    if "report.md" not in names or report.is_symlink() or not report.is_file():
        return False
    try:
        with open(report, "rb") as fh:
            head = fh.read(64)
    except OSError:
        return False
    if not head.startswith(b"# Study `"):
        return False
    return all((out / n).is_file() and not (out / n).is_symlink() and n.endswith(LEGACY_SUFFIXES) for n in names)


def foreign_entry(out: Path) -> str | None:
    """The first entry of OUT that shows it is not the engine's folder, or None: a folder that does not exist,
    is empty, holds a manifest of this engine, or holds only the engine's lock and staging folders."""
    out = Path(out)
    if not out.is_dir():
        return None
    try:
        names = sorted(os.listdir(out))
    except OSError:
        return None
    if not names or read_manifest(out / MANIFEST) is not None:
        return None
    rest = [n for n in names if not (n == LOCK and (out / n).is_file() and not (out / n).is_symlink())
            and not _engine_staging(out / n) and not _unborn_staging(out / n)]
    if not rest or _legacy_report(out, rest):
        return None
    return f"{out / rest[0]}" + (f" and {len(rest) - 1} more" if len(rest) > 1 else "")


def check_storage(spec: str | None, out: Path) -> None:
    """A ``--storage`` file path (a ``*.journal``) must lie inside the output folder, outside the folders a
    run replaces; URLs (``sqlite:///...``, ``postgresql://...``) are the user's explicit choice."""
    if not spec or "://" in spec:
        return
    if not spec.endswith(".journal"):
        raise StudyError(f"--storage {spec}: give a *.journal file path inside --out, or a URL (sqlite:///FILE, postgresql://...)")
    root = Path(out).resolve()
    path = Path(spec).resolve()
    try:
        rel = path.relative_to(root)
    except ValueError:
        raise StudyError(f"--storage {spec}: a journal file must lie inside the output folder {out} "
                         "(or give a URL such as sqlite:///FILE explicitly)") from None
    if rel.parts[0] in WORK or rel.parts[0].startswith(STAGING) or rel.parts[0] in (LOCK, MANIFEST, RESULTS):
        raise StudyError(f"--storage {spec}: not inside {rel.parts[0]}/ of the output folder (a run replaces it)")


def fingerprint(study: Study, options: RunOptions | dict) -> str:
    """What a run's results depend on (``optim.runtime._fingerprint.run_fingerprint``): the validated study, but
    the keys its stages declare resumable, and the seed (not workers, not paths)."""
    return run_fingerprint(study, _count(options, "seed"))


# ---------------------------------------------------------------- secrets
_URL_PASSWORD = re.compile(r"(?P<head>[A-Za-z][A-Za-z0-9+.-]*://[^:/?#@\s]*:)(?P<password>[^@/?#\s]*)@")
MASK = "***"


def storage_password(spec: str | None) -> str | None:
    """The password of a storage URL (``postgresql://user:PASSWORD@host/db``), or None."""
    if not spec or "://" not in spec:
        return None
    m = _URL_PASSWORD.search(spec)
    if m and m.group("password"):

        return m.group("password") if unquote(m.group("password")) == m.group("password") else unquote(m.group("password"))
    return None


def masked(text: str, spec: str | None = None) -> str:
    """``text`` with every URL's password masked (and ``spec``'s password, also as it is spelled unquoted)."""
    text = _URL_PASSWORD.sub(lambda m: m.group("head") + (MASK if m.group("password") else "") + "@", str(text))
    if spec:
        m = _URL_PASSWORD.search(spec)
        for secret in {storage_password(spec), m.group("password") if m else None}:
            if secret:
                text = text.replace(secret, MASK)
    return text


# ---------------------------------------------------------------- signals and disk
def install_signal_handlers() -> None:
    """SIGTERM raises ``Terminated`` (a KeyboardInterrupt) in the main thread; a file-size limit gives
    EFBIG on write instead of killing the process."""
    global _TERM_INSTALLED

    def on_term(signum: int, frame: FrameType | None) -> None:
        SIGNALLED.append(signum)
        raise Terminated()

    def on_int(signum: int, frame: FrameType | None) -> None:
        SIGNALLED.append(signum)
        raise KeyboardInterrupt()

    SIGNALLED.clear()
    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_int)
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    _TERM_INSTALLED = True


def signalled() -> int | None:
    """The signal (SIGINT, SIGTERM) that ended this run, if one did: a library that catches the
    KeyboardInterrupt and raises its own error instead (casadi does) still ends as interrupted."""
    return SIGNALLED[-1] if SIGNALLED else None


def disk_full(exc: BaseException) -> OSError | None:
    """The disk-full OSError behind ``exc`` (itself, a cause or a context), if any."""
    seen = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        seen.add(id(e))
        if isinstance(e, OSError) and e.errno in DISK_FULL:
            return e
        e = e.__cause__ or e.__context__
    return None


def written_file(exc: BaseException) -> str:
    """What was being written when ``exc`` (a disk-full error) struck: its file name, or the writer's."""
    full = disk_full(exc)
    if full is not None and full.filename:
        return str(full.filename)
    seen = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        seen.add(id(e))
        tb = e.__traceback__
        while tb is not None:
            code = tb.tb_frame.f_code.co_filename.replace(os.sep, "/")
            if "optuna/storages/journal" in code:
                return "the search's optuna journal (search/optuna.journal)"
            tb = tb.tb_next
        e = e.__cause__ or e.__context__
    return "the results"


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Publishing is a few renames: SIGINT and SIGTERM wait until it is done."""
    sigs = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    except (AttributeError, ValueError, OSError):  # not the main thread, or no pthread_sigmask
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


# ---------------------------------------------------------------- small safe file operations
def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _write_manifest(path: Path, data: dict) -> None:

    write_json(path, data)


def read_manifest(path: Path) -> dict | None:
    """A manifest, or None (missing, a symlink, unreadable, or not one of ours)."""
    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > 50_000_000:
            return None
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("run_id"), str) else None


def _inside(path: Path, root: Path) -> bool:
    """Is ``path`` strictly inside ``root``, with no symlink on the way (lexically, from absolute paths)?"""
    root, path = Path(os.path.abspath(root)), Path(os.path.abspath(path))
    try:
        rel = path.relative_to(root)
    except ValueError:
        return False
    if not rel.parts or ".." in rel.parts:
        return False
    step = root
    for part in rel.parts[:-1]:
        step = step / part
        if step.is_symlink():
            return False
    return True


def remove(path: Path, root: Path) -> None:
    """Delete ``path`` (file, link or folder tree) - only strictly inside ``root``; a symlink is removed,
    never followed (``shutil.rmtree`` does not follow links inside a tree)."""
    if not _inside(path, root):
        raise RuntimeError(f"refusing to delete {path}: outside {root}")
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        path.unlink()
    elif path.is_dir():
        shutil.rmtree(path)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def artefacts(folder: Path) -> dict:
    """Every regular file under ``folder`` (relative POSIX path -> sha256, bytes), except manifests and
    the previous run's moved-out files; symlinks are not followed."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        d = Path(dirpath)
        if d == folder:
            dirnames[:] = [n for n in dirnames if n != OLD]
        for name in filenames + [n for n in dirnames if (d / n).is_symlink()]:
            p = d / name
            rel = p.relative_to(folder).as_posix()
            if p.is_symlink():

                raise LinkError(p)
            if rel == MANIFEST or _TMP.fullmatch(name):
                continue
            out[rel] = {"sha256": sha256_file(p), "bytes": p.stat().st_size}
    return dict(sorted(out.items()))


def _pid_alive(pid: int | str | None) -> bool:  # a pid as the lock file or the manifest holds it
    if pid is None:
        return False
    try:
        os.kill(int(pid), 0)
    except (ProcessLookupError, ValueError, TypeError):
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{int(pid)}/stat", "rb") as fh:
            return fh.read().rsplit(b")", 1)[1].split()[0] not in (b"Z", b"X")
    except OSError:
        return True


# ---------------------------------------------------------------- the run
class RunDir:
    """``with RunDir(out, study, options) as rd:`` write everything into ``rd.staging``; a normal exit
    publishes it, an exception leaves it marked ``failed`` or ``interrupted`` (and ``OUT`` untouched)."""

    def __init__(self, out: Path, study: Study, options: RunOptions | dict) -> None:
        self.out = Path(out)
        self.study = study.name
        storage = _get(options, "storage")
        self.secret = str(storage) if storage else None  # only to mask its password in what is written
        self.options: dict[str, bool | int | str | None] = {k: _get(options, k) for k in ("seed", "resume", "workers")}
        self.options["storage"] = masked(self.secret) if self.secret else None  # never on disk
        self.fingerprint = fingerprint(study, options)
        self.resume = bool(_get(options, "resume"))
        self.force = bool(_get(options, "force"))
        self.fd: int | None = None
        self.staging: Path | None = None
        self.manifest: dict = {}
        self.notes: list[str] = []
        self.published = False

    def staging_path(self) -> Path:
        """The staging folder, made on entering the run (``__enter__``)."""
        if self.staging is None:
            raise RuntimeError("the run folder is not entered: no staging folder")
        return self.staging

    # -- lock
    def _lock(self) -> None:
        self.created = [p for p in (self.out, *self.out.absolute().parents) if not p.exists() and not p.is_symlink()]
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StudyError(f"--out {self.out}: cannot create it: {exc.strerror}") from None
        path = self.out / LOCK
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            what = "is a symlink" if exc.errno == errno.ELOOP else exc.strerror
            raise StudyError(f"--out {self.out}: cannot open its lock file {LOCK}: {what}") from None
        deadline = time.monotonic() + LOCK_WAIT
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                pid = os.pread(fd, 64, 0).decode(errors="replace").strip().split("\n")[0] or "?"
                # the holder may be pool workers of a run killed a moment ago (they leave within a second)
                if not pid.isdigit() or _pid_alive(pid) or time.monotonic() > deadline:
                    os.close(fd)
                    raise StudyError(f"--out {self.out}: another run (pid {pid}) is writing into this folder; "
                                     "wait for it to finish or choose another --out") from None
                time.sleep(0.05)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n{socket.gethostname()}\n".encode(), 0)
        self.fd = fd
        _HELD.add(fd)

    def _unlock(self) -> None:
        self._unguard()
        if self.fd is not None:
            with contextlib.suppress(OSError):
                os.ftruncate(self.fd, 0)
            _HELD.discard(self.fd)
            os.close(self.fd)  # closing releases the flock
            self.fd = None

    # -- what is there
    def _stagings(self) -> list[Path]:
        return sorted(p for p in self.out.iterdir() if p.name.startswith(STAGING) and not p.is_symlink() and p.is_dir())

    def _check_owner(self, published: dict | None) -> None:
        other = published.get("study") if published else None
        for p in self._stagings():
            other = other or (read_manifest(p / MANIFEST) or {}).get("study")
        if other is None and (self.out / RESULTS).is_file() and not (self.out / RESULTS).is_symlink():
            with contextlib.suppress(OSError, ValueError, AttributeError):  # a results folder from before run manifests
                other = json.loads((self.out / RESULTS).read_text(encoding="utf-8")).get("study")
        if other is not None and other != self.study and not self.force:
            raise StudyError(f"--out {self.out}: holds a run of study '{other}', not '{self.study}'; "
                             "choose another --out, or pass --force to replace it")

    def _refuse_links(self, published: dict | None) -> None:
        """A link in the engine's part of OUT - a name the published run lists or a run writes, or anything
        in a staging folder of this engine - refuses the run, naming it: the engine never works through one."""

        names = {rel.split("/", 1)[0] for rel in (published or {}).get("artefacts", {})} | set(WORK) | set(OWN_NAMES)
        for name in sorted(n for n in names if _ARTEFACT.fullmatch(n)):
            refuse_links(self.out / name)
        for p in self._stagings():
            if _engine_staging(p) or _unborn_staging(p) or _published_staging(p, published):
                refuse_links(p)

    def _clean_stale(self, keep: Path | None, published: dict | None) -> None:
        """Remove dead runs' staging folders and temporary files - by name, only those the engine made: a
        staging folder whose own manifest names it (or one killed before its manifest: empty, or holding only
        the manifest's temporary file),
        and ``atomic_write``'s temporary files of ``run.json`` / ``results.json``."""
        for p in self._stagings():
            if p == keep:
                continue
            if _engine_staging(p) or _unborn_staging(p) or _published_staging(p, published):
                remove(p, self.out)
            else:
                self.notes.append(f"note: {p} is not a staging folder of this engine: left as it is")
        for p in self.out.iterdir():
            if _OWN_TMP.fullmatch(p.name) and (p.is_symlink() or p.is_file()):
                remove(p, self.out)

    def _pick_resume(self, published: dict | None) -> tuple[Path | None, dict | None]:
        """(staging folder to continue, or None; published manifest to continue from, or None)."""
        mismatch = []
        candidates = []
        for p in self._stagings():
            m = read_manifest(p / MANIFEST)
            if m is None:
                continue
            if m.get("fingerprint") == self.fingerprint and m.get("status") != "complete":
                candidates.append((m.get("started", ""), p, m))
            else:
                mismatch.append(p.name)
        if candidates:
            _, p, m = max(candidates, key=lambda c: c[0])
            return p, m
        if published and published.get("fingerprint") == self.fingerprint and published.get("status") == "complete":
            return None, published
        if published or mismatch:
            raise StudyError(f"--resume: the run in {self.out} was made from a different study or --seed "
                             "(its fingerprint differs); run without --resume to start over")
        self.notes.append(f"--resume: nothing to resume in {self.out}: starting a fresh run")
        return None, None

    def _seed_from_published(self) -> None:
        """Start a resumed run from the published complete run: chunks hard-linked (never rewritten in
        place), the journal and small files copied; the published run stays as it was."""
        for name in WORK:
            src = self.out / name
            if src.is_symlink() or not src.is_dir():
                continue
            for dirpath, _dirs, filenames in os.walk(src):  # os.walk does not follow symlinked folders
                d = Path(dirpath)
                dst = self.staging_path() / d.relative_to(self.out)
                dst.mkdir(parents=True, exist_ok=True)
                for fn in filenames:
                    f = d / fn
                    if f.is_symlink() or _TMP.fullmatch(fn):
                        continue
                    if f.suffix == ".parquet":
                        try:
                            os.link(f, dst / fn)
                            continue
                        except OSError:
                            pass
                    shutil.copy2(f, dst / fn)

    # -- context
    def __enter__(self) -> RunDir:
        foreign = foreign_entry(self.out)  # checked before the lock file is created in it
        if foreign is not None:
            raise StudyError(f"--out {self.out}: {out_problem(self.out)}")
        self._lock()

        self._guard: contextlib.AbstractContextManager[None] | None = guard(self.out)  # every write under OUT checks for links from here on (optim.runtime._nofollow)
        self._guard.__enter__()
        try:
            foreign = foreign_entry(self.out)  # again under the lock: another process may have changed it
            if foreign is not None:
                raise StudyError(f"--out {self.out}: {out_problem(self.out)}")
            published = read_manifest(self.out / MANIFEST)
            self._refuse_links(published)
            self._check_owner(published)
            keep, source = self._pick_resume(published) if self.resume else (None, None)
            self._clean_stale(keep, published)
            if keep is not None:
                assert source is not None  # _pick_resume returns a staging folder with its manifest
                self.staging = keep
                self.manifest = {**source, "status": "running", "pid": os.getpid(), "resumes": source.get("resumes", 0) + 1,
                                 "resumed": _now()}
            else:
                run_id = f"{datetime.datetime.now(datetime.timezone.utc):%Y%m%dT%H%M%SZ}-{uuid.uuid4().hex[:8]}"
                self.staging = self.out / f"{STAGING}{run_id}"
                self.staging.mkdir()
                self.manifest = {"run_id": run_id, "study": self.study, "fingerprint": self.fingerprint, "status": "running",
                                 "pid": os.getpid(), "host": socket.gethostname(), "started": _now(),
                                 "options": {k: self.options.get(k) for k in ("seed", "resume", "workers", "storage")},
                                 "resumed_from": source["run_id"] if source else None}
                if source is not None:
                    self._seed_from_published()
            _write_manifest(self.staging / MANIFEST, self.manifest)
        except BaseException as exc:
            self._unlock()
            if isinstance(exc, StudyError):
                self._undo_mkdir()
            raise
        return self

    def _unguard(self) -> None:
        guard = getattr(self, "_guard", None)
        if guard is not None:
            self._guard = None
            guard.__exit__(None, None, None)

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> Literal[False]:
        try:
            if exc_type is None:
                try:
                    self.publish()
                except KeyboardInterrupt:  # held off during the renames, delivered after them
                    if not self.published:
                        raise
                    print("note: a signal arrived while publishing; the run was already complete", file=sys.stderr)
                return False
            status = "interrupted" if issubclass(exc_type, KeyboardInterrupt) or signalled() else "failed"
            if issubclass(exc_type, StudyError) and self.manifest.get("resumed_from") is None and not self.manifest.get("resumes"):
                with contextlib.suppress(OSError, RuntimeError):  # bad input found mid-run: nothing to keep
                    if self.staging is not None:
                        remove(self.staging, self.out)
                self._unlock()
                self._undo_mkdir()
                return False
            with contextlib.suppress(OSError, ValueError):  # best effort: the disk may be full
                _write_manifest(self.staging_path() / MANIFEST, {**self.manifest, "status": status, "finished": _now(),
                                                            "message": masked(f"{exc_type.__name__}: {exc}", self.secret)[:2000]})
            return False
        finally:
            self._unlock()

    def _undo_mkdir(self) -> None:
        """Bad input writes nothing: remove the folders this run created, if they hold only its lock."""
        with contextlib.suppress(OSError):
            if self.created and [p.name for p in self.out.iterdir()] in ([LOCK], []):
                (self.out / LOCK).unlink(missing_ok=True)
                for p in self.created:  # deepest first; rmdir refuses a folder that is not empty
                    p.rmdir()

    # -- publish
    def publish(self) -> None:
        """Swap the staging folder's artefacts into OUT; results.json last (see the module docstring)."""
        staging = self.staging_path()
        if not (staging / RESULTS).is_file():
            raise RuntimeError(f"nothing to publish: {RESULTS} missing from the staging folder")
        old_manifest = read_manifest(self.out / MANIFEST) or {}
        new = sorted(p.name for p in staging.iterdir() if p.name not in (MANIFEST, RESULTS, OLD) and not _TMP.fullmatch(p.name))
        old = {rel.split("/", 1)[0] for rel in old_manifest.get("artefacts", {})} | ({RESULTS} if old_manifest else set())
        old = {n for n in old if _ARTEFACT.fullmatch(n) and n not in (MANIFEST, LOCK)}
        for name in new:  # a folder the old manifest does not list is not the engine's: never replaced
            target = self.out / name
            if name not in old and not target.is_symlink() and target.is_dir():
                raise StudyError(f"--out {self.out}: {target} is a folder this engine did not write "
                                 "(its run manifest does not list it); move it away, or choose another --out")
        done = {**self.manifest, "status": "complete", "finished": _now(), "artefacts": artefacts(staging)}
        _write_manifest(staging / MANIFEST, done)  # the last write of data: a full disk stops here, OUT untouched
        trash = staging / OLD
        if trash.exists() or trash.is_symlink():  # left by a publish that was killed half-way
            remove(trash, self.out)
        with _signals_held():
            trash.mkdir()
            results = self.out / RESULTS
            if results.is_symlink() or results.exists():
                os.replace(results, trash / RESULTS)  # first: no results.json beside a half-swapped folder
            for name in sorted(old | set(new)):
                target = self.out / name
                if name != RESULTS and (target.is_symlink() or target.exists()):
                    os.replace(target, trash / name)  # a symlink moves as a link; its target is never touched
                if name in new:
                    os.replace(staging / name, target)
            os.replace(staging / MANIFEST, self.out / MANIFEST)
            _fsync_dir(self.out)
            os.replace(staging / RESULTS, results)
            _fsync_dir(self.out)
            self.published = True
            self.manifest = done
            with contextlib.suppress(OSError):  # leftovers of a published run are cleaned by the next one
                remove(staging, self.out)


# ---------------------------------------------------------------- reading a folder
def active_staging(out: Path) -> Path | None:
    """The newest staging folder in OUT (a run in progress, or one that did not finish), or None."""
    out = Path(out)
    if not out.is_dir():
        return None
    found = sorted(p for p in out.iterdir() if p.name.startswith(STAGING) and p.is_dir() and not p.is_symlink())
    return found[-1] if found else None


def state(out: Path) -> tuple[str, list[str]]:
    """(``complete`` | ``incomplete``, reasons): is OUT a complete run, every artefact as its manifest says?"""
    out = Path(out)
    m = read_manifest(out / MANIFEST)
    reasons = []
    if m is None:
        return "incomplete", [f"no {MANIFEST}: not a complete run"]
    if m.get("status") != "complete":
        reasons.append(f"{MANIFEST} says {m.get('status')}")
    arts = m.get("artefacts") or {}
    if RESULTS not in arts:
        reasons.append(f"{MANIFEST} lists no {RESULTS}")
    for rel, info in arts.items():
        p = out / rel
        if not _inside(p, out) or p.is_symlink() or not p.is_file():
            reasons.append(f"{rel}: missing")
        elif sha256_file(p) != info.get("sha256"):
            reasons.append(f"{rel}: sha256 differs from {MANIFEST}")

    for name in sorted({rel.split("/", 1)[0] for rel in arts}):
        reasons += [f"{link.relative_to(out).as_posix()}: a symbolic link (a complete run holds none)"
                    for link in links_under(out / name) if _inside(link, out) or link.parent == out]
    notes = []
    for p in sorted(out.iterdir()) if out.is_dir() else ():
        if p.name.startswith(STAGING):
            st = (read_manifest(p / MANIFEST) or {}).get("status", "unknown")
            if st == "running" and not _pid_alive((read_manifest(p / MANIFEST) or {}).get("pid")):
                st = "interrupted (its process is gone)"
            notes.append(f"note: {p.name}: a later run, {st}")
    return ("complete" if not reasons else "incomplete"), reasons + notes


def main(argv: list[str] | None = None) -> int:
    """``python -m optim.rundir OUT``: exit 0 when OUT holds a complete run, 1 when not."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m optim.rundir OUT", file=sys.stderr)
        return 2
    verdict, reasons = state(Path(argv[0]))
    m = read_manifest(Path(argv[0]) / MANIFEST) or {}
    print(f"{argv[0]}: {verdict}" + (f" (run {m.get('run_id')}, study {m.get('study')})" if m else ""))
    for r in reasons:
        print(f"  {r}")
    return 0 if verdict == "complete" else 1


if __name__ == "__main__":
    sys.exit(main())
