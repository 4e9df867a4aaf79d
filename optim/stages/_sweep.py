"""Stage ``sweep``: the adapter the registry loads; the feature is ``optim.sweep`` (its stage ``optim.sweep._stage``)."""
from __future__ import annotations

from optim.sweep._stage import BLOCK, KEY, RESUMABLE, SECTION, applies, check, run

__all__ = ["BLOCK", "KEY", "RESUMABLE", "SECTION", "applies", "check", "run"]
