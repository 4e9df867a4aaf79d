"""Stage ``pareto``: the adapter the registry loads; the feature is ``optim.analyses.pareto``."""
from __future__ import annotations

from optim.analyses.pareto._stage import BLOCK, KEY, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "applies", "check", "run"]
