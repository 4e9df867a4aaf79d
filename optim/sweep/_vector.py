"""A casadi SX Function compiled to C that evaluates four or eight points at once: many points per call.

``BatchFunction(f)`` evaluates ``f`` (SX, dense inputs and outputs) at n points in one call. The C is
written here from casadi's own algorithm of ``f`` (``Function.instruction_*``: one operation per
instruction), not parsed from casadi's C. The loop over the points is the innermost loop and its
body the straight-line algorithm: on the scalar path in casadi's order on casadi's work slots, on
the vector path one variable per statement, ordered by level (``_by_level``).

Data: element j of input k at point i is ``arg_k[i * si_k + j * sj_k]`` (any 2-D numpy strides, in
doubles; stride 0 broadcasts one value to every point), outputs alike.

Two paths, chosen once per process (``vector_path``):

- vector: the body is written on GCC's vector type of one register's doubles, 8 with AVX-512 (``-mavx512f
  -mavx512dq -mfma``), else 4 with AVX2 (``-mavx2 -mfma``): ``vector_width``. Every operation is one
  instruction on a register of points, whatever gcc's auto-vectoriser makes of a graph of
  thousands of operations (on the Magic Formula's graph it gave up: if-converted selects of
  booleans of mixed width); the transcendental functions are glibc's libmvec variants of that width
  (``_ZGVeN8v_atan``, ``_ZGVdN4vv_pow``, ...) called by their vector-ABI names. On the Magic Formula's
  steady state 8 points per instruction give about 1.7 times the points per CPU second of 4 (libmvec's
  AVX-512 functions take about half the time per point of its AVX2 ones). Flags ``-O3``, no
  ``-ffast-math`` or ``-ffinite-math-only``: a NaN or inf propagates as in
  IEEE arithmetic, comparisons with NaN are false, and ``fmax``/``fmin`` keep C99's rule (the other
  argument where one is NaN), so a point that fails is seen as failed. The values differ from the
  scalar path's in the last bits (libmvec is within 4 ulp; ``a*b+c`` contracts to FMA; a division by
  a constant, or by a divisor several quotients share, is a product by its reciprocal, within 1 ulp:
  ``_divisors``): relative 1e-12 after a Newton solve; the two widths' values differ likewise (their libmvec
  functions are not the same code). Points are computed in whole blocks of the width (the last ones padded), so a
  point's bits do not depend on where it sits in the batch.
- scalar: the same algorithm on doubles with ``-O3`` (no AVX2 + FMA, no libmvec, or an operation with
  no vector variant: fmod, remainder): each operation written as casadi's C generator writes it
  (``casadi_sq`` as ``x*x``, ``fmax`` as the C99 select), the bits of casadi's generated C.

Libraries are kept in the per-user cache of ``optim.sweep._compiled`` (named by the hash of source and flags).
"""
from __future__ import annotations

import ctypes
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import casadi as ca
import numpy as np

from optim.sweep._compiled import compiler, shared_library

SCALAR_FLAGS = ("-O3", "-fPIC", "-shared", "-fno-semantic-interposition")
VECTOR_LIBS = ("-lmvec", "-lm")
SCALAR_LIBS = ("-lm",)


@dataclass(frozen=True)
class _Isa:
    """A vector width's instruction set: the CPU flags it needs, gcc's flags, libmvec's name prefix (the vector
    ABI's ISA letter and width) and the intrinsics of the operations GCC's vector types have no operator for."""

    cpu: tuple[str, ...]
    flags: tuple[str, ...]
    mvec: str
    sqrt: str
    floor: str
    ceil: str


ISAS = {  # doubles per register -> its instruction set; the widest the machine has is taken (``vector_width``)
    8: _Isa(("avx512f", "avx512dq", "fma"), ("-mavx512f", "-mavx512dq", "-mfma"), "_ZGVeN8", "_mm512_sqrt_pd({x})",
            "_mm512_roundscale_pd({x}, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)",
            "_mm512_roundscale_pd({x}, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC)"),
    4: _Isa(("avx2", "fma"), ("-mavx2", "-mfma"), "_ZGVdN4", "_mm256_sqrt_pd({x})", "_mm256_floor_pd({x})",
            "_mm256_ceil_pd({x})"),
}
WIDTH = 4  # the vector path's width where none is asked for and the machine has none (the C can still be written)


