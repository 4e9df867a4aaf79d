"""The reduced sweep's evaluator and reducer in one C loop: each design is evaluated (casadi's generated
C of ``optim.sweep._model.design_function`` cut to the outputs the reduction reads, ``reduced_function``)
and reduced at once, while its outputs are in registers and the first cache level, so no output array
of a block is ever written or read back.

It keeps exactly what ``optim.sweep._reduce.reduce_outputs`` (the numpy reference) keeps, with the same
arithmetic: the counts; the best ``k`` feasible designs in a max-heap ordered by (objective, design
index); the heat-map minima per pair of variables (bins by binary search over the edges: numpy's
``searchsorted(side="right") - 1``, clipped); and the log histograms of the objective and of each
axle's wear, counted on arrays over every bin key a positive finite double can have (2047 x 2^8 keys;
``np.zeros`` leaves untouched pages unmapped, and ``take`` clears only the range a chunk touched).
What it holds does not grow with the number of designs (``FusedReducer.state_bytes``).
"""
from __future__ import annotations

import ctypes
import itertools
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from optim.sweep._compiled import c_source, shared_library
from optim.sweep._reduction import COUNTS, MANTISSA_BITS, SHIFT, LogHistogram, Reduction

if TYPE_CHECKING:
    from collections.abc import Sequence

    from optim.sweep._model import Layout, SweepModel

NKEYS = 2047 << MANTISSA_BITS  # bin keys of every positive finite double: (exponent, leading mantissa bits)

