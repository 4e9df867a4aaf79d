"""The variants' report text and figures under their former name: see ``optim.analyses.variants.report``."""
from __future__ import annotations

from optim.analyses.variants.report import KIND_TEXT, MODEL_TEXT, _share_of_reference, figures, markdown

__all__ = ["KIND_TEXT", "MODEL_TEXT", "_share_of_reference", "figures", "markdown"]
