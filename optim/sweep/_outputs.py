"""The names of the sweep's design-function outputs (``optim.sweep._model.design_function``), apart from
the model so that the compiled loops over it (``optim.sweep._columns``) need not import the model."""
from __future__ import annotations

PER_SPEED = ("steer", "beta", "yaw_rate", "lateral_acceleration", "stability_margin", "yaw_rate_gain",
             "friction_utilisation", "residual", "existence_margin", "lift_margin")
PER_DESIGN = ("objective", "understeer_gradient", "equivalent_wheelbase")

Layout = dict[str, tuple[int, int, int]]  # output name -> (start, rows, cols) in the design function's y
