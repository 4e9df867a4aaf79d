"""Run a sweep: chunks of designs as tasks on a local process pool (default) or a Dask cluster.

Local workers compute, encode and write each chunk beside its final name (``chunk_files``); the
calling process checks, fsyncs and renames it (``ChunkStore.adopt``), so a chunk's bytes never pass
through it. Dask workers return the encoded bytes (``chunk_parquet``) and the calling process writes
them, so a cluster needs no shared file system. Either way each file has one writer.
"""
from __future__ import annotations

import ctypes
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, ThreadPoolExecutor, wait
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np
import pyarrow as pa

from optim.runtime._deadline import Deadline, Stopped
from optim.runtime._fingerprint import digest
from optim.runtime._procs import die_with_parent
from optim.runtime._progress import bar as progress_bar
from optim.sweep import _worker as worker
from optim.sweep._columns import ColumnWriter
from optim.sweep._model import SweepModel
from optim.sweep._sampling import samples
from optim.sweep._store import FLOAT32_RTOL, ChunkStore, arrow_tables, encode, write_staged

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    from concurrent.futures import Future
    from pathlib import Path

    from distributed import Client
    from numpy.typing import ArrayLike

    from optim.runtime._progress import Bar
    from optim.study import Study
    from optim.sweep._spec import SweepSpec
    from optim.sweep._store import Blob


class ChunkFormat(TypedDict):
    """How a chunk's rows are stored (the sweep block's keys of the same names)."""

    precision: str
    compression: str
    design_table: bool


def worker_init() -> None:
    """Initialiser of a local pool worker: it dies with its parent, holds its one state
    (``optim.sweep._worker``), and (glibc) keeps freed chunk-sized buffers in its heap: a chunk's
    columns are then not mapped and page-faulted afresh each time, which otherwise costs about as much
    as computing them."""
    die_with_parent()
    worker.state()
    if sys.platform.startswith("linux"):

        try:
            libc = ctypes.CDLL("libc.so.6")
            libc.mallopt(-3, 32 << 20)  # M_MMAP_THRESHOLD: the most glibc allows; fixed, no longer adapted
            libc.mallopt(-1, 1 << 30)  # M_TRIM_THRESHOLD: keep up to 1 GiB of free heap
        except (OSError, AttributeError):
            pass


def chunk_tables(model: SweepModel, start: int, D: ArrayLike, precision: str = "float64",
                 design_table: bool = False) -> tuple[pa.Table, pa.Table | None]:
    """The rows of designs D (global indices from ``start``) as Arrow tables: (rows, side table or None).

    Compiled route: the outputs go straight into the columns (``optim.sweep._columns``); else
    casadi's map and ``store.output_columns``."""
    key = (model.function, model.backend, tuple(model.values))
    cached = worker.state().models.get(key, lambda: model)  # its evaluator built once per process
    Da = np.asarray(D, float)
    writer = column_writer(cached)
    if writer is not None:
        return arrow_tables(cached, start, Da, precision=precision, design_table=design_table,
                            outputs=writer.columns(Da, precision, design_table))
    Y = np.stack([cached.evaluate(Da, v) for v in cached.values], axis=1)  # n x n_values x ny
    return arrow_tables(cached, start, Da, Y, precision, design_table)


def column_writer(model: SweepModel) -> ColumnWriter | None:
    """The model's ``ColumnWriter`` (compiled route, built once per process), or None (backend casadi)."""
    if model.resolved_backend() != "c":
        return None
    return worker.state().writers.get((model.function, tuple(model.values)), lambda: ColumnWriter(model))


def chunk_table(model: SweepModel, start: int, D: ArrayLike) -> pa.Table:
    """The rows of designs D (global indices from ``start``) as one Arrow table (every column on every row)."""
    return chunk_tables(model, start, D)[0]


def chunk_parquet(model: SweepModel, start: int, D: ArrayLike, precision: str = "float64", compression: str = "snappy",
                  design_table: bool = False) -> Blob:
    """The task a worker runs: the chunk's rows (and side table), encoded as Parquet (the caller only writes)."""
    rows, designs = chunk_tables(model, start, D, precision, design_table)
    if designs is None:
        return encode(rows, compression)
    return encode(rows, compression), encode(designs, compression)


