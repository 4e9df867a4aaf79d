"""Stage ``abrasion_validation``: the adapter the registry loads; the feature is ``optim.analyses.abrasion_validation``."""
from __future__ import annotations

from optim.analyses.abrasion_validation._stage import BLOCK, KEY, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "applies", "check", "run"]
