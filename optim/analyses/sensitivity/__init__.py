"""Sensitivity of the objective and each axle's wear to the vehicle's parameters, at the study's vehicle.

- ``_engine``: the parameters, the model q -> outputs on the study's problem graph, local elasticities
  (exact derivatives), one-at-a-time moves and Sobol indices (SALib);
- ``_stage``: the stage (block ``sensitivity``, ``optim.analyses.sensitivity._spec.SensitivitySpec``), its typed section and
  report text; ``optim.stages._sensitivity`` registers it;
- ``_plots``: its PNG figures (matplotlib); ``_web``: its interactive figures in report.html (plotly).
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
