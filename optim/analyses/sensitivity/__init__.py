"""Sensitivity of the objective and each axle's wear to the vehicle's parameters, at the study's vehicle.

- ``engine``: the parameters, the model q -> outputs on the study's problem graph, local elasticities
  (exact derivatives), one-at-a-time moves and Sobol indices (SALib);
- ``stage``: the stage (block ``sensitivity``, ``optim.analyses.sensitivity.spec.SensitivitySpec``), its typed section and
  report text; ``optim.stages.sensitivity`` registers it;
- ``plots``: its PNG figures (matplotlib); ``web``: its interactive figures in report.html (plotly).

``optim.sensitivity`` re-exports the engine under its former name.
"""
