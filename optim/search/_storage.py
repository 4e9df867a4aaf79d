"""Where the trials live, and what happens to them across runs.

- Default: optuna's journal file storage at ``<out>/search/optuna.journal``
  (``JournalStorage`` + ``JournalFileBackend``). Every operation is appended
  and flushed to the operating system at once, so a kill -9 loses nothing
  written, and other processes see it; the file is fsynced once per trial,
  when it finishes (``TrialDurableBackend``), not on each of its ~6
  operations: a power cut loses at most the unfinished trials.
- ``--storage URL``: any optuna RDB URL (``sqlite:///file.db``,
  ``postgresql+psycopg2://user@host:port/db``) or a ``*.journal`` path.

Fresh start or resume (``prepare``):

- without ``--resume`` the default journal is this run's own file: it is
  deleted and the study starts fresh. A study of the same name in a
  ``--storage`` is never deleted: the run refuses with a message (pass
  ``--resume`` to continue or join it, or delete it with ``optuna delete-study``).
- with ``--resume`` the stored trials are kept; ``reclaim`` then re-runs
  what an interrupted run left unfinished (see there).

Each worker tags its trials with ``worker = host:pid:start`` (user attribute)
so a later run can tell a trial of a dead process from one still running.
"""
from __future__ import annotations

import datetime
import fcntl
import functools
import json
import os
import socket
from pathlib import Path
from typing import TYPE_CHECKING

import optuna
from optuna.storages.journal import JournalFileBackend, JournalStorage
from optuna.trial import FrozenTrial, TrialState

from optim.inputs._errors import StudyError

if TYPE_CHECKING:
    from optuna.storages import JournalStorage

JOURNAL = Path("search") / "optuna.journal"
# optuna's journal operation codes (the ``op_code`` of each line; its enum is private): the trial's own
# operations, and the one that sets its state. tests/optim/search/test_search_storage.py reads them back from
# a journal optuna wrote, so a renumbering fails there first.
CREATE_TRIAL, SET_TRIAL_PARAM, SET_TRIAL_STATE_VALUES, SET_TRIAL_INTERMEDIATE_VALUE = 4, 5, 6, 7
SET_TRIAL_USER_ATTR, SET_TRIAL_SYSTEM_ATTR = 8, 9
TRIAL_OPS = {CREATE_TRIAL, SET_TRIAL_PARAM, SET_TRIAL_USER_ATTR, SET_TRIAL_SYSTEM_ATTR, SET_TRIAL_INTERMEDIATE_VALUE}
UNTAGGED_GRACE = 30  # s: a live worker tags its trial within milliseconds of asking for it


def default_journal(out: Path) -> Path:
    return Path(out) / JOURNAL


def is_journal(spec: str) -> bool:
    return spec.endswith(".journal") and "://" not in spec


@functools.cache  # pure memo: a class made once from optuna's
def _durable_backend() -> type:
    """optuna's journal file backend, fsyncing only when a trial finishes or the study changes.

    ``JournalFileBackend.append_logs`` takes a lock file (created and unlinked on
    every operation: 2.6 ms each on a busy disk, 3 s of the main study's search),
    then writes, flushes and fsyncs each operation. This one holds ``flock`` on the
    journal itself while it appends (the kernel drops it if the writer is killed,
    so there is no stale lock to wait out), flushes each operation, and fsyncs
    only when the batch holds a finished trial's state or a study-level
    operation. The fsync makes every earlier line of the file durable too.
    Writers on one machine are serialised; ``flock`` does not reach across
    network file systems (use ``--storage`` with a database there).
    """

    def must_sync(log: dict) -> bool:
        op = log.get("op_code")
        if op == SET_TRIAL_STATE_VALUES:
            return TrialState(log["state"]).is_finished()
        return op not in TRIAL_OPS

    class TrialDurableBackend(JournalFileBackend):
        def __init__(self, file_path: str) -> None:
            super().__init__(file_path)
            self.path = file_path  # our own: optuna's name for it is private

        def append_logs(self, logs: list[dict]) -> None:
            text = "\n".join(json.dumps(log, separators=(",", ":")) for log in logs) + "\n"
            with open(self.path, "ab") as f:
                fcntl.flock(f.fileno(), fcntl.LOCK_EX)  # released when the file closes
                f.write(text.encode("utf-8"))
                f.flush()
                if any(must_sync(log) for log in logs):
                    os.fsync(f.fileno())

    return TrialDurableBackend


