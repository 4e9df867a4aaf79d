"""Writing results: atomic files, JSON of plain SI values, provenance."""
from __future__ import annotations

import json
import math
import os
import platform
import subprocess
import tempfile
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

from optim.runtime import _nofollow as nofollow

if TYPE_CHECKING:
    from optim.study import Study

PACKAGES = ("casadi", "numpy", "scipy", "pyyaml", "pydantic", "matplotlib", "optuna", "cvxpy", "pyarrow", "SALib", "dask")


# keys where infinity is an answer ("none": no critical speed, an unbounded constraint), written as null
INFINITE_MEANS_NONE = frozenset({"critical_speed", "characteristic_speed", "upper", "lower"})
# keys where NaN marks "no answer" for one sample (a failed trial, a grid point without a steady state), written as null
NAN_MEANS_NO_ANSWER = frozenset({"value", "fun", "relative_difference", "steer_ratio", "equilibrium_residual"})


class NonFiniteOutput(ValueError):
    """A computed quantity is NaN or infinite where a number is due: never written."""

    def __init__(self, where: str, value: object) -> None:
        self.where, self.value = where, value
        super().__init__(f"{where} = {value} (non-finite)")


def _clean(obj: object, path: tuple = ()) -> object:
    """JSON-safe: numpy to Python; a non-finite float raises NonFiniteOutput naming its dotted path, except
    where it means "none" or "no answer" (the two sets above, and the grid's objective) - then null."""
    if isinstance(obj, dict):
        return {str(k): _clean(v, path + (str(k),)) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v, path + (i,)) for i, v in enumerate(obj)]
    if hasattr(obj, "tolist"):
        return _clean(obj.tolist(), path)
    if isinstance(obj, float) and not math.isfinite(obj):
        keys = [p for p in path if isinstance(p, str)]
        key = keys[-1] if keys else ""
        if (math.isinf(obj) and key in INFINITE_MEANS_NONE) or (math.isnan(obj) and (key in NAN_MEANS_NO_ANSWER or "grid" in keys)):
            return None
        raise NonFiniteOutput(".".join(map(str, path)) or "(value)", obj)
    return obj


_UMASK = os.umask(0)
os.umask(_UMASK)


def atomic_write(path: Path, data: bytes | str) -> None:
    """Write to a temporary file in the same folder, fsync, then rename over ``path``."""

    path = Path(path)
    nofollow.make_dir(path.parent)  # in a run folder: no link on the way, nor at ``path`` itself
    nofollow.check(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are ordinary files
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename is None:
            exc.filename = str(path)  # a failed write() names no file: say which one
        raise


def write_json(path: Path, obj: dict[str, Any]) -> None:
    atomic_write(path, json.dumps(_clean(obj), indent=2, allow_nan=False) + "\n")


def provenance(study: Study) -> dict:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return {
        "study_file": study.source.get("path"),
        "study_sha256": study.source.get("sha256"),
        "git_commit": _git_commit(Path(study.source.get("path") or "study").resolve().parent),  # a dict: this folder
        "python": platform.python_version(),
        "packages": versions,
    }


def _git_commit(folder: Path) -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=folder, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=folder, capture_output=True, text=True, timeout=10)
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