def vector_flags(width: int) -> tuple[str, ...]:
    return SCALAR_FLAGS + ISAS[width].flags


def resolved_width(width: int | None) -> int:
    """The vector path's width: ``width``, else the machine's (``vector_width``), else ``WIDTH``."""
    return width or vector_width() or WIDTH

# casadi opcode -> C of the operation on x (and y), as casadi's C generator writes it
_UNARY = {
    ca.OP_ASSIGN: "{x}", ca.OP_NEG: "(-{x})", ca.OP_SQ: "({x}*{x})", ca.OP_TWICE: "(2.*{x})",
    ca.OP_INV: "(1./{x})", ca.OP_NOT: "({x}==0)", ca.OP_FABS: "fabs({x})",
    ca.OP_SIGN: "({x}<0 ? -1. : {x}>0 ? 1. : {x})", ca.OP_SQRT: "sqrt({x})", ca.OP_FLOOR: "floor({x})",
    ca.OP_CEIL: "ceil({x})",
}
_BINARY = {
    ca.OP_ADD: "({x}+{y})", ca.OP_SUB: "({x}-{y})", ca.OP_MUL: "({x}*{y})", ca.OP_DIV: "({x}/{y})",
    ca.OP_LT: "({x}<{y})", ca.OP_LE: "({x}<={y})", ca.OP_EQ: "({x}=={y})", ca.OP_NE: "({x}!={y})",
    # the logical operations without short-circuit (the same 0/1, NaN counting as true): comparisons and
    # selects only, which vectorise as masks
    ca.OP_AND: "(({x}!=0) & ({y}!=0))", ca.OP_OR: "(({x}!=0) | ({y}!=0))", ca.OP_IF_ELSE_ZERO: "(({x}!=0) ? {y} : 0.)",
    # fmax/fmin with C99's NaN rule (the other argument when one is NaN), as nested selects
    ca.OP_FMAX: "({y}!={y} ? {x} : {x}>{y} ? {x} : {y})", ca.OP_FMIN: "({y}!={y} ? {x} : {x}<{y} ? {x} : {y})",
}
# the libm functions (libmvec has a variant of each for each vector width)
_MATH1 = {ca.OP_EXP: "exp", ca.OP_LOG: "log", ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan",
          ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_ATAN: "atan", ca.OP_SINH: "sinh", ca.OP_COSH: "cosh",
          ca.OP_TANH: "tanh", ca.OP_ASINH: "asinh", ca.OP_ACOSH: "acosh", ca.OP_ATANH: "atanh", ca.OP_ERF: "erf",
          ca.OP_EXPM1: "expm1", ca.OP_LOG1P: "log1p"}
_MATH2 = {ca.OP_POW: "pow", ca.OP_CONSTPOW: "pow", ca.OP_ATAN2: "atan2", ca.OP_HYPOT: "hypot"}
_PLAIN2 = {ca.OP_FMOD: "fmod", ca.OP_COPYSIGN: "copysign", ca.OP_REMAINDER: "remainder"}
NO_VECTOR = frozenset({"fmod", "remainder"})  # no libmvec variant: a function calling them takes the scalar path


