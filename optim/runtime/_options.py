"""How a run is carried out (not what it computes): the command line's flags, typed, in one object."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RunOptions:
    """``--seed``, ``--resume``, ``--workers``, ``--storage``, ``--scheduler`` of ``python -m optim.run``.

    ``seed``: the search's optuna samplers and multistart, and the Pareto search (over the block's own
    seed); ``resume``: keep the finished work of an interrupted run of the same study (sweep chunks,
    search trials); ``workers``: parallel processes (sweeps: default one per core, 0 = in-process;
    the search: default 1); ``storage``: optuna storage URL of the search (default: a journal file in
    the run folder); ``scheduler``: a Dask scheduler address for the sweep's chunks; ``figures``:
    draw the figures (``--no-figures``: none, the report without image links); ``progress``:
    progress bars on the terminal; ``force``: replace a run of another study in the output folder.
    """

    seed: int | None = None
    resume: bool = False
    workers: int | None = None
    storage: str | None = None
    scheduler: str | None = None
    figures: bool = True
    progress: bool = True
    force: bool = False
