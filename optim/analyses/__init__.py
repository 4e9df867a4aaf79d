"""The engine's analyses, one package per feature: its engine, its typed section, its figures (PNG and
web) and its report text, with the stage in ``optim.stages`` a thin adapter registering it.

- ``optim.analyses.bound``: the convex lower bound on the wear of any steering relation, and the gaps to it;
- ``optim.analyses.sensitivity``: local elasticities, one-at-a-time moves and Sobol indices;
- ``optim.analyses.variants``: modified vehicles under both comparisons, a verdict per tyre model;
- ``optim.analyses.pareto``: wear against handling, an optuna multi-objective search and its front;
- ``optim.analyses.transient``: the step response, each axle's wear rate and cumulative wear.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