# the vector path's C of each operation on a register of points (GCC's vector extensions: vd holds the doubles;
# a comparison gives a vi mask of -1/0; B() turns a mask into casadi's 1.0/0.0, SEL(m, a, b) picks lanes); square
# root, floor and ceil are the width's intrinsics (``_Isa``)
_VUNARY = {
    ca.OP_ASSIGN: "{x}", ca.OP_NEG: "(-{x})", ca.OP_SQ: "({x}*{x})", ca.OP_TWICE: "(K(2.)*{x})",
    ca.OP_INV: "(K(1.)/{x})", ca.OP_NOT: "B({x}==K(0.))", ca.OP_FABS: "((vd)((vi){x} & ~(vi)K(-0.)))",
    ca.OP_SIGN: "SEL({x}<K(0.), K(-1.), SEL({x}>K(0.), K(1.), {x}))",
}
_VBINARY = {
    ca.OP_ADD: "({x}+{y})", ca.OP_SUB: "({x}-{y})", ca.OP_MUL: "({x}*{y})", ca.OP_DIV: "({x}/{y})",
    ca.OP_LT: "B({x}<{y})", ca.OP_LE: "B({x}<={y})", ca.OP_EQ: "B({x}=={y})", ca.OP_NE: "B({x}!={y})",
    ca.OP_AND: "B(({x}!=K(0.)) & ({y}!=K(0.)))", ca.OP_OR: "B(({x}!=K(0.)) | ({y}!=K(0.)))",
    ca.OP_IF_ELSE_ZERO: "SEL({x}!=K(0.), {y}, K(0.))",
    ca.OP_FMAX: "SEL(({y}!={y}) | ({x}>{y}), {x}, {y})", ca.OP_FMIN: "SEL(({y}!={y}) | ({x}<{y}), {x}, {y})",
    ca.OP_COPYSIGN: "((vd)(((vi){x} & ~(vi)K(-0.)) | ((vi){y} & (vi)K(-0.))))",
}


def _prelude(width: int) -> str:
    """The vector path's types and macros for ``width`` doubles per register."""
    lanes = range(width)
    load = ", ".join("x[i*si + j*sj]" if k == 0 else f"x[(i+{k})*si + j*sj]" for k in lanes)
    store = " ".join("y[i*ri + j*rj] = a[0];" if k == 0 else f"y[(i+{k})*ri + j*rj] = a[{k}];" for k in lanes)
    return f"""#include <immintrin.h>
typedef double vd __attribute__((vector_size({8 * width})));
typedef long long vi __attribute__((vector_size({8 * width})));
#define K(c) ((vd){{{", ".join("c" for _ in lanes)}}})
#define B(m) __builtin_convertvector(-(m), vd)
#define SEL(m, a, b) ((vd)(((vi)(a) & (m)) | ((vi)(b) & ~(m))))
#define LD(x, si, sj, j) ((vd){{{load}}})
#define ST(y, ri, rj, j, a) do {{ {store} }} while (0)
"""


def _literal(v: float) -> str:
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        return "INFINITY" if v > 0 else "(-INFINITY)"
    return f"{float(v).hex()}"  # exact: C's hexadecimal floating literal


