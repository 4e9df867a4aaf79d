"""Tread life in km per axle and the first tyres to replace, at the baseline and the optimum (block ``wear``).

- ``_spec``: the block (``WearSpec``: the tyres' tread and the abrasion coefficient);
- ``_engine``: each design's friction work per metre driven, and the tread-life optimum when the
  study optimises another measure; the life per axle is ``optim.core._life``'s (shared with routes);
- ``_sections``: its typed section (results.json ``wear``); ``_report``: its report text;
- ``_stage``: the stage; ``optim.stages._wear`` registers it.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
