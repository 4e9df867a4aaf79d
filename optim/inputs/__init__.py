"""Reading what a user gives, bounded, with every problem as one line: the edge where bad input stops.

- ``_safe_yaml``: a study file read safely (bounded size, depth and counts, YAML 1.2 core schema, no
  aliases), with the line of every key;
- ``_tyre_files``: a study's tyre property files (.tir), with their sha256;
- ``_limits``: the memory a study will need, estimated from its counts before any work starts, against
  what the machine has;
- ``_errors``: ``StudyError``, the one error type users see (a list of one-line messages, exit 2).

Its modules are private; the names below are re-exported, imported on first use.
"""
from __future__ import annotations

from optim import _exported

_API = {
    "StudyError": "optim.inputs._errors",
    "key_path": "optim.inputs._errors",
    "load_yaml": "optim.inputs._safe_yaml",
    "read_text": "optim.inputs._safe_yaml",
    "load_tyre": "optim.inputs._tyre_files",
    "estimates": "optim.inputs._limits",
}
__all__ = list(_API)


def __getattr__(name: str) -> object:
    return _exported(__name__, _API, name)
