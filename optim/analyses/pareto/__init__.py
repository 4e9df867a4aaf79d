"""Wear against handling: an optuna multi-objective search over the study's design variables.

- ``_spec``: the block (``pareto``, ``ParetoSpec``);
- ``_engine``: the two objectives on the study's problem graph, the search, the trials and the front;
- ``_sections``: its typed section (``ParetoSection`` and its parts);
- ``_report``: its report text, from the section's fields;
- ``_plots``: its PNG figure (matplotlib); ``_web``: its interactive figure in report.html (plotly);
- ``_stage``: the stage in front of them; ``optim.stages._pareto`` registers it.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
