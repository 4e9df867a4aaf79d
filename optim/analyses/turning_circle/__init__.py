"""The turning circle and the low-speed swept path, at the study's vehicle and at the optimum.

- ``_sections``: its typed section (results.json ``turning_circle``);
- ``_report``: its report text, from the typed fields;
- ``_stage``: the stage (no block: it applies to every vehicle with a body and a steering lock);
  ``optim.stages._turning_circle`` registers it. The physics is ``models.turning``.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
