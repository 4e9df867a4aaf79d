"""Parquet chunks of a sweep: ``<out>/sweep/chunks/part-NNNNN.parquet`` plus ``<out>/sweep/manifest.json``
(and, with ``design_table: true``, ``<out>/sweep/designs/part-NNNNN.parquet``).

The columns go from the evaluator's output into Arrow with one gather each (``arrow_tables``: the
strided outputs of a speed become one contiguous column, cast to ``precision`` in the same pass)
and no further copy (``pa.Array.from_buffers`` on the numpy buffer; no pandas in the workers).
Options of the ``sweep`` block: ``precision: float32`` halves the float columns (each value then
carries a relative rounding error of at most ``FLOAT32_RTOL``, stated in the summary);
``compression: none`` skips snappy (the disk, not the CPU, then bounds the sweep);
``design_table: true`` keeps the values of a design (its variables, objective, understeer
gradient, equivalent wheelbase, feasibility: one per design and radius) in a side table instead of
repeating them on every speed's row.

Chunk k holds designs ``[k * chunk_size, min(n_designs, (k + 1) * chunk_size))``, every row
of them. Each file is written to a temporary name (by the local worker that encoded it, else by the
calling process), fsynced once and renamed (``ChunkStore.adopt``, ``optim.runtime._output.atomic_write``),
so a file that exists is complete: after kill -9 a resumed sweep keeps every chunk file it finds
(checked against its expected row count) and computes only the others - no row is lost or
written twice. The manifest records what the chunks were made from (a fingerprint of the study's
sweep inputs), so ``--resume`` refuses chunks of a different sweep; ``chunks.sha256`` records
each chunk's sha256 as it is written, and a resumed sweep keeps only chunks whose hash matches.
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from optim.runtime import _nofollow as nofollow
from optim.runtime._output import atomic_write, write_json
from optim.sweep._model import PER_DESIGN, PER_SPEED

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import IO

    from numpy.typing import ArrayLike

    from optim.sweep._model import SweepModel

# a chunk's Parquet bytes: the row table's, or (rows, side table) with a side table
Blob = bytes | tuple[bytes, bytes]
Columns = dict[str, np.ndarray]

MANIFEST = "manifest.json"
FLOAT32_RTOL = 2.0 ** -24  # float32 rounding of a float64 value, relative (normal range)
LEDGER = "chunks.sha256"  # beside chunks/ (Parquet only): "<sha256>  chunks/part-NNNNN.parquet" per file written


def encode(table: pa.Table, compression: str = "snappy") -> bytes:
    """Parquet bytes of a chunk (no dictionary encoding: sweep columns are mostly unique floats).

    Column statistics (min/max) only for ``design_index``, the one column by which a reader can skip
    chunks (each chunk holds a range of designs at every speed); the others cost a fifth of the encoding."""
    buf = io.BytesIO()
    _write(table, buf, compression)
    return buf.getvalue()


WRITE_BATCH = 65536  # rows per batch of the Parquet writer (its default 1024 costs a fifth of the encoding)


def _write(table: pa.Table, sink: IO[bytes] | _HashingFile, compression: str) -> None:
    """``table`` as Parquet into ``sink``: the one encoding of every chunk (see ``encode``)."""
    pq.write_table(table, sink, compression=None if compression == "none" else compression, use_dictionary=False,
                   write_statistics=["design_index"], write_batch_size=WRITE_BATCH)


def _column(values: np.ndarray) -> pa.Array:
    """An Arrow array on the numpy buffer itself (contiguous, 1-d), bools bit-packed."""
    if values.dtype == np.bool_:
        return pa.Array.from_buffers(pa.bool_(), values.size, [None, pa.py_buffer(np.packbits(values, bitorder="little"))])
    kind = {np.dtype(np.float64): pa.float64(), np.dtype(np.float32): pa.float32(), np.dtype(np.int64): pa.int64()}[values.dtype]
    return pa.Array.from_buffers(kind, values.size, [None, pa.py_buffer(np.ascontiguousarray(values))])


def output_columns(model: SweepModel, Y: np.ndarray, precision: str = "float64",
                   design_table: bool = False) -> tuple[Columns, Columns, np.ndarray]:
    """(per-row columns, per-design columns, feasible per design x value) from the evaluator's output
    ``Y`` (n x n_values x ny) with numpy: ``optim.sweep._columns.ColumnWriter.columns``'s result."""

    ns = len(model.speeds)
    real = np.float32 if precision == "float32" else np.float64

    def per_speed(name: str, row: int = 0) -> np.ndarray:
        s, rows, _ = model.layout[name]
        return np.ascontiguousarray(Y[:, :, s + row: s + row + rows * ns: rows], dtype=real).reshape(-1)

    sm = model.layout["stability_margin"][0]
    margin = Y[:, :, sm:sm + ns]
    s, ng, _ = model.layout["constraints"]
    g = Y[:, :, s:s + ng]
    feasible = np.all((g >= model.lower) & (g <= model.upper), axis=2) & np.all(margin > 0, axis=2)  # n x nv
    rows = {name: per_speed(name) for name in PER_SPEED if name in model.layout}
    for i, axle in enumerate(model.axles):
        rows[f"wear_{axle}"] = per_speed("wear", i)
    rows["steady_state"] = (margin > 0).reshape(-1)
    side: Columns = {}
    for name in PER_DESIGN:
        values = np.ascontiguousarray(Y[:, :, model.layout[name][0]], dtype=real).reshape(-1)
        if design_table:
            side[name] = values
        else:
            rows[name] = np.repeat(values, ns)
    return rows, side, feasible.reshape(-1)