_REDUCER = r"""
#define ND {nd}
#define NY {ny}
#define NV {nv}
#define NS {ns}
#define NA {na}
#define NG {ng}
#define NP {npair}
#define OFF_MARGIN {om}
#define OFF_CONS {oc}
#define OFF_OBJ {oo}
#define OFF_US {ou}
#define OFF_WEAR {ow}
#define SHIFT {shift}
#include <string.h>

/* (a_obj, a_idx) before (b_obj, b_idx): objective, then design index, ascending */
static int before(double ao, long long ai, double bo, long long bi) {{ return ao < bo || (ao == bo && ai < bi); }}

static void heap_swap(double* ho, long long* hi, double* hd, double* hu, long long a, long long b) {{
  double t = ho[a]; ho[a] = ho[b]; ho[b] = t;
  long long ti = hi[a]; hi[a] = hi[b]; hi[b] = ti;
  t = hu[a]; hu[a] = hu[b]; hu[b] = t;
  for (int j = 0; j < ND; ++j) {{ t = hd[a * ND + j]; hd[a * ND + j] = hd[b * ND + j]; hd[b * ND + j] = t; }}
}}

/* the k best so far in a max-heap (the worst of them at the root) */
static void heap_push(double* ho, long long* hi, double* hd, double* hu, long long* hn, long long k,
                      double obj, long long idx, const double* d, double us) {{
  long long i;
  if (*hn < k) {{
    i = (*hn)++;
    ho[i] = obj; hi[i] = idx; hu[i] = us; memcpy(hd + i * ND, d, ND * sizeof(double));
    while (i > 0) {{
      long long p = (i - 1) / 2;
      if (!before(ho[p], hi[p], ho[i], hi[i])) break;
      heap_swap(ho, hi, hd, hu, p, i); i = p;
    }}
    return;
  }}
  if (!before(obj, idx, ho[0], hi[0])) return;
  ho[0] = obj; hi[0] = idx; hu[0] = us; memcpy(hd, d, ND * sizeof(double));
  i = 0;
  for (;;) {{
    long long l = 2 * i + 1, r = l + 1, m = i;
    if (l < *hn && before(ho[m], hi[m], ho[l], hi[l])) m = l;
    if (r < *hn && before(ho[m], hi[m], ho[r], hi[r])) m = r;
    if (m == i) break;
    heap_swap(ho, hi, hd, hu, i, m); i = m;
  }}
}}

/* one value into a log histogram: counts[key], its touched range lohi, and other = (nonpositive, nonfinite) */
static void hist_add(long long* counts, long long* lohi, long long* other, double x) {{
  long long key;
  if (!isfinite(x)) {{ other[1]++; return; }}
  if (!(x > 0)) {{ other[0]++; return; }}
  memcpy(&key, &x, sizeof key);
  key >>= SHIFT;
  counts[key]++;
  if (key < lohi[0]) lohi[0] = key;
  if (key > lohi[1]) lohi[1] = key;
}}

/* numpy's searchsorted(e, x, side="right") - 1, clipped to the m - 1 bins: the count of edges <= x by a
   branch-free halving (a select, not a jump, per step: on Sobol designs each jump of a binary search is
   a coin toss the branch predictor loses), then 1 for the last edge standing */
static long long bin_of(const double* e, long long m, double x) {{
  const double* b = e;
  for (long long n = m; n > 1; n -= n / 2) b = b[n / 2] <= x ? b + n / 2 : b;
  long long lo = (b - e) + (*b <= x) - 1;
  return lo < 0 ? 0 : (lo > m - 2 ? m - 2 : lo);
}}

int {name}_reduce(const double* D, long long start, long long n, const double* values, const double* lower,
                  const double* upper, const double* edges, const long long* edge_off, const long long* pairs,
                  const long long* heat_off, long long k, long long* counts, double* heap_obj, long long* heap_idx,
                  double* heap_design, double* heap_us, double* heat, long long* hist, long long* hist_lohi,
                  long long* hist_other, double* y, const double* Yin) {{
  /* y: the NV x NY outputs of the design at hand (a buffer from the caller: it may exceed the stack);
     Yin: the n x NV x NY outputs already evaluated (NULL: evaluate them here) */
  double w[{sz_w}];
  casadi_int iw[{sz_iw}];
  const casadi_real* arg[{sz_arg}];
  casadi_real* res[{sz_res}];
  long long bins[ND];
  for (long long i = 0; i < n; ++i) {{
    const double* d = D + i * ND;
    const double* yd = Yin ? Yin + i * (NV * NY) : y;
    int steady = 1, feasible = 1;
    double obj = 0.0;
    for (int v = 0; v < NV; ++v) {{
      const double* yv = yd + v * NY;
      int steady_v = 1, cons_v = 1;
      if (!Yin) {{
        arg[0] = d; arg[1] = values + v; res[0] = y + v * NY;
        if ({name}(arg, res, iw, w, 0)) return 1;
      }}
      for (int s = 0; s < NS; ++s) steady_v &= yv[OFF_MARGIN + s] > 0;
      for (int g = 0; g < NG; ++g) cons_v &= yv[OFF_CONS + g] >= lower[g] && yv[OFF_CONS + g] <= upper[g];
      steady &= steady_v;
      feasible &= steady_v & cons_v;
      obj = v ? obj + yv[OFF_OBJ] : yv[OFF_OBJ];
    }}
    if (NV > 1) obj /= NV;  /* numpy's mean over the values: their sum in order, divided */
    counts[0]++;
    counts[1] += feasible;
    counts[2] += !steady;
    counts[3] += steady && !feasible;
    if (!feasible) continue;
    if (!isfinite(obj)) {{ counts[4]++; continue; }}
    heap_push(heap_obj, heap_idx, heap_design, heap_us, counts + 5, k, obj, start + i, d, yd[OFF_US]);
    for (int j = 0; j < ND; ++j) bins[j] = bin_of(edges + edge_off[j], edge_off[j + 1] - edge_off[j], d[j]);
    for (int p = 0; p < NP; ++p) {{
      long long a = pairs[2 * p], b = pairs[2 * p + 1];
      double* cell = heat + heat_off[p] + bins[b] * (edge_off[a + 1] - edge_off[a] - 1) + bins[a];
      if (obj < *cell) *cell = obj;
    }}
    hist_add(hist, hist_lohi, hist_other, obj);
    for (int v = 0; v < NV; ++v)
      for (int s = 0; s < NS; ++s)
        for (int a = 0; a < NA; ++a)  /* wear element (axle a, speed s) at OFF_WEAR + a + NA * s (column-major) */
          hist_add(hist + (1 + a) * {nkeys}LL, hist_lohi + 2 * (1 + a), hist_other + 2 * (1 + a),
                   yd[v * NY + OFF_WEAR + a + NA * s]);
  }}
  return 0;
}}

/* the NV x NY outputs of each of n designs into Y (n x NV x NY) */
int {name}_evaluate(const double* D, long long n, const double* values, double* Y) {{
  double w[{sz_w}];
  casadi_int iw[{sz_iw}];
  const casadi_real* arg[{sz_arg}];
  casadi_real* res[{sz_res}];
  for (long long i = 0; i < n; ++i)
    for (int v = 0; v < NV; ++v) {{
      arg[0] = D + i * ND; arg[1] = values + v; res[0] = Y + (i * NV + v) * NY;
      if ({name}(arg, res, iw, w, 0)) return 1;
    }}
  return 0;
}}
"""


