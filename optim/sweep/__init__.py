"""Batch design sweeps: samples of the design variables crossed with the maneuver's speeds (and radii).

- ``sampling``: the design samples (full factorial, Latin hypercube, scrambled Sobol; scipy.stats.qmc).
- ``model``: one casadi Function of the design (the same graph as the optimiser's), evaluated over
  arrays of designs - compiled to C (``compiled``) or with ``Function.map``.
- ``store``: Parquet chunks, written atomically, with a manifest; resumable.
- ``runner``: chunks as tasks on a local process pool or a Dask cluster.
"""
