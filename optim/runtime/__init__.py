"""How a run is carried out, not what it computes: the machinery under ``optim.pipeline`` and ``optim.rundir``.

- ``_options``: ``RunOptions``, the command line's flags, typed;
- ``_caches``: ``Caches``, the run's owner of problem graphs, problems and IPOPT solvers;
- ``_fingerprint``: what a run and its stored work (search trials, sweep chunks) were computed from;
- ``_output``: atomic writes, JSON of plain SI values, provenance;
- ``_nofollow``: writes and deletes under a run folder only along real folders, never through a link;
- ``_procs``: worker processes that never outlive the run that started them;
- ``_progress``: the long stages' progress on stderr;
- ``_deadline``: the long stages' time limits.

Its modules are private; the names below are re-exported, imported on first use.
"""
from __future__ import annotations

from optim import _exported

_API = {
    "RunOptions": "optim.runtime._options",
    "Caches": "optim.runtime._caches",
    "fingerprint": "optim.runtime._fingerprint",
    "run_fingerprint": "optim.runtime._fingerprint",
    "atomic_write": "optim.runtime._output",
    "write_json": "optim.runtime._output",
    "provenance": "optim.runtime._output",
    "LinkError": "optim.runtime._nofollow",
    "guard": "optim.runtime._nofollow",
    "die_with_parent": "optim.runtime._procs",
    "bar": "optim.runtime._progress",
    "Deadline": "optim.runtime._deadline",
    "Stopped": "optim.runtime._deadline",
}
__all__ = list(_API)


def __getattr__(name: str) -> object:
    return _exported(__name__, _API, name)
