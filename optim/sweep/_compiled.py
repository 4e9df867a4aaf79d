"""A casadi Function compiled to C (casadi's code generator + the system C compiler), called over arrays.

The generated C is casadi's own translation of the SX graph - the physics stays the casadi
model; this module only adds a loop over designs around it and loads it with ctypes (which
releases the GIL, so several threads can run slices of one block). Libraries are cached by
the hash of their generated C source (and the compiler flags) in a per-user cache folder
(``$TYREWEAR_CACHE``, else ``$XDG_CACHE_HOME/tyrewear/compiled``, else
``~/.cache/tyrewear/compiled``), so a second run of a study does not compile again.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

FLAGS = ("-O3", "-fPIC", "-shared", "-fno-semantic-interposition")
# no -ffast-math: the same IEEE arithmetic as casadi's VM; no interposition: casadi's small helpers
# (casadi_sq, casadi_fmax, ...) are inlined instead of called through the PLT (about 13 % of the time)

_DRIVER = """
/* loop over n designs: row i of D (nd values) and V[i] -> row i of Y (ny values) */
int {name}_many(const casadi_real* D, const casadi_real* V, casadi_real* Y, long long n) {{
  casadi_real w[{sz_w}];
  casadi_int iw[{sz_iw}];
  const casadi_real* arg[{sz_arg}];
  casadi_real* res[{sz_res}];
  long long i;
  for (i = 0; i < n; ++i) {{
    arg[0] = D + i * {nd};
    arg[1] = V + i;
    res[0] = Y + i * {ny};
    if ({name}(arg, res, iw, w, 0)) return 1;
  }}
  return 0;
}}
"""


def cache_folder() -> Path:
    """Where compiled models are kept (per user, across runs)."""
    if os.environ.get("TYREWEAR_CACHE"):
        return Path(os.environ["TYREWEAR_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "tyrewear" / "compiled"


def compiler() -> str | None:
    """The C compiler to use (``$CC``, gcc or cc), or None."""
    for cand in (os.environ.get("CC"), "gcc", "cc"):
        if cand and shutil.which(cand):
            return cand
    return None


def c_source(f: ca.Function) -> str:
    """casadi's C code of ``f`` (inputs: d (nd x 1), value (1 x 1); one dense output) plus the loop."""
    if f.n_in() != 2 or f.n_out() != 1 or f.nnz_in(1) != 1:
        raise ValueError("expected f(d, value) -> y")
    gen = ca.CodeGenerator(f"{f.name()}.c", {"with_header": False, "casadi_real": "double"})
    gen.add(f)
    return gen.dump() + _DRIVER.format(
        name=f.name(), sz_w=max(1, f.sz_w()), sz_iw=max(1, f.sz_iw()), sz_arg=max(1, f.sz_arg()),
        sz_res=max(1, f.sz_res()), nd=f.nnz_in(0), ny=f.nnz_out(0))


def shared_library(name: str, src: str, cache_dir: Path | None = None, flags: tuple = FLAGS,
                   libs: tuple = ("-lm",)) -> Path:
    """The shared library of C source ``src``, compiled once and cached by the hash of the source and flags."""
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler found (set CC, or use backend casadi)")
    extra = "" if (flags, libs) == (FLAGS, ("-lm",)) else " ".join(libs)  # the default's hash as before
    digest = hashlib.sha256((src + " ".join(flags) + extra).encode()).hexdigest()[:16]
    folder = Path(cache_dir or cache_folder())
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # no writable home (e.g. a locked-down service account): the temporary folder
        folder = Path(tempfile.gettempdir()) / f"tyrewear-compiled-{os.getuid() if hasattr(os, 'getuid') else 0}"
        folder.mkdir(parents=True, exist_ok=True)
    lib = folder / f"{name}-{digest}.so"
    if not lib.exists():
        # the folder is shared by every process and thread of this user (two runs at once, a Dask worker's
        # threads): each compile writes its own uniquely named source and library, then renames the library
        # into place (atomic: racing compiles give the same bytes, and a reader sees a whole library or none)
        fd, c_name = tempfile.mkstemp(prefix=f".{name}-{digest}.", suffix=".c", dir=folder)
        with os.fdopen(fd, "w") as fh:
            fh.write(src)
        c_file, tmp = Path(c_name), Path(c_name).with_suffix(".so.tmp")
        try:
            subprocess.run([cc, *flags, "-o", str(tmp), str(c_file), *libs], check=True, capture_output=True, text=True)
            os.replace(tmp, lib)
        except subprocess.CalledProcessError as exc:
            raise RuntimeError(f"C compilation failed: {exc.stderr.strip().splitlines()[-1:]}") from None
        finally:
            c_file.unlink(missing_ok=True)
            tmp.unlink(missing_ok=True)
    return lib


class CompiledFunction:
    """``f(d, value) -> y`` as a shared library; ``__call__(D, V)`` evaluates n designs at once."""

    def __init__(self, f: ca.Function, cache_dir: Path | None = None, source: str | None = None,
                 name: str | None = None) -> None:
        """``source``, ``name``: a larger library that holds ``c_source(f)`` (its ``{f.name()}_many`` loop),
        compiled and cached under ``name``: one compile for several loops over the same model."""
        lib = shared_library(name or f.name(), source or c_source(f), cache_dir)
        self.path = lib
        self.nd, self.ny = f.nnz_in(0), f.nnz_out(0)
        self._fn = getattr(ctypes.CDLL(str(lib)), f"{f.name()}_many")
        ptr = ctypes.POINTER(ctypes.c_double)
        self._fn.argtypes = [ptr, ptr, ptr, ctypes.c_longlong]
        self._fn.restype = ctypes.c_int

    def _run(self, D: np.ndarray, V: np.ndarray, Y: np.ndarray) -> None:
        ptr = ctypes.POINTER(ctypes.c_double)
        if self._fn(D.ctypes.data_as(ptr), V.ctypes.data_as(ptr), Y.ctypes.data_as(ptr), len(D)):
            raise RuntimeError("compiled model returned an error")

    def __call__(self, D: ArrayLike, V: ArrayLike, threads: int = 1, out: np.ndarray | None = None) -> np.ndarray:
        """Y (n x ny) for designs D (n x nd) and values V (n,); ``threads`` slices run in parallel.

        ``out``: a C-contiguous float64 n x ny array to write into (a buffer reused block after block)."""
        Dc = np.ascontiguousarray(D, dtype=float)
        Vc = np.ascontiguousarray(np.broadcast_to(np.asarray(V, float), (len(Dc),)))
        if Dc.ndim != 2 or Dc.shape[1] != self.nd:
            raise ValueError(f"D must be n x {self.nd}")
        if out is not None and (out.shape != (len(Dc), self.ny) or out.dtype != np.float64 or not out.flags.c_contiguous):
            raise ValueError(f"out must be a C-contiguous float64 array of {len(Dc)} x {self.ny}")
        Y = np.empty((len(Dc), self.ny)) if out is None else out
        if threads <= 1 or len(Dc) < 2 * threads:
            self._run(Dc, Vc, Y)
            return Y
        cuts = np.linspace(0, len(Dc), threads + 1).astype(int)
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(lambda k: self._run(Dc[cuts[k]:cuts[k + 1]], Vc[cuts[k]:cuts[k + 1]], Y[cuts[k]:cuts[k + 1]]),
                          range(threads)))
        return Y
