"""Stage ``sensitivity``: the adapter the registry loads; the feature is ``optim.analyses.sensitivity``."""
from __future__ import annotations

from optim.analyses.sensitivity._stage import BLOCK, KEY, RESUMABLE, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "RESUMABLE", "SECTION", "applies", "check", "run"]