def loop_body(f: ca.Function, vector: bool = False, width: int | None = None) -> tuple[list[str], set[str], int]:
    """The C statements of one point of ``f`` (``vector``: of a register of ``width`` points at once; None: the
    machine's, ``vector_width``) - casadi's algorithm, one statement per instruction -, the libm functions they
    call and the number of work slots (the vector path: 0, each statement its own variable, in the order of
    ``_by_level``). Raises ValueError on an operation it cannot write."""
    if not f.is_a("SXFunction"):
        raise ValueError(f"{f.name()}: an SX Function is needed (expand an MX one: f.expand())")
    unary, binary = (_VUNARY, _VBINARY) if vector else (_UNARY, _BINARY)
    isa = ISAS[resolved_width(width)] if vector else None
    if isa is not None:
        unary = {**unary, ca.OP_SQRT: isa.sqrt, ca.OP_FLOOR: isa.floor, ca.OP_CEIL: isa.ceil}
    divisor = _divisors(f) if vector else {}
    lines, used, nw = [], set(), 0
    reciprocal: dict[tuple[int, int], str] = {}  # a shared divisor -> its reciprocal's variable, once written
    held: dict[int, str] = {}  # the vector path: work slot -> the variable holding its value now
    deps: list[list[str]] = []  # the vector path: per statement, the variables it reads

    def slot(j: int) -> str:
        return held[j] if vector else f"a{j}"

    def put(j: int | None, rhs: str, reads: list[str], var: str) -> None:
        """The statement (work slot j, or none) = rhs; the vector path: a new variable ``var``."""
        if not vector:
            lines.append(f"a{j} = {rhs};")
            return
        lines.append(f"const vd {var} = {rhs};")
        deps.append(reads)
        if j is not None:
            held[j] = var

    for k in range(f.n_instructions()):
        op, i, o = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if k in divisor:  # the vector path: a division by a constant or a shared divisor, as a product
            c, key = divisor[k]
            if c is not None:
                put(o[0], f"({slot(i[0])}*K({_literal(1.0 / c)}))", [slot(i[0])], f"t{k}")
            else:
                if key not in reciprocal:
                    reciprocal[key] = f"r{len(reciprocal)}"
                    put(None, f"K(1.)/{slot(i[1])}", [slot(i[1])], reciprocal[key])
                put(o[0], f"({slot(i[0])}*{reciprocal[key]})", [slot(i[0]), reciprocal[key]], f"t{k}")
            continue
        if op == ca.OP_OUTPUT:
            if vector:
                lines.append(f"ST(y{o[0]}, ri{o[0]}, rj{o[0]}, {o[1]}, {slot(i[0])});")
                deps.append([slot(i[0])])
            else:
                lines.append(f"y{o[0]}[i*ri{o[0]} + {o[1]}*rj{o[0]}] = a{i[0]};")
            continue
        nw = max(nw, o[0] + 1)
        if op == ca.OP_INPUT:
            rhs = (f"LD(x{i[0]}, si{i[0]}, sj{i[0]}, {i[1]})" if vector
                   else f"x{i[0]}[i*si{i[0]} + {i[1]}*sj{i[0]}]")
            put(o[0], rhs, [], f"t{k}")
            continue
        if op == ca.OP_CONST:
            rhs = f"K({_literal(f.instruction_constant(k))})" if vector else _literal(f.instruction_constant(k))
            put(o[0], rhs, [], f"t{k}")
            continue
        two = op in binary or op in _MATH2 or op in _PLAIN2
        reads = [slot(i[0])] + ([slot(i[1])] if two else [])
        x, y = reads[0], reads[-1]
        if op in unary:
            rhs = unary[op].format(x=x)
        elif op in binary:
            rhs = binary[op].format(x=x, y=y)
        elif op in _MATH1:
            rhs = f"{isa.mvec}v_{_MATH1[op]}({x})" if isa else f"{_MATH1[op]}({x})"
            used.add(_MATH1[op])
        elif op in _MATH2:
            rhs = f"{isa.mvec}vv_{_MATH2[op]}({x},{y})" if isa else f"{_MATH2[op]}({x},{y})"
            used.add(_MATH2[op])
        elif op in _PLAIN2 and not vector:
            rhs = f"{_PLAIN2[op]}({x},{y})"
            used.add(_PLAIN2[op])
        else:
            raise ValueError(f"{f.name()}: operation {op} has no {'vector ' if vector else ''}batch C form")
        put(o[0], rhs, reads, f"t{k}")
    if vector:
        return _by_level(lines, deps), used, 0
    return lines, used, nw


LEVEL_WINDOW = 1000  # statements of casadi's order that ``_by_level`` orders among themselves


