"""The step response of the seed's Fig. 2a and 5a: side slip, yaw rate, each axle's wear rate and its
cumulative wear after a step steer, with a check of the claim's worst axle.

- ``_spec``: the block (``transient``, ``TransientSpec``);
- ``_engine``: the responses at the block's speeds (``models.transient``, exact) and the claim's checks;
- ``_sections``: its typed section (``TransientSection`` and its parts);
- ``_report``: its report text, from the section's fields;
- ``_plots``: its PNG figure (matplotlib); ``_web``: its interactive figure in report.html (plotly);
- ``_stage``: the stage in front of them; ``optim.stages._transient`` registers it.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