def chunk_files(model: SweepModel, start: int, D: ArrayLike, paths: Sequence[Path | str], precision: str = "float64",
                compression: str = "snappy", design_table: bool = False) -> list[tuple[str, str]]:
    """The task a local worker runs: the chunk encoded and written beside its final ``paths`` (the caller
    checks, fsyncs and renames them: ``ChunkStore.adopt``); returns (temporary path, sha256) per file."""
    rows, designs = chunk_tables(model, start, D, precision, design_table)
    return write_staged(paths, [rows] + ([designs] if designs is not None else []), compression)


def sweep_designs(study: Study, spec: SweepSpec) -> np.ndarray:
    bounds = [v.bounds for v in study.variables]
    return samples(spec.method, bounds, spec.points, spec.levels, spec.seed)


def sweep_model(study: Study, spec: SweepSpec) -> SweepModel:
    return SweepModel.from_study(study, spec.radii or None, spec.backend)


def run_sweep(study: Study, spec: SweepSpec, folder: Path, run_fingerprint: str, resume: bool = False,
              workers: int | None = None, scheduler: str | None = None, progress: bool = True,
              clock: Callable[[], float] | None = None) -> tuple[dict[str, Any], ChunkStore, np.ndarray, SweepModel]:
    """Compute (or finish) the sweep of ``study`` into ``folder``.

    ``spec.timeout_s``: no chunk starts after that long (on ``clock``, default ``optim.runtime._deadline.now``),
    but one is always computed; the chunks done stand and the summary's ``stopped`` says how many
    rows they hold (``--resume`` computes the rest).

    ``run_fingerprint`` (``optim.runtime._fingerprint``) names what the rows were made from: ``resume``
    keeps chunks only of the same fingerprint and the same column layout.

    Returns ``(summary, store, designs, model)``: the summary dict (counts, SI values, times)
    for results.json, the ``ChunkStore``, the designs (n_designs x n_variables) and the model.
    ``workers`` 0 or 1 computes in this process; ``scheduler`` (a Dask address) wins over it.
    """
    D = sweep_designs(study, spec)
    model = sweep_model(study, spec)
    per_design = len(model.values) * len(model.speeds)
    fp = digest({"run": run_fingerprint, "columns": model.columns()})
    fmt = ChunkFormat(precision=spec.precision, compression=spec.compression, design_table=spec.design_table)
    store = ChunkStore(folder, len(D), spec.chunk_size, per_design, fp, len(model.values) if fmt["design_table"] else 0)
    todo = store.open(resume)
    if todo and not scheduler:
        column_writer(model)  # compile (or load) once here, so local workers find the library cached
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    total = store.n_designs * per_design
    done_rows = total - sum(store.expected_rows(k) for k in todo)
    bar = progress_bar(total=total, initial=done_rows, unit="row", unit_scale=True, desc="sweep", disable=not progress,
               mininterval=0.5)
    start = time.perf_counter()
    deadline = Deadline(spec.timeout_s, clock)
    made: list[int] = []  # chunks computed by this run, as they are stored
    try:
        if scheduler:
            executor = "dask"
            _run_dask(scheduler, model, store, D, todo, bar, fmt, deadline, made)
        elif workers <= 1 or len(todo) <= 1:
            executor = "in-process"
            for k in todo:
                if made and deadline.passed():
                    break
                a, b = store.bounds(k)
                store.adopt(k, chunk_files(model, a, D[a:b], store.paths(k), **fmt))
                made.append(k)
                bar.update(store.expected_rows(k))
        else:
            executor = f"process pool ({workers} workers)"
            _run_pool(workers, model, store, D, todo, bar, fmt, deadline, made)
    finally:
        bar.close()
    wall = time.perf_counter() - start
    computed = sum(store.expected_rows(k) for k in made)
    stored = set(made)
    left = sum(store.expected_rows(k) for k in todo if k not in stored)
    return {
        "method": spec.method,
        "n_designs": store.n_designs,
        "n_rows": total,
        "rows_per_design": per_design,
        "values": model.values,
        "value_column": model.value_column,
        "speeds": model.speeds,
        "chunk_size": store.chunk_size,
        "n_chunks": store.n_chunks,
        "chunks_resumed": store.n_chunks - len(todo),
        "chunks_computed": len(made),
        "backend": model.resolved_backend(),
        "executor": executor,
        "wall_time": wall,
        "rows_per_second": computed / wall if wall > 0 and computed else None,
        "columns": model.columns(),
        "files": "sweep/chunks/part-NNNNN.parquet",
        **({"design_files": "sweep/designs/part-NNNNN.parquet"} if fmt["design_table"] else {}),
        "precision": fmt["precision"],
        "float_rtol": FLOAT32_RTOL if fmt["precision"] == "float32" else 0.0,  # of every stored float against float64
        "compression": fmt["compression"],
        "bytes": store.bytes(),
        **({"stopped": Stopped(spec.timeout_s, total - left, total, "rows")} if left else {}),
    }, store, D, model


