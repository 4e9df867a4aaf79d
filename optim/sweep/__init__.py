"""Batch design sweeps: samples of the design variables crossed with the maneuver's speeds (and radii).

- ``_sampling``: the design samples (full factorial, Latin hypercube, scrambled Sobol; scipy.stats.qmc).
- ``_model``: one casadi Function of the design (the same graph as the optimiser's), evaluated over
  arrays of designs - compiled to C (``_compiled``) or with ``Function.map``.
- ``_store``: Parquet chunks, written atomically, with a manifest; resumable.
- ``_runner``: chunks as tasks on a local process pool or a Dask cluster.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
