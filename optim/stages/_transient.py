"""Stage ``transient``: the adapter the registry loads; the feature is ``optim.analyses.transient``."""
from __future__ import annotations

from optim.analyses.transient._stage import BLOCK, KEY, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "applies", "check", "run"]