def _run_pool(workers: int, model: SweepModel, store: ChunkStore, D: np.ndarray, todo: list[int], bar: Bar,
              fmt: ChunkFormat, deadline: Deadline, made: list[int]) -> None:
    """Chunks on a process pool; a thread writes them (write, fsync, rename), so the disk's waits overlap
    the computing and this loop keeps every worker busy. At most ``2 * workers`` chunks are in flight
    and ``workers`` wait for the disk: memory stays a few chunks. Past the ``deadline`` no chunk is
    submitted; those in flight are finished and stored."""
    pending: dict[Future[list[tuple[str, str]]], int] = {}
    queue = list(todo)
    writes: list[Future[None]] = []

    def write(k: int, files: list[tuple[str, str]]) -> None:
        store.adopt(k, files)
        made.append(k)
        bar.update(store.expected_rows(k))

    with ProcessPoolExecutor(workers, initializer=worker_init) as pool, ThreadPoolExecutor(1) as disk:
        while queue or pending:
            if queue and len(queue) < len(todo) and deadline.passed():
                queue = []
            while queue and len(pending) < 2 * workers:
                k = queue.pop(0)
                a, b = store.bounds(k)
                pending[pool.submit(chunk_files, model, a, D[a:b], store.paths(k), **fmt)] = k
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                writes.append(disk.submit(write, pending.pop(fut), fut.result()))
            while len(writes) > workers or (writes and writes[0].done()):
                writes.pop(0).result()  # raises a failed write here
        for w in writes:
            w.result()


WORKER_WAIT = 60.0  # s: how long a run waits for the cluster's first worker

# Runs on each worker with nothing but the standard library, so that a worker without the engine can
# answer too (a function of optim would fail to unpickle there, with an error that names nothing).
_HAS_ENGINE = "__import__('importlib.util').util.find_spec('optim') is not None"


def _check_workers(client: Client, address: str) -> None:
    """One line naming what is wrong: no worker joined, or a worker cannot import the engine."""
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT)
    except TimeoutError:
        raise ValueError(f"no Dask worker joined the scheduler at {address} within {WORKER_WAIT:g} s "
                         f"(start one: dask worker {address})") from None
    has = client.run(eval, _HAS_ENGINE)
    missing = sorted(w for w, ok in has.items() if not ok)
    if missing:
        raise ValueError(f"Dask worker(s) {', '.join(missing)} cannot import optim: install the package on every "
                         "worker (pip install -c constraints.txt -e '.[dask]' in the repository), then restart them")


def _run_dask(address: str, model: SweepModel, store: ChunkStore, D: np.ndarray, todo: list[int], bar: Bar,
              fmt: ChunkFormat, deadline: Deadline, made: list[int]) -> None:
    try:
        from distributed import Client, as_completed  # dask is an optional dependency (pip install .[dask]): loaded only for --scheduler
    except ImportError:
        raise ValueError("--scheduler needs dask.distributed (pip install 'dask[distributed]')") from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    with client:
        _check_workers(client, address)
        remote_model = client.scatter(model, broadcast=True)
        futures = {}
        for k in todo:
            a, b = store.bounds(k)
            futures[client.submit(chunk_parquet, remote_model, a, D[a:b], pure=False, **fmt)] = k
        for fut in as_completed(futures):
            k = futures[fut]
            store.write(k, fut.result())
            made.append(k)
            bar.update(store.expected_rows(k))
            fut.release()
            if deadline.passed():  # the chunks not yet finished are dropped (a rerun with --resume computes them)
                rest = [f for f in futures if not f.done()]
                client.cancel(rest)
                break
