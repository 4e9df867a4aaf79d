"""Stage ``turning_circle``: the adapter the registry loads; the feature is ``optim.analyses.turning_circle``."""
from __future__ import annotations

from optim.analyses.turning_circle._stage import BLOCK, KEY, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "applies", "check", "run"]