def _by_level(lines: list[str], deps: list[list[str]], window: int = LEVEL_WINDOW) -> list[str]:
    """The vector path's statements (each defining its own variable, or storing an output) in windows of
    ``window`` consecutive statements of casadi's order, within each ordered by level: the longest chain
    of statements from the inputs that they end; ties in casadi's order. (A statement reads only earlier
    ones of casadi's order: of an earlier window, or of its own at a lower level.)

    casadi's algorithm evaluates one subexpression after another, so its long dependent chains (a
    polynomial, a chain rule, the slopes of each tyre) follow each other and the core's out-of-order
    window sees one at a time; by level, independent chains are interleaved, and the calls of libmvec of
    one level (one per tyre) follow each other. Over a whole graph of several speeds' states, level order
    would keep too many values live at once (spilled to the stack); a window of about a thousand
    statements holds one state's tyres. The same operations on the same operands (the compiler's
    contraction of a product and a sum into one FMA can differ with the order: values within an ulp or so
    of each operation)."""
    level: dict[str, int] = {}
    keyed = []
    for k, (line, reads) in enumerate(zip(lines, deps)):
        n = 1 + max((level[r] for r in reads), default=0)
        if line.startswith("const vd "):
            level[line.split()[2]] = n
        keyed.append((k // window, n, k, line))
    return [line for *_, line in sorted(keyed)]


def _divisors(f: ca.Function) -> dict[int, tuple[float | None, tuple[int, int]]]:
    """The divisions the vector path writes as products: instruction -> (the constant divisor c, or None for
    a divisor shared by several divisions; the divisor's (work slot, version)).

    A division costs as much as 4-8 multiplications (``vdivpd``); casadi's algorithm divides by constants
    (a load's ``/ Fz0``, the residual's ``/ (M g)``) and by one value several times (Cramer's rule's
    determinant, the slopes of atan): x / c is written x * (1/c) (c normal and 1/c normal, else a division),
    and the divisions by a shared divisor d as one 1/d and products. Within 1 ulp of each quotient (exact
    where c is a power of 2); 1/0 = inf, 1/inf = 0 and NaN keep x / d's zeros, infinities and NaNs (a
    subnormal shared d, whose reciprocal overflows, is no value of the graphs here)."""
    const: dict[int, float] = {}
    version: dict[int, int] = {}
    uses: dict[tuple[int, int], list[int]] = {}
    out: dict[int, tuple[float | None, tuple[int, int]]] = {}
    for k in range(f.n_instructions()):
        op, i, o = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_OUTPUT:
            continue
        if op == ca.OP_DIV:
            key = (i[1], version.get(i[1], 0))
            c = const.get(i[1])
            if c is not None and _normal(c) and _normal(1.0 / c):
                out[k] = (c, key)
            else:
                uses.setdefault(key, []).append(k)
        version[o[0]] = version.get(o[0], 0) + 1
        if op == ca.OP_CONST:
            const[o[0]] = f.instruction_constant(k)
        else:
            const.pop(o[0], None)
    for key, ks in uses.items():
        if len(ks) > 1:
            out.update({k: (None, key) for k in ks})
    return out


def _normal(c: float) -> bool:
    return math.isfinite(c) and abs(c) >= 2.2250738585072014e-308


def vectorisable(f: ca.Function) -> bool:
    """Whether ``f`` has a vector form: no operation without a vector variant (fmod, remainder)."""
    # a scan of the opcodes, not a pass of ``loop_body``: writing a graph's C is a large part of building its kernel
    ops = {f.instruction_id(k) for k in range(f.n_instructions())}
    return not any(_PLAIN2.get(op) in NO_VECTOR for op in ops)


def batch_source(f: ca.Function, vector: bool, width: int | None = None) -> str:
    """C of ``int NAME_batch(arg, arg_strides, res, res_strides, n)``: the points' loop around ``loop_body``.

    ``arg_strides``: per input k the pair (si_k, sj_k) in doubles; ``res_strides`` alike. The vector
    path (``width`` points per register; None: the machine's) takes n a multiple of the width
    (``BatchFunction`` pads the rest)."""
    width = resolved_width(width)
    lines, used, nw = loop_body(f, vector, width)
    name = f.name()
    head = ["#include <math.h>"]
    if vector:  # glibc's libmvec: the variants of the width, by their vector-ABI names
        head.append(_prelude(width))
        for fn in sorted(used):
            ar = "vd, vd" if fn in _MATH2.values() else "vd"
            head.append(f"extern vd {ISAS[width].mvec}{'vv' if fn in _MATH2.values() else 'v'}_{fn}({ar});")
    decl = []
    for k in range(f.n_in()):
        decl.append(f"  const double* restrict x{k} = arg[{k}]; const long long si{k} = sa[{2 * k}], sj{k} = sa[{2 * k + 1}];")
    for k in range(f.n_out()):
        decl.append(f"  double* restrict y{k} = res[{k}]; const long long ri{k} = sr[{2 * k}], rj{k} = sr[{2 * k + 1}];")
    kind = "vd" if vector else "double"
    work = f"    {kind} {', '.join(f'a{j}' for j in range(nw))};" if nw else ""
    body = "\n".join("    " + s for s in lines)
    loop = f"for (long long i = 0; i + {width} <= n; i += {width})" if vector else "for (long long i = 0; i < n; ++i)"
    return "\n".join(head) + f"""

int {name}_batch(const double* const* arg, const long long* sa, double* const* res, const long long* sr, long long n) {{
{chr(10).join(decl)}
  {loop} {{
{work}
{body}
  }}
  return 0;
}}
"""


@cache  # pure memo: this machine's vector width
def vector_width() -> int:
    """Doubles per register of this machine's vector path: the widest of ``ISAS`` whose CPU flags this machine has
    (Linux), whose gcc flags the C compiler accepts, and whose libmvec has every function the batch C calls (a
    kernel calling each compiles, links and loads); 0: none (the scalar path). ``TYREWEAR_SCALAR`` forces 0,
    ``TYREWEAR_VECTOR_WIDTH`` caps the width (tests; a CPU misreported)."""
    if os.environ.get("TYREWEAR_SCALAR"):
        return 0
    try:
        flags = set(next(line for line in Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("flags")).split())
    except (OSError, StopIteration):
        return 0
    if compiler() is None:
        return 0
    cap = int(os.environ.get("TYREWEAR_VECTOR_WIDTH") or max(ISAS))
    for width, isa in sorted(ISAS.items(), reverse=True):
        if width <= cap and set(isa.cpu) <= flags and _probe(width):
            return width
    return 0


def vector_path() -> bool:
    """Whether this machine takes the vector path (``vector_width``)."""
    return vector_width() > 0


def _probe(width: int) -> bool:
    """Whether a kernel of ``width`` calling every libm function the batch C may call compiles, links and loads."""
    x = ca.SX.sym("x")
    calls = [getattr(ca, fn)(x) for fn in sorted(set(_MATH1.values()))] + [ca.atan2(x, x), ca.hypot(x, x), x ** x]
    try:
        lib = shared_library(f"vector_probe_{width}", batch_source(ca.Function("vector_probe", [x], [ca.vertcat(*calls)]),
                                                                   True, width), flags=vector_flags(width), libs=VECTOR_LIBS)
        ctypes.CDLL(str(lib))
    except (RuntimeError, OSError):
        return False
    return True


def _strides(a: np.ndarray) -> tuple[int, int]:
    return a.strides[0] // 8, a.strides[1] // 8


class BatchFunction:
    """``f`` (a casadi SX Function of dense inputs) over n points per call; ``vector``: which path (see module;
    None: the vector path where this machine has it and ``f`` calls nothing without a vector variant); ``width``:
    the vector path's points per register (None: the machine's, ``vector_width``).

    ``f(*args, threads=1, out=None)``: each input an (n, nnz) array (any strides; an (n,) array for a
    scalar input), or one point's values for all points (a number, or an (nnz,) array when nnz > 1);
    returns one (n, nnz_out) array per output (``out``: arrays to write into, any float64 strides)."""

    def __init__(self, f: ca.Function, cache_dir: Path | None = None, vector: bool | None = None,
                 width: int | None = None) -> None:
        self.vector = vector_path() if vector is None else bool(vector)
        self.vector = self.vector and vectorisable(f)
        self.width = resolved_width(width) if self.vector else 1
        src = batch_source(f, self.vector, self.width if self.vector else None)
        lib = shared_library(f"{f.name()}_batch", src, cache_dir, flags=vector_flags(self.width) if self.vector else SCALAR_FLAGS,
                             libs=VECTOR_LIBS if self.vector else SCALAR_LIBS)
        self.path = lib
        self.name = f.name()
        self.nnz_in = [f.nnz_in(k) for k in range(f.n_in())]
        self.nnz_out = [f.nnz_out(k) for k in range(f.n_out())]
        self.n_instructions = f.n_instructions()
        self._fn = getattr(ctypes.CDLL(str(lib)), f"{f.name()}_batch")
        self._fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_longlong]
        self._fn.restype = ctypes.c_int

    def _inputs(self, args: tuple) -> tuple[list[np.ndarray], int]:
        if len(args) != len(self.nnz_in):
            raise ValueError(f"{self.name}: {len(self.nnz_in)} inputs expected, got {len(args)}")
        arrays, n = [], None
        for k, (a, nnz) in enumerate(zip(args, self.nnz_in)):
            a = np.asarray(a, dtype=np.float64)
            if a.ndim == 0 or (a.ndim == 1 and nnz > 1):  # one point's values for every point
                if a.size != nnz:
                    raise ValueError(f"{self.name}: input {k} has {nnz} values, got {a.size}")
                a = np.ascontiguousarray(a.reshape(1, nnz))
                arrays.append(np.lib.stride_tricks.as_strided(a, (1, nnz), (0, 8)))  # point stride 0
                continue
            a = a.reshape(-1, 1) if a.ndim == 1 else a
            if a.ndim != 2 or a.shape[1] != nnz:
                raise ValueError(f"{self.name}: input {k} must be (n, {nnz}), got {a.shape}")
            if a.strides[0] % 8 or a.strides[1] % 8:
                a = np.ascontiguousarray(a)
            if n is not None and len(a) != n:
                raise ValueError(f"{self.name}: input {k} has {len(a)} points, the others {n}")
            n = len(a)
            arrays.append(a)
        return arrays, 1 if n is None else n

    def __call__(self, *args: np.ndarray | float, threads: int = 1, out: list[np.ndarray] | None = None) -> list[np.ndarray]:
        ins, n = self._inputs(args)
        if out is None:
            out = [np.empty((n, m)) for m in self.nnz_out]
        elif len(out) != len(self.nnz_out) or any(o.shape != (n, m) or o.dtype != np.float64 or o.strides[0] % 8
                                                   or o.strides[1] % 8 for o, m in zip(out, self.nnz_out)):
            raise ValueError(f"{self.name}: out must be float64 arrays of shapes {[(n, m) for m in self.nnz_out]}")
        # the vector path computes whole blocks of its width (a point's bits do not depend on where it
        # sits in the batch or which thread takes it): the last n % width points go through a padded block
        width = self.width
        main = n - n % width
        if threads <= 1 or main < 64 * threads:
            self._run(ins, out, 0, main)
        else:
            cuts = (np.linspace(0, main // width, threads + 1).astype(int) * width).tolist()
            with ThreadPoolExecutor(threads) as pool:
                list(pool.map(lambda k: self._run(ins, out, cuts[k], cuts[k + 1]), range(threads)))
        if main < n:
            pad = [x if x.strides[0] == 0 else x[np.minimum(np.arange(main, main + width), n - 1)] for x in ins]
            part = [np.empty((width, m)) for m in self.nnz_out]
            self._run(pad, part, 0, width)
            for o, p in zip(out, part):
                o[main:] = p[:n - main]
        return out

    def _run(self, ins: list[np.ndarray], out: list[np.ndarray], a: int, b: int) -> None:
        """Points [a, b) of ``ins`` into ``out`` (ctypes releases the GIL: threads run slices at once)."""
        if b <= a:
            return
        sa = np.array([s for x in ins for s in _strides(x)], np.int64)
        sr = np.array([s for y in out for s in _strides(y)], np.int64)
        xp = (ctypes.c_void_p * len(ins))(*[int(x.ctypes.data + a * x.strides[0]) for x in ins])
        yp = (ctypes.c_void_p * len(out))(*[int(y.ctypes.data + a * y.strides[0]) for y in out])
        if self._fn(xp, sa.ctypes.data, yp, sr.ctypes.data, b - a):
            raise RuntimeError(f"{self.name}: the compiled batch returned an error")
