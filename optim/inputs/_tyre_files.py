"""Reading a study's tyre property files (.tir): the file I/O that ``models.tyres`` leaves out.

A path is relative to the study file; a path under ``models/tyres/data/`` may
also name a shipped file. The result records the path as written and the
file's sha256 (results.json's ``vehicle.axles[i].tyre``).
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from models.tyres import MagicFormula, TirError, dimensions, parse

MAX_BYTES = 1_000_000
REPO = Path(__file__).resolve().parents[1]


def load_tyre(file: str, study_dir: Path) -> MagicFormula:
    """The Magic Formula tyre of ``file``; raises ValueError with a one-line reason."""
    candidates = [study_dir / file]
    if not Path(file).is_absolute() and Path(file).parts[:3] == ("models", "tyres", "data"):
        candidates.append(REPO / file)
    path = next((c for c in candidates if c.is_file()), None)
    if path is None:
        raise ValueError(f"cannot read tyre file '{file}' (no such file in {study_dir}"
                         + (" or the shipped tyre files" if len(candidates) > 1 else "") + ")")
    try:
        if path.stat().st_size > MAX_BYTES:
            raise ValueError(f"tyre file '{file}' is larger than {MAX_BYTES} bytes")
        data = path.read_bytes()
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read tyre file '{file}' ({exc.__class__.__name__})") from None
    try:
        coeffs, dims = parse(text), dimensions(text)
    except TirError as exc:
        raise ValueError(f"tyre file '{file}': {exc}") from None
    return MagicFormula(coeffs, file=file, sha256=hashlib.sha256(data).hexdigest(), dimensions=dims)