def arrow_tables(model: SweepModel, start: int, D: ArrayLike, Y: np.ndarray | None = None, precision: str = "float64",
                 design_table: bool = False, outputs: tuple[Columns, Columns, np.ndarray] | None = None,
                 ) -> tuple[pa.Table, pa.Table | None]:
    """(rows, designs): the chunk's row table (one row per design x value x speed, design-major, speeds
    fastest) and, with ``design_table``, the per-design table (one row per design x value), else None.

    The output columns come from ``outputs`` (``ColumnWriter.columns``'s triple, the compiled route)
    or else from ``Y``, the evaluator's output (n x n_values x ny). Column names and units are
    ``model.columns()``'s.
    """

    Da = np.asarray(D, float)
    n, nv, ns = len(Da), len(model.values), len(model.speeds)
    real = np.float32 if precision == "float32" else np.float64
    per_row = nv * ns
    if outputs is None:
        if Y is None:
            raise ValueError("arrow_tables needs the evaluator's output Y or the column writer's outputs")
        outputs = output_columns(model, Y, precision, design_table)
    out_rows, out_side, feasible = outputs

    def design_level(values: np.ndarray, reps: int) -> np.ndarray:  # one value per design (x value), repeated on its rows when there is no side table
        return values.reshape(-1) if reps == 1 else np.repeat(values.reshape(-1), reps)

    index = np.arange(start, start + n, dtype=np.int64)
    rows = {"design_index": np.repeat(index, per_row)}
    side = {"design_index": np.repeat(index, nv)}  # the side table's columns, used with design_table only
    target = side if design_table else rows
    for j, label in enumerate(model.variables):
        target[label] = design_level(np.ascontiguousarray(Da[:, j], dtype=real), nv if design_table else per_row)
    if model.value_column:
        vals = np.asarray(model.values, real)
        rows[model.value_column] = np.tile(np.repeat(vals, ns), n)
        if design_table:
            side[model.value_column] = np.tile(vals, n)
    rows["speed"] = np.tile(np.asarray(model.speeds, real), n * nv)
    rows.update({k: v for k, v in out_rows.items() if k not in PER_DESIGN})
    for name in PER_DESIGN:
        target[name] = out_side[name] if design_table else out_rows[name]
    target["feasible"] = design_level(feasible, 1 if design_table else ns)
    units = model.units()

    def table(cols: Columns) -> pa.Table:  # no column has nulls: not nullable, so Parquet writes no definition levels
        arrays = [_column(v) for v in cols.values()]
        schema = pa.schema([pa.field(c, a.type, nullable=False) for c, a in zip(cols, arrays)],
                           metadata={"units": json.dumps({c: units[c] for c in cols})})
        return pa.Table.from_arrays(arrays, schema=schema)

    return table(rows), (table(side) if design_table else None)


class _HashingFile:
    """A binary file that hashes what goes through it (sha256), for ``pq.write_table``."""

    def __init__(self, fh: IO[bytes]) -> None:
        self.fh, self.sha, self.size, self.closed = fh, hashlib.sha256(), 0, False

    def write(self, data: bytes) -> int:
        self.sha.update(data)
        self.size += self.fh.write(data)
        return len(data)

    def tell(self) -> int:
        return self.size

    def flush(self) -> None:
        self.fh.flush()


_STAGED_TMP = re.compile(r"\.part-\d{5,}\.parquet\.\d+\.tmp")  # write_staged's temporary names