REDUCED_OUTPUTS = ("stability_margin", "wear", "objective", "understeer_gradient", "constraints")


def reduced_function(model: SweepModel) -> tuple[ca.Function, Layout]:
    """The design function with only the outputs the reduction reads (casadi drops the rest of the graph),
    and their layout. The same operations on the same inputs: the same numbers."""
    f = model.casadi_function
    d, value = ca.SX.sym("d", f.nnz_in(0)), ca.SX.sym("value")
    y = f(d, value)
    layout: Layout = {}
    parts = []
    start = 0
    for name in REDUCED_OUTPUTS:
        s, rows, cols = model.layout[name]
        layout[name] = (start, rows, cols)
        parts.append(y[s:s + rows * cols])
        start += rows * cols
    return ca.Function("sweep_reduced", [d, value], [ca.cse(ca.vertcat(*parts))], ["d", "value"], ["y"]), layout


def reducer_source(model: SweepModel, reduced: tuple[ca.Function, Layout] | None = None) -> str:
    """casadi's C of the model's reduced design function (``reduced``: ``reduced_function(model)``, built
    once by the caller) plus the fused loop, with the layout compiled in."""
    f, L = reduced if reduced is not None else reduced_function(model)
    ns, na = len(model.speeds), len(model.axles)
    assert L["stability_margin"][1:] == (1, ns) and L["wear"][1:] == (na, ns)
    return c_source(f) + _REDUCER.format(
        name=f.name(), nd=f.nnz_in(0), ny=f.nnz_out(0), nv=len(model.values), ns=ns, na=na, ng=L["constraints"][1],
        npair=len(model.variables) * (len(model.variables) - 1) // 2, om=L["stability_margin"][0],
        oc=L["constraints"][0], oo=L["objective"][0], ou=L["understeer_gradient"][0], ow=L["wear"][0],
        shift=SHIFT, nkeys=NKEYS, sz_w=max(1, f.sz_w()), sz_iw=max(1, f.sz_iw()),
        sz_arg=max(1, f.sz_arg()), sz_res=max(1, f.sz_res()))


def ptr(a: np.ndarray) -> ctypes.c_void_p:
    return a.ctypes.data_as(ctypes.c_void_p)


