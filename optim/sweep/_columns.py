"""A stored sweep's columns written by the compiled loop itself: each design is evaluated (casadi's
generated C of ``optim.sweep._model.design_function``) and its outputs go straight into the table
columns, in their final order (design-major, then value, then speed) and precision (float32 by
C's round-to-nearest cast, as numpy's ``astype``), so no n x ny output array is written, gathered
or cast afterwards. The steady-state flags (stability margin > 0) and feasibility (margins and
constraints within the problem's bounds, from the float64 values) are set in the same loop.

``optim.sweep._store.arrow_tables`` builds the same columns from an output array with numpy: the
route of backend casadi, and the reference this one is tested against.
"""
from __future__ import annotations

import ctypes
from typing import TYPE_CHECKING

import numpy as np

from optim.sweep._compiled import c_source, shared_library
from optim.sweep._outputs import PER_DESIGN, PER_SPEED

if TYPE_CHECKING:
    import casadi as ca
    from numpy.typing import ArrayLike

    from optim.sweep._model import SweepModel

_COLUMNS = r"""
#define ND {nd}
#define NY {ny}
#define NS {ns}
#define NG {ng}
#define OFF_MARGIN {om}
#define OFF_CONS {oc}

/* designs D (n x ND) at each of the nv values; output element t_src[t] of row group r = i * nv + v goes to
   cols[t_col[t]][r * t_mult[t] + t_add[t]] (float32 when f32) */
int {name}_columns(const double* D, long long n, const double* values, long long nv, const double* lower,
                   const double* upper, long long nt, const long long* t_src, const long long* t_col,
                   const long long* t_mult, const long long* t_add, void* const* cols, int f32,
                   unsigned char* steady, unsigned char* feasible) {{
  double y[NY];
  double w[{sz_w}];
  casadi_int iw[{sz_iw}];
  const casadi_real* arg[{sz_arg}];
  casadi_real* res[{sz_res}];
  for (long long i = 0; i < n; ++i)
    for (long long v = 0; v < nv; ++v) {{
      long long r = i * nv + v;
      int ok = 1;
      arg[0] = D + i * ND; arg[1] = values + v; res[0] = y;
      if ({name}(arg, res, iw, w, 0)) return 1;
      for (int s = 0; s < NS; ++s) {{ int st = y[OFF_MARGIN + s] > 0; steady[r * NS + s] = st; ok &= st; }}
      for (int g = 0; g < NG; ++g) ok &= y[OFF_CONS + g] >= lower[g] && y[OFF_CONS + g] <= upper[g];
      feasible[r] = ok;
      if (f32)
        for (long long t = 0; t < nt; ++t) ((float*)cols[t_col[t]])[r * t_mult[t] + t_add[t]] = (float)y[t_src[t]];
      else
        for (long long t = 0; t < nt; ++t) ((double*)cols[t_col[t]])[r * t_mult[t] + t_add[t]] = y[t_src[t]];
    }}
  return 0;
}}
"""


def columns_source(model: SweepModel, f: ca.Function | None = None) -> str:
    """The model's C with the columns loop (``f``: the model's function, when the caller has it deserialised)."""
    f = f if f is not None else model.casadi_function
    L = model.layout
    return c_source(f) + _COLUMNS.format(
        name=f.name(), nd=f.nnz_in(0), ny=f.nnz_out(0), ns=len(model.speeds), ng=L["constraints"][1],
        om=L["stability_margin"][0], oc=L["constraints"][0], sz_w=max(1, f.sz_w()), sz_iw=max(1, f.sz_iw()),
        sz_arg=max(1, f.sz_arg()), sz_res=max(1, f.sz_res()))


def _ptr(a: np.ndarray) -> ctypes.c_void_p:
    return a.ctypes.data_as(ctypes.c_void_p)


class ColumnWriter:
    """``columns(D, precision, design_table)``: the output columns of designs D, written by the compiled loop."""

    def __init__(self, model: SweepModel) -> None:

        f = model.casadi_function
        lib = ctypes.CDLL(str(shared_library(f"{f.name()}_columns", columns_source(model))))
        self._fn = getattr(lib, f"{f.name()}_columns")
        self._fn.restype = ctypes.c_int
        self.nd, self.ns = f.nnz_in(0), len(model.speeds)
        self._values = np.ascontiguousarray(model.values, float)
        self._lower = np.ascontiguousarray(model.lower, float)
        self._upper = np.ascontiguousarray(model.upper, float)
        L, ns = model.layout, self.ns
        # (column, output element per speed) of the per-speed columns, (column, element) of the per-design ones
        self.per_speed = [(name, [L[name][0] + L[name][1] * k for k in range(ns)]) for name in PER_SPEED if name in L]
        w0, na = L["wear"][0], len(model.axles)
        self.per_speed += [(f"wear_{a}", [w0 + i + na * k for k in range(ns)]) for i, a in enumerate(model.axles)]
        self.per_design = [(name, L[name][0]) for name in PER_DESIGN]

    def columns(self, D: ArrayLike, precision: str = "float64",
                design_table: bool = False) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
        """(per-row columns, per-design columns, feasible per design x value) of designs D.

        Per-row: the per-speed outputs, ``steady_state`` and, without a side table, the per-design outputs
        repeated on each speed's row; per-design (``design_table``): those outputs once per design x value."""
        Dc = np.ascontiguousarray(D, float)
        n, nv, ns = len(Dc), len(self._values), self.ns
        real = np.float32 if precision == "float32" else np.float64
        cols: list[np.ndarray] = []
        src: list[int] = []  # per copy: output element, target column, row multiplier, row offset
        col: list[int] = []
        mult: list[int] = []
        add: list[int] = []
        rows: dict[str, np.ndarray] = {}
        side: dict[str, np.ndarray] = {}
        for name, elements in self.per_speed:
            rows[name] = np.empty(n * nv * ns, real)
            for k, e in enumerate(elements):
                src.append(e)
                col.append(len(cols))
                mult.append(ns)
                add.append(k)
            cols.append(rows[name])
        for name, e in self.per_design:
            target = side if design_table else rows
            reps = 1 if design_table else ns
            target[name] = np.empty(n * nv * reps, real)
            for k in range(reps):
                src.append(e)
                col.append(len(cols))
                mult.append(reps)
                add.append(k)
            cols.append(target[name])
        steady = np.empty(n * nv * ns, np.uint8)
        feasible = np.empty(n * nv, np.uint8)
        table = (ctypes.c_void_p * len(cols))(*[c.ctypes.data for c in cols])
        ints = [np.asarray(x, np.int64) for x in (src, col, mult, add)]
        if self._fn(_ptr(Dc), ctypes.c_longlong(n), _ptr(self._values), ctypes.c_longlong(nv), _ptr(self._lower),
                    _ptr(self._upper), ctypes.c_longlong(len(src)), *[_ptr(x) for x in ints], table,
                    ctypes.c_int(real is np.float32), _ptr(steady), _ptr(feasible)):
            raise RuntimeError("compiled model returned an error")
        rows["steady_state"] = steady.view(np.bool_)
        return rows, side, feasible.view(np.bool_)
