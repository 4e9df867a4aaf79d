"""Stage ``search``: the adapter the registry loads; the feature is ``optim.search`` (its stage ``optim.search._stage``)."""
from __future__ import annotations

from optim.search._stage import BLOCK, KEY, RESUMABLE, SECTION, Started, applies, check, run, start

__all__ = ["BLOCK", "KEY", "RESUMABLE", "SECTION", "Started", "applies", "check", "run", "start"]
