"""Stage ``variants``: the adapter the registry loads; the feature is ``optim.analyses.variants``."""
from __future__ import annotations

from optim.analyses.variants._stage import (
    BASE,
    BLOCK,
    KEY,
    MODELS,
    SECTION,
    VariantsSection,
    applies,
    check,
    compare,
    describe,
    evaluate_case,
    matched_radii,
    model_of,
    modified_vehicle,
    on_model,
    optimise,
    rollover_of,
    run,
    tyre_models,
)

__all__ = ["BASE", "BLOCK", "KEY", "MODELS", "SECTION", "VariantsSection", "applies", "check", "compare", "describe",
           "evaluate_case", "matched_radii", "model_of", "modified_vehicle", "on_model", "optimise", "rollover_of", "run",
           "tyre_models"]