def open_storage(spec: str) -> optuna.storages.BaseStorage:
    """optuna storage from a journal path or an RDB URL (each process opens its own)."""
    if is_journal(spec):

        Path(spec).parent.mkdir(parents=True, exist_ok=True)
        return JournalStorage(_durable_backend()(spec))
    return optuna.storages.RDBStorage(spec, engine_kwargs={"pool_pre_ping": True})


def display(spec: str, out: Path | str) -> str:
    """The storage as the report shows it: a path relative to the results folder, or the URL without password."""
    if is_journal(spec):
        try:
            return Path(spec).resolve().relative_to(Path(out).resolve()).as_posix()
        except ValueError:
            return Path(spec).name
    from sqlalchemy.engine import make_url  # start-up time: sqlalchemy loads only when used (python -X importtime)

    try:
        return make_url(spec).render_as_string(hide_password=True)
    except Exception:  # noqa: BLE001 - not a URL at all: show it as given
        return spec


def repair_journal(path: Path) -> int:
    """Cut a torn last line (a kill -9 during a write) and a stale lock; return bytes cut."""
    lock = Path(str(path) + ".lock")
    if lock.is_symlink() or lock.exists():
        lock.unlink(missing_ok=True)
    if not path.exists():
        return 0
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return 0
    keep = data.rfind(b"\n") + 1
    with open(path, "r+b") as fh:
        fh.truncate(keep)
    return len(data) - keep


def prepare(spec: str, name: str, resume: bool, default: bool, fingerprint: str) -> dict:
    """Make the storage ready for this run; return what was found (for the report).

    Raises StudyError when a ``--storage`` already holds the study and
    ``--resume`` was not given, or when the stored study came from a
    different study file.
    """
    found = {"resumed": False, "stored_trials": 0, "journal_bytes_cut": 0}
    if default and not resume:
        for p in (Path(spec), Path(spec + ".lock")):
            if p.is_symlink() or p.exists():
                p.unlink()
    if default and resume:
        found["journal_bytes_cut"] = repair_journal(Path(spec))
    try:
        storage = open_storage(spec)
        try:
            existing = {s.study_name: s for s in optuna.get_all_study_summaries(storage, include_best_trial=False)}
        finally:
            _close(storage)
    except (ImportError, OSError, ValueError) as exc:
        raise StudyError(f"--storage {display(spec, '.')}: cannot open it: {_first_line(exc)}") from None
    except Exception as exc:  # noqa: BLE001 - sqlalchemy's errors (no server, bad URL, auth)
        if type(exc).__module__.startswith("sqlalchemy"):
            raise StudyError(f"--storage {display(spec, '.')}: cannot open it: {_first_line(exc)}") from None
        raise
    if name in existing:
        n = existing[name].n_trials
        if not resume:
            raise StudyError(
                f"--storage {display(spec, '.')}: already holds study '{name}' ({n} trials): pass --resume to continue "
                f"or join it, or delete it first (optuna delete-study --storage URL --study-name {name})")
        stored = existing[name].user_attrs.get("fingerprint")
        if stored is not None and stored != fingerprint:
            raise StudyError(
                f"--resume: the stored study '{name}' was made from a different study file or search block; "
                "run without --resume to start fresh" + ("" if default else " (after deleting it from the storage)"))
        found.update(resumed=True, stored_trials=n)
    return found


