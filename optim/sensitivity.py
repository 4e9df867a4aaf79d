"""The sensitivity engine under its former name: see ``optim.analyses.sensitivity.engine``."""
from __future__ import annotations

from optim.analyses.sensitivity.engine import (
    AXLE_GROUPS,
    CHUNK,
    UNITS,
    Model,
    NoSteadyState,
    Parameter,
    build_model,
    local,
    one_at_a_time,
    parameters,
    percent_bounds,
    sobol,
    sobol_indices,
    validate,
    vehicle_params,
)

__all__ = ["AXLE_GROUPS", "CHUNK", "UNITS", "Model", "NoSteadyState", "Parameter", "build_model", "local", "one_at_a_time",
           "parameters", "percent_bounds", "sobol", "sobol_indices", "validate", "vehicle_params"]
