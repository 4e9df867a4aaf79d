"""Stage ``wear``: the adapter the registry loads; the feature is ``optim.analyses.wear``."""
from __future__ import annotations

from optim.analyses.wear._stage import BLOCK, KEY, SECTION, WearLife, WearSpec, applies, check, run

__all__ = ["BLOCK", "KEY", "SECTION", "WearLife", "WearSpec", "applies", "check", "run"]