class FusedReducer:
    """Evaluate and reduce blocks of designs in C; ``take`` returns the reduction so far and starts afresh."""

    def __init__(self, model: SweepModel, heat_edges: Sequence[np.ndarray], k: int) -> None:
        reduced = reduced_function(model)  # its graph built once: its C and the output count come from it
        f = reduced[0]
        self.function = f  # the vector pass evaluates it too (optim.sweep._reduce.vector_pass)
        lib = ctypes.CDLL(str(shared_library(f"{f.name()}_reduce", reducer_source(model, reduced))))
        self._fn = getattr(lib, f"{f.name()}_reduce")
        self._fn.restype = ctypes.c_int
        self._eval = getattr(lib, f"{f.name()}_evaluate")
        self._eval.restype = ctypes.c_int
        self.k, self.nd, self.na = int(k), len(model.variables), len(model.axles)
        self.ny = f.nnz_out(0)
        self.pairs = list(itertools.combinations(range(self.nd), 2))
        self.shapes = [(len(heat_edges[j]) - 1, len(heat_edges[i]) - 1) for i, j in self.pairs]
        self._values = np.ascontiguousarray(model.values, float)
        self._lower = np.ascontiguousarray(model.lower, float)
        self._upper = np.ascontiguousarray(model.upper, float)
        self._edges = np.ascontiguousarray(np.concatenate(heat_edges), float)
        self._edge_off = np.cumsum([0] + [len(e) for e in heat_edges]).astype(np.int64)
        self._pairs = np.asarray(self.pairs, np.int64).reshape(-1)
        self._heat_off = np.cumsum([0] + [a * b for a, b in self.shapes]).astype(np.int64)
        self._y = np.empty(len(self._values) * f.nnz_out(0))
        self._hist = np.zeros((1 + self.na, NKEYS), np.int64)  # calloc: pages stay unmapped until a bin in them counts
        self._reset()

    def _reset(self) -> None:
        self._counts = np.zeros(len(COUNTS) + 1, np.int64)  # the counts, then the heap's size
        self._heap_obj = np.zeros(self.k)
        self._heap_idx = np.zeros(self.k, np.int64)
        self._heap_design = np.zeros((self.k, self.nd))
        self._heap_us = np.zeros(self.k)
        self._heat = np.full(int(self._heat_off[-1]), np.inf)
        self._lohi = np.tile(np.array([NKEYS, -1], np.int64), (1 + self.na, 1))
        self._other = np.zeros((1 + self.na, 2), np.int64)

    def state_bytes(self) -> int:
        """Bytes of everything the reducer keeps between blocks (fixed by the study, not by the designs)."""
        return sum(a.nbytes for a in (self._counts, self._heap_obj, self._heap_idx, self._heap_design, self._heap_us,
                                      self._heat, self._hist, self._lohi, self._other, self._y))

    def add(self, D: np.ndarray, start: int) -> None:
        """Evaluate and reduce designs D (global indices from ``start``)."""
        D = np.ascontiguousarray(D, float)
        if D.ndim != 2 or D.shape[1] != self.nd:
            raise ValueError(f"D must be n x {self.nd}")
        if self._fn(ptr(D), ctypes.c_longlong(start), ctypes.c_longlong(len(D)), ptr(self._values), ptr(self._lower),
                    ptr(self._upper), ptr(self._edges), ptr(self._edge_off), ptr(self._pairs), ptr(self._heat_off),
                    ctypes.c_longlong(self.k), ptr(self._counts), ptr(self._heap_obj), ptr(self._heap_idx),
                    ptr(self._heap_design), ptr(self._heap_us), ptr(self._heat), ptr(self._hist), ptr(self._lohi),
                    ptr(self._other), ptr(self._y), None):
            raise RuntimeError("compiled model returned an error")

    def add_outputs(self, Y: np.ndarray, D: np.ndarray, start: int) -> None:
        """Reduce designs D (global indices from ``start``) from their outputs Y (n x n_values x ny of
        ``reduced_function``), evaluated elsewhere (``optim.sweep._saturating``, ``optim.sweep._reduce.vector_pass``)."""
        D = np.ascontiguousarray(D, float)
        Y = np.ascontiguousarray(Y, float)
        if D.ndim != 2 or D.shape[1] != self.nd or Y.shape != (len(D), len(self._values), self.ny):
            raise ValueError(f"D must be n x {self.nd} and Y n x {len(self._values)} x {self.ny}")
        if self._fn(ptr(D), ctypes.c_longlong(start), ctypes.c_longlong(len(D)), ptr(self._values), ptr(self._lower),
                    ptr(self._upper), ptr(self._edges), ptr(self._edge_off), ptr(self._pairs), ptr(self._heat_off),
                    ctypes.c_longlong(self.k), ptr(self._counts), ptr(self._heap_obj), ptr(self._heap_idx),
                    ptr(self._heap_design), ptr(self._heap_us), ptr(self._heat), ptr(self._hist), ptr(self._lohi),
                    ptr(self._other), ptr(self._y), ptr(Y)):
            raise RuntimeError("compiled model returned an error")

    def evaluate(self, D: np.ndarray) -> np.ndarray:
        """The outputs Y (n x n_values x ny) of designs D by the compiled reduced function."""
        D = np.ascontiguousarray(D, float)
        Y = np.empty((len(D), len(self._values), self.ny))
        if len(D) and self._eval(ptr(D), ctypes.c_longlong(len(D)), ptr(self._values), ptr(Y)):
            raise RuntimeError("compiled model returned an error")
        return Y

    def take(self) -> Reduction:
        """The reduction of every design added since the last ``take`` (an ``optim.sweep._reduction.Reduction``)."""
        hn = int(self._counts[-1])
        order = np.lexsort((self._heap_idx[:hn], self._heap_obj[:hn]))
        hists = []
        for h in range(1 + self.na):
            lo, hi = (int(v) for v in self._lohi[h])
            counts = self._hist[h, lo:hi + 1].copy() if hi >= lo else np.zeros(0, np.int64)
            if hi >= lo:
                self._hist[h, lo:hi + 1] = 0
            hists.append(LogHistogram(lo if hi >= lo else 0, counts, int(self._other[h, 0]), int(self._other[h, 1])))
        heat = [self._heat[a:b].reshape(shape).copy()
                for a, b, shape in zip(self._heat_off[:-1], self._heat_off[1:], self.shapes)]
        red = Reduction(self.k, self.pairs, dict(zip(COUNTS, (int(c) for c in self._counts[:len(COUNTS)]))),
                        self._heap_idx[order].copy(), self._heap_obj[order].copy(), self._heap_design[order].copy(),
                        self._heap_us[order].copy(), heat, hists[0], hists[1:])
        self._reset()
        return red
