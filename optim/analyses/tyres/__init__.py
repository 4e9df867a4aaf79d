"""Tyres: the linear model against the saturating tyre of the same files, side by side (no block).

- ``_engine``: per speed the steady states under both tyre models and the friction limit, the design
  re-optimised under each, a step response's settled claim under each, each model's convex bound;
- ``_sections``: its typed section (results.json ``tyres``); ``_report``: its report text;
  ``_plots``: the force-slip curves with the operating points;
- ``_stage``: the stage; ``optim.stages._tyres`` registers it.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
