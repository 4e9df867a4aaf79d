"""The convex lower bound on the wear of any steering relation, and the optimum's gap to it.

- ``_engine``: the bound's convex programs (cvxpy) on a fixed path (``solve_bound``) and over a duty
  cycle's routes (``route_bound``), from the model's own casadi expressions;
- ``_saturating``: the relaxation bound that holds for saturating (Magic Formula) tyres;
- ``_spec``: the block (``bound:``, ``BoundSpec``) and its checks; ``_sections``: the typed section;
- ``_stage``: the stage; ``optim.stages._bound`` registers it; ``_report``: its report text;
- ``_plots``: its PNG figure (matplotlib); ``_web``: its interactive figure in report.html (plotly).
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