def _first_line(exc: BaseException) -> str:
    text = str(getattr(exc, "orig", None) or exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _close(storage: optuna.storages.BaseStorage) -> None:
    if isinstance(storage, optuna.storages.RDBStorage):
        storage.engine.dispose()


# ---------------------------------------------------------------- workers and orphans
def _proc_stat(pid: int) -> tuple[str, str] | None:
    """(state letter, start time in clock ticks since boot) from /proc, None where unknown."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            fields = fh.read().rsplit(b")", 1)[1].split()
    except OSError:
        return None
    return fields[0].decode(), fields[19].decode()


def _start_time(pid: int) -> str | None:
    stat = _proc_stat(pid)
    return stat[1] if stat else None


def worker_id() -> str:
    pid = os.getpid()
    return f"{socket.gethostname()}:{pid}:{_start_time(pid) or '-'}"


def worker_alive(worker: str | None) -> bool | None:
    """True/False for a worker on this host, None for another host (cannot tell)."""
    if not worker:
        return None
    host, pid_text, start = worker.rsplit(":", 2)
    if host != socket.gethostname():
        return None
    pid = int(pid_text)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    stat = _proc_stat(pid)
    if stat is None:
        return True  # no /proc: the pid exists, take it as the worker
    if stat[0] in ("Z", "X"):
        return False  # exited, not yet reaped (its parent was killed too)
    return start == "-" or stat[1] == start  # a new process under an old pid is not it


def orphaned(trial: FrozenTrial, untagged: bool = False) -> bool:
    """Is a RUNNING trial's worker gone? Its process on this host has ended, or it never got
    a worker tag (killed between asking and tagging) in ``UNTAGGED_GRACE`` s - or at once
    with ``untagged`` (resuming the run's own journal, which no other run is using)."""
    worker = trial.user_attrs.get("worker")
    if worker is None:
        if untagged:
            return True
        start = trial.datetime_start
        return start is not None and (datetime.datetime.now() - start).total_seconds() > UNTAGGED_GRACE
    return worker_alive(worker) is False


def holds_budget(trial: FrozenTrial) -> bool:
    """Does a RUNNING trial still hold one of the study's trial slots? (Not if its worker is gone.)"""
    return not orphaned(trial)


def reclaim(study: optuna.Study, store: optuna.storages.BaseStorage, labels: list[str], own: bool = False) -> dict:
    """Re-run what an interrupted run left unfinished; never count it, never drop it.

    1. RUNNING trials whose worker process on this host is gone (kill -9)
       are marked FAIL (user attribute ``interrupted``), and so are those
       that never got a worker tag (see ``orphaned``; with ``own``, the
       run's default journal, at once). RUNNING trials of live workers or
       of other hosts are left alone (another machine may still be working
       on them).
    2. Every FAIL trial without a ``failure_reason`` (interrupted by kill -9
       or Ctrl-C - a design without a steady state carries its reason) and
       with its parameters complete is enqueued again with the same
       parameters (``study.enqueue_trial``, user attribute ``rerun_of``),
       unless an earlier resume already did.

    COMPLETE trials are untouched, so no finished trial is repeated.
    """
    marked = []
    study_id = store.get_study_id_from_name(study.study_name)  # ``store``: the study's optuna storage
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        if orphaned(t, untagged=own):
            trial_id = store.get_trial_id_from_study_id_trial_number(study_id, t.number)
            store.set_trial_user_attr(trial_id, "interrupted", True)
            study.tell(t.number, state=TrialState.FAIL, skip_if_finished=True)
            marked.append(t.number)
    trials = study.get_trials(deepcopy=False)
    rerun = {t.user_attrs.get("rerun_of") for t in trials}
    enqueued = []
    for t in trials:
        if t.state != TrialState.FAIL or "failure_reason" in t.user_attrs or t.number in rerun:
            continue
        if not all(label in t.params for label in labels):
            continue  # stopped before its design was drawn: nothing was lost
        study.enqueue_trial({k: t.params[k] for k in labels}, user_attrs={"rerun_of": t.number})
        enqueued.append(t.number)
    return {"marked_failed": marked, "enqueued": enqueued}
