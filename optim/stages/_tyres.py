"""Stage ``tyres``: the adapter the registry loads; the feature is ``optim.analyses.tyres``."""
from __future__ import annotations

from optim.analyses.tyres._stage import BLOCK, KEY, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "applies", "check", "run"]
