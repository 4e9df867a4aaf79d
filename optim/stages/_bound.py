"""Stage ``bound``: the adapter the registry loads; the feature is ``optim.analyses.bound``."""
from __future__ import annotations

from optim.analyses.bound._stage import BLOCK, KEY, RESUMABLE, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "RESUMABLE", "SECTION", "applies", "check", "run"]
