"""The one state of a process that computes sweep chunks: the kernels its chunks reuse.

A sweep's chunks run in local pool workers (``optim.sweep._runner``, ``optim.sweep._reduce``), on Dask
workers, or in the calling process (one worker). Each chunk is a task that receives the picklable
``SweepModel``; building its evaluator, compiled column writer, fused reducer and fast pass costs far more
than a chunk, so a process builds each once and keeps its Sobol engine where its last chunk ended. All of
that lives in one ``WorkerState``, this process's only sweep state: made by a local pool's initializer
(``state``; a forked worker keeps what its parent built, such as the column writer the calling process
compiles before the pool starts), or on first use where no initializer runs (the calling process, a Dask
worker).

Each store is keyed by content (a model's serialised casadi Function and its values, the reduction's k
and heat-bin edges, a Sobol engine's dimension and seed), never by object identity: a process that
computes two sweeps of different models keeps the kernels of each apart, and of equal models builds
them once. The stores are bounded (``optim.runtime._caches.Store``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from optim.runtime._caches import Store


@dataclass
class WorkerState:
    """What a sweep process built, by content (see the module's docstring)."""

    models: Store = field(default_factory=lambda: Store(16))  # SweepModel (with its evaluator) by function, backend, values
    writers: Store = field(default_factory=lambda: Store(16))  # compiled ColumnWriter by function and values
    fused: Store = field(default_factory=lambda: Store(16))  # FusedReducer by function, values, k and heat edges
    passes: Store = field(default_factory=lambda: Store(16))  # FastPass by function and values (saturating tyres; linear: vector_pass)
    engines: Store = field(default_factory=lambda: Store(16))  # scrambled Sobol engine by (dimension, seed)


_STATE: WorkerState | None = None  # this process's (see the module's docstring): made by state() or start()


def start() -> WorkerState:
    """A fresh state for this process (a pool worker's initializer; a test's clean slate)."""
    global _STATE
    _STATE = WorkerState()
    return _STATE


def state() -> WorkerState:
    """This process's state, made on first use where no initializer made it."""
    return _STATE if _STATE is not None else start()
