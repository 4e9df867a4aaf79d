"""The variants' verdicts under their former name: see ``optim.analyses.variants.verdicts``."""
from __future__ import annotations

from optim.analyses.variants.verdicts import (
    FAILS,
    FAIR_ONLY,
    FIXED_INPUT_ONLY,
    HOLDS,
    _optimum_lines,
    check,
    overall,
    reason,
    without_steady_state,
)

__all__ = ["FAILS", "FAIR_ONLY", "FIXED_INPUT_ONLY", "HOLDS", "_optimum_lines", "check", "overall", "reason",
           "without_steady_state"]
