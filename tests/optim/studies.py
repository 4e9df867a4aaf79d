"""Study files for tests: the one helper that writes a study, as text or as a dict, where a test needs a file."""
from __future__ import annotations

from pathlib import Path

import yaml


def write_study(folder: Path, study: str | dict, name: str = "s.yaml") -> Path:
    """``study`` written to ``folder/name``: text as it is (line numbers as the test wrote them), a dict as YAML
    with its keys in their order. Returns the file's path."""
    path = Path(folder) / name
    path.write_text(study if isinstance(study, str) else yaml.safe_dump(study, sort_keys=False))
    return path