def write_staged(paths: Sequence[Path | str], tables: Sequence[pa.Table], compression: str = "snappy") -> list[tuple[str, str]]:
    """Encode each table (as ``encode``) straight into a temporary file beside its final path, hashing it on
    the way; returns (temporary path, sha256) per file. Not fsynced: ``ChunkStore.adopt`` does that and
    renames it. Run by local workers, so a chunk's bytes go from the encoder to the page cache once."""
    out = []
    for path, table in zip(paths, tables):
        tmp = Path(path).parent / f".{Path(path).name}.{os.getpid()}.tmp"  # removed by ChunkStore.open if left behind
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)  # a leftover of this pid; then created afresh, never through a link
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
        with os.fdopen(fd, "wb") as fh:
            sink = _HashingFile(fh)
            _write(table, sink, compression)
        out.append((str(tmp), sink.sha.hexdigest()))
    return out


class ChunkStore:
    def __init__(self, folder: Path, n_designs: int, chunk_size: int, rows_per_design: int, fingerprint: str,
                 designs_per_design: int = 0) -> None:
        self.folder = Path(folder)
        self.chunks = self.folder / "chunks"
        self.designs = self.folder / "designs"  # the side table (designs_per_design rows per design), if any
        self.n_designs, self.chunk_size, self.rows_per_design = n_designs, chunk_size, rows_per_design
        self.designs_per_design = designs_per_design
        self.fingerprint = fingerprint
        self.hashes: dict[str, str] = {}  # chunk file name -> sha256 recorded when it was written

    @property
    def n_chunks(self) -> int:
        return -(-self.n_designs // self.chunk_size)

    def bounds(self, k: int) -> tuple[int, int]:
        """Design indices [start, stop) of chunk k."""
        return k * self.chunk_size, min(self.n_designs, (k + 1) * self.chunk_size)

    def path(self, k: int) -> Path:
        return self.chunks / f"part-{k:05d}.parquet"

    def design_path(self, k: int) -> Path:
        return self.designs / f"part-{k:05d}.parquet"

    def expected_rows(self, k: int) -> int:
        a, b = self.bounds(k)
        return (b - a) * self.rows_per_design

    def manifest(self) -> dict:
        return {"fingerprint": self.fingerprint, "n_designs": self.n_designs, "chunk_size": self.chunk_size,
                "n_chunks": self.n_chunks, "rows_per_design": self.rows_per_design,
                "rows": self.n_designs * self.rows_per_design, "files": "chunks/part-NNNNN.parquet",
                **({"design_files": "designs/part-NNNNN.parquet", "design_rows_per_design": self.designs_per_design}
                   if self.designs_per_design else {})}

    def open(self, resume: bool) -> list[int]:
        """Prepare the folder; return the chunks still to compute.

        Without ``resume`` earlier chunks are removed. With it the manifest must match
        (else ``ValueError``), and complete chunk files are kept.
        """
        for p in (self.folder, self.chunks, self.designs, self.folder / MANIFEST, self.folder / LEDGER):
            nofollow.check(p)  # a link on the way refuses the run, naming it: never written or cleaned through
        for p in (self.chunks, self.designs):
            nofollow.refuse_links(p)
        old = self.folder / MANIFEST
        if resume and old.exists():
            have = json.loads(old.read_text())
            if have.get("fingerprint") != self.fingerprint:
                raise ValueError(f"{self.folder}: the chunks there come from a different sweep "
                                 "(study, variables or sweep block changed); run without --resume to start over")
        elif self.folder.exists():
            for p in (self.chunks, self.designs, old, self.folder / LEDGER):
                nofollow.remove_tree(p)
        nofollow.make_dir(self.chunks)
        if self.designs_per_design:
            nofollow.make_dir(self.designs)
        for folder in (self.chunks, self.designs):  # writes cut short by kill -9: only write_staged's own names
            for name in (os.listdir(folder) if folder.is_dir() else ()):
                if _STAGED_TMP.fullmatch(name) and (folder / name).is_file() and not (folder / name).is_symlink():
                    (folder / name).unlink()
        self.hashes = self._read_ledger()
        write_json(old, self.manifest())
        return [k for k in range(self.n_chunks) if not self.complete(k)]

    def _read_ledger(self) -> dict[str, str]:
        ledger = self.folder / LEDGER
        if ledger.is_symlink() or not ledger.is_file():
            return {}
        out = {}
        for line in ledger.read_text(encoding="ascii", errors="replace").splitlines():
            parts = line.split()
            if len(parts) == 2 and len(parts[0]) == 64:  # a torn last line (kill -9 mid-write) is skipped
                out[parts[1]] = parts[0]
        return out

    def complete(self, k: int) -> bool:
        a, b = self.bounds(k)
        files = [(self.path(k), self.expected_rows(k))]
        if self.designs_per_design:  # the side table first: it is written before the rows
            files.insert(0, (self.design_path(k), (b - a) * self.designs_per_design))
        for p, expected in files:
            if p.is_symlink() or not p.is_file() or self._key(p) not in self.hashes:
                return False
            try:
                if pq.read_metadata(p).num_rows != expected:
                    return False
            except (OSError, pa.ArrowException):
                return False
            if hashlib.sha256(p.read_bytes()).hexdigest() != self.hashes[self._key(p)]:
                return False  # not the very file this sweep wrote
        return True

    def _key(self, path: Path) -> str:
        return path.relative_to(self.folder).as_posix()

    def _record(self, path: Path, digest: str) -> None:
        """Append the sha256 of a file just written (after it: a kill in between loses that chunk only).

        Not fsynced: the file it names is durable before the line is written, so a line lost with the
        page cache only makes a resumed sweep compute that chunk again (one fsync per chunk file)."""
        fd = os.open(self.folder / LEDGER, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
        with os.fdopen(fd, "a", encoding="ascii") as fh:
            fh.write(f"{digest}  {self._key(path)}\n")
        self.hashes[self._key(path)] = digest

    def paths(self, k: int) -> list[Path]:
        """Chunk k's files in the order of ``encode``'s output: the rows, then the side table (if any)."""
        return [self.path(k)] + ([self.design_path(k)] if self.designs_per_design else [])

    def _checks(self, k: int, items: list) -> list:
        """(item, expected rows, final path) per file of chunk k, the side table first (a chunk whose rows exist
        is then complete)."""
        a, b = self.bounds(k)
        if len(items) != len(self.paths(k)):
            raise ValueError(f"chunk {k}: {len(items)} files, expected {len(self.paths(k))}")
        checks = [(items[0], self.expected_rows(k), self.path(k))]
        if self.designs_per_design:
            checks.insert(0, (items[1], (b - a) * self.designs_per_design, self.design_path(k)))
        return checks

    def write(self, k: int, data: Blob) -> None:
        """Store chunk k from its Parquet bytes (``encode``; with a side table, the pair (rows, designs)).

        Each file is written once, fsynced once and renamed (``atomic_write``); the side table goes
        first, so a chunk whose rows exist is complete. Row counts are checked from the footers; each
        file's sha256 is recorded in ``chunks.sha256``.
        """
        checks = self._checks(k, list(data) if isinstance(data, tuple) else [data])
        for blob, expected, _path in checks:
            n = pq.read_metadata(pa.BufferReader(blob)).num_rows
            if n != expected:
                raise ValueError(f"chunk {k}: {n} rows, expected {expected}")
        for blob, _, path in checks:
            atomic_write(path, blob)
            self._record(path, hashlib.sha256(blob).hexdigest())

    def adopt(self, k: int, files: Sequence[tuple[str, str]]) -> None:
        """Store chunk k from files a worker wrote beside their final paths (``write_staged``: (temporary
        path, sha256) per file of ``paths(k)``): each is checked by its footer's row count, fsynced once
        and renamed, the side table first, and its sha256 recorded. Nothing is copied through this process."""
        checks = self._checks(k, list(files))
        try:
            for (tmp, _), expected, final in checks:
                if Path(tmp).parent != final.parent or not Path(tmp).name.startswith(f".{final.name}."):
                    raise ValueError(f"chunk {k}: {tmp} is not a temporary file of {final.name}")
                n = pq.read_metadata(tmp).num_rows
                if n != expected:
                    raise ValueError(f"chunk {k}: {n} rows, expected {expected}")
            for (tmp, digest), _, path in checks:
                fd = os.open(tmp, os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
                os.replace(tmp, path)
                self._record(path, digest)
        finally:
            for tmp, _ in files:
                Path(tmp).unlink(missing_ok=True)

    def bytes(self) -> int:
        """Bytes of every chunk file (rows and side table)."""
        return sum(p.stat().st_size for folder in (self.chunks, self.designs) if folder.exists()
                   for p in folder.glob("part-*.parquet"))

    def done(self) -> list[int]:
        return [k for k in range(self.n_chunks) if self.path(k).exists()]

    def read(self, columns: list[str] | None = None, filters: list[tuple] | None = None) -> pa.Table:
        """All chunks as one table (optionally only some columns / rows)."""
        files = [str(self.path(k)) for k in self.done()]
        return pq.ParquetDataset(files, filters=filters).read(columns=columns)

    def read_designs(self, columns: list[str] | None = None) -> pa.Table:
        """The side table of every chunk (``design_table: true``)."""
        files = [str(self.design_path(k)) for k in self.done()]
        return pq.ParquetDataset(files).read(columns=columns)
