"""No hidden module-level state in ``optim`` and ``models``: what a run builds has an owner.

Read from the source with ``ast``. Every module-level assignment of a mutable container (a dict, list or
set display or comprehension; a call of ``dict``, ``list``, ``set``, ``defaultdict``, ``OrderedDict``,
``Counter``, ``deque``, ``bytearray`` or a weak container), every ``functools.cache`` or ``lru_cache``
decorator (on a function at any depth) and every ``global`` statement (a function that rebinds module
state) must be on ``ALLOWED``, each with its kind and the reason:

- ``constant``: a table the code reads and never changes (checked: no function of its module mutates it);
- ``memo``: a memo of a pure function of hashable values that are its content (a tyre setup, a roll
  setup, an axle or station count, a tyre's coefficients), bounded or over a small finite set of
  arguments; the decorator's line says why in a comment (checked);
- ``worker``: a pool worker process's one state object, made by the pool's initializer;
- ``process``: process state that is not a cache (held locks, signal handlers, the no-follow roots).

Whatever a run builds (problem graphs, problems, IPOPT solvers, a route's Newton-solved station
functions) is owned by ``optim.runtime._caches.Caches``, made by the pipeline and passed down; a new module-level
cache fails here.
"""
from __future__ import annotations

import ast
import functools
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("optim", "models")
CONTAINERS = {"dict", "list", "set", "defaultdict", "OrderedDict", "Counter", "deque", "bytearray", "ChainMap",
              "WeakKeyDictionary", "WeakValueDictionary", "WeakSet"}
MEMOS = {"cache", "lru_cache"}
MUTATORS = {"append", "extend", "insert", "update", "setdefault", "pop", "popitem", "clear", "add", "discard",
            "remove", "appendleft", "extendleft", "__setitem__", "__delitem__"}

TABLE = "a table of names, labels or settings the code reads and never changes"
REGISTRY = "a registry filled where it is written (its module) and only read after"
GRAPH = "pure memo of a casadi graph builder keyed by its arguments' content; few distinct per process"
ALLOWED: dict[str, tuple[str, str]] = {
    # constants
    "models/maneuvers/__init__.py:KINDS": ("constant", REGISTRY),
    "models/nonlinear.py:FAST_SCHEDULES": ("constant", TABLE),
    "models/nonlinear.py:SCHEDULES": ("constant", TABLE),
    "models/presets.py:PRESETS": ("constant", REGISTRY),
    "models/presets.py:ROLL_COACH_FRONT": ("constant", TABLE),
    "models/presets.py:ROLL_COACH_REAR": ("constant", TABLE),
    "models/presets.py:ROLL_DRIVE": ("constant", TABLE),
    "models/presets.py:ROLL_STEER": ("constant", TABLE),
    "models/presets.py:ROLL_TAG": ("constant", TABLE),
    "models/turning.py:NUMBERS": ("constant", REGISTRY),
    "models/turning.py:SWEPT": ("constant", REGISTRY),
    "models/tyres/__init__.py:MODELS": ("constant", REGISTRY),
    "models/tyres/_tir.py:SI_UNITS": ("constant", TABLE),
    "optim/__init__.py:_API": ("constant", "the public names and the modules they load from"),
    "optim/core/__init__.py:_API": ("constant", "the package's public names and the modules they load from"),
    "optim/inputs/__init__.py:_API": ("constant", "the package's public names and the modules they load from"),
    "optim/reporting/__init__.py:_API": ("constant", "the package's public names and the modules they load from"),
    "optim/runtime/__init__.py:_API": ("constant", "the package's public names and the modules they load from"),
    "optim/core/_abrasion.py:CITED": ("constant", TABLE),
    "optim/reporting/_answer.py:WHAT": ("constant", TABLE),
    "optim/runtime/_fingerprint.py:NOT_BLOCKS": ("constant", TABLE),
    "optim/reporting/_plots.py:DISPLAY_UNITS": ("constant", TABLE),
    "optim/inputs/_safe_yaml.py:_Loader.yaml_implicit_resolvers": ("constant", "the loader's resolvers, set once at import"),
    "optim/core/_tread.py:FALLBACK_SIZE": ("constant", TABLE),
    "optim/analyses/abrasion_validation/_report.py:RIVM": ("constant", TABLE),
    "optim/analyses/bound/_engine.py:ROUTE_SOLVER_OPTIONS": ("constant", TABLE),
    "optim/analyses/bound/_engine.py:SOLVER_OPTIONS": ("constant", TABLE),
    "optim/analyses/pareto/_engine.py:HANDLING": ("constant", TABLE),
    "optim/analyses/pareto/_report.py:LABELS": ("constant", TABLE),
    "optim/analyses/sensitivity/_engine.py:UNITS": ("constant", TABLE),
    "optim/analyses/transient/_plots.py:STYLES": ("constant", TABLE),
    "optim/analyses/variants/_report.py:KIND_TEXT": ("constant", TABLE),
    "optim/analyses/variants/_report.py:MODEL_TEXT": ("constant", TABLE),
    "optim/analyses/variants/_report.py:STYLES": ("constant", TABLE),
    "optim/analyses/variants/_web.py:KIND_TEXT": ("constant", TABLE),
    "optim/cli.py:COMMANDS": ("constant", REGISTRY),
    "optim/metrics/__init__.py:METRICS": ("constant", REGISTRY),
    "optim/objectives/__init__.py:AXLE_OUTPUTS": ("constant", TABLE),
    "optim/objectives/__init__.py:MEASURES": ("constant", REGISTRY),
    "optim/paper.py:ORDER": ("constant", TABLE),
    "optim/routes/_kind.py:WHY_NOT": ("constant", TABLE),
    "optim/routes/_newton.py:HESSIAN": ("constant", TABLE),
    "optim/routes/_osm.py:DEFAULT_KMH": ("constant", TABLE),
    "optim/schema.py:BLOCK_HOMES": ("constant", REGISTRY),
    "optim/schema.py:MAX": ("constant", TABLE),
    "optim/schema.py:RANGES": ("constant", TABLE),
    "optim/search/_grid.py:DEFAULT_POINTS": ("constant", TABLE),
    "optim/search/_samplers.py:NEEDS": ("constant", TABLE),
    "optim/search/_samplers.py:SAMPLERS": ("constant", REGISTRY),
    "optim/search/_storage.py:TRIAL_OPS": ("constant", TABLE),
    "optim/solvers/__init__.py:SOLVERS": ("constant", REGISTRY),
    "optim/stages/registry.py:CORE_WEB_FIGURES": ("constant", REGISTRY),
    "optim/stages/registry.py:_VARIANT_FIGURES": ("constant", REGISTRY),
    "optim/sweep/_vector.py:_BINARY": ("constant", TABLE),
    "optim/sweep/_vector.py:_MATH1": ("constant", TABLE),
    "optim/sweep/_vector.py:_MATH2": ("constant", TABLE),
    "optim/sweep/_vector.py:_PLAIN2": ("constant", TABLE),
    "optim/sweep/_vector.py:_UNARY": ("constant", TABLE),
    "optim/sweep/_vector.py:_VBINARY": ("constant", TABLE),
    "optim/sweep/_vector.py:_VUNARY": ("constant", TABLE),
    "optim/sweep/_vector.py:ISAS": ("constant", TABLE),
    "optim/variables/__init__.py:KINDS": ("constant", REGISTRY),
    "optim/web/_figures.py:CORE_FIGURES": ("constant", REGISTRY),
    "optim/web/_figures.py:FONT": ("constant", TABLE),
    "optim/web/report.py:VERDICT_HEADER": ("constant", TABLE),
    # memos of pure functions of their content
    "models/_route_newton.py:gradient_polish_function": ("memo", GRAPH),
    "models/_route_newton.py:jacobian_function": ("memo", GRAPH),
    "models/_route_newton.py:polish_function": ("memo", GRAPH),
    "models/_route_newton.py:residual_function": ("memo", GRAPH),
    "models/_route_newton.py:station_function": ("memo", GRAPH),
    "models/_route_newton.py:stations_function": ("memo", GRAPH),
    "models/_route_newton.py:straight_function": ("memo", GRAPH),
    "models/_route_newton.py:straight_station_function": ("memo", GRAPH),
    "models/_route_newton.py:warm_function": ("memo", GRAPH),
    "models/_route_newton.py:weighted_polish_function": ("memo", GRAPH),
    "models/axles.py:_per_setup.function": ("memo", GRAPH),
    "models/kinematics.py:_walking_pace_of": ("memo", GRAPH + "; at most 64"),
    "models/nonlinear.py:_functions": ("memo", GRAPH),
    "models/nonlinear.py:_limit_functions": ("memo", GRAPH),
    "models/nonlinear.py:_local_stiffness_function": ("memo", GRAPH),
    "models/nonlinear.py:_remembered_limit": ("memo", "a vehicle's friction limit on a radius, by value; at most 256"),
    "models/nonlinear.py:_series_step": ("memo", GRAPH),
    "models/nonlinear.py:_step_parts": ("memo", GRAPH),
    "models/nonlinear.py:_chebyshev_step": ("memo", GRAPH),
    "models/nonlinear.py:branch_function": ("memo", GRAPH),
    "models/roll.py:_state_of_stiffness": ("memo", GRAPH),
    "models/roll.py:state_function": ("memo", GRAPH),
    "models/route.py:route_function": ("memo", GRAPH),
    "models/route.py:saturating_station_function": ("memo", GRAPH),
    "models/route.py:stations_function": ("memo", GRAPH),
    "models/steady_state.py:linear_setup": ("memo", GRAPH),
    "models/steady_state.py:model_function": ("memo", GRAPH),
    "models/steady_state.py:state_function": ("memo", GRAPH),
    "models/turning.py:_body_widths": ("memo", GRAPH),
    "models/turning.py:_shared_function": ("memo", GRAPH + "; at most 64"),
    "models/turning.py:_tractrix_step": ("memo", GRAPH),
    "models/tyres/_magic_formula.py:_force_function": ("memo", GRAPH),
    "optim/core/_sobol.py:_direction_numbers": ("memo", "the shipped direction numbers, read once"),
    "optim/results.py:_layout": ("memo", "a section class's fields and hints; the classes are few and fixed"),
    "optim/routes/_lock.py:_steer_step": ("memo", GRAPH),
    "optim/routes/_newton.py:_mapped": ("memo", GRAPH),
    "optim/routes/_newton.py:_rootfinder": ("memo", GRAPH),
    "optim/routes/_newton.py:_warm_mapped": ("memo", GRAPH),
    "optim/routes/_newton.py:can_compile": ("memo", "whether this machine has gcc"),
    "optim/routes/_newton.py:compiled_station_function": ("memo", "compiled only outside a run (AUTO_COMPILE)"),
    "optim/routes/_newton.py:compiled_straight_function": ("memo", "compiled only outside a run (AUTO_COMPILE)"),
    "optim/routes/_newton.py:compiled_warm_function": ("memo", "compiled only outside a run (AUTO_COMPILE)"),
    "optim/routes/_osm.py:_network": ("memo", "a map file's network by its path, size and mtime; at most 4"),
    "optim/routes/_wheels.py:wheel_function": ("memo", GRAPH),
    "optim/search/_storage.py:_durable_backend": ("memo", "a class made once from optuna's"),
    "optim/sweep/_vector.py:vector_width": ("memo", "this machine's vector width (its probe compiles a kernel)"),
    "optim/web/_page.py:_plotly_js": ("memo", "the installed plotly.js, read once"),
    # a pool worker's one state
    "optim/search/_multistart.py:_WORKER": ("worker", "the multistart worker's problem and evaluator"),
    "optim/sweep/_worker.py:_STATE": ("worker", "a sweep process's kernels, by content"),
    # process state that is not a cache
    "optim/reporting/_figures.py:_ACTIVE": ("process", "the renderers active in this process, innermost last"),
    "optim/runtime/_nofollow.py:_ROOTS": ("process", "the run folders this process writes, inherited by forked workers"),
    "optim/routes/_newton.py:_SOLVED": ("process", "stations solved per setup, where the API decides to compile"),
    "optim/rundir.py:SIGNALLED": ("process", "signals this process received"),
    "optim/rundir.py:_HELD": ("process", "lock file descriptors this process holds"),
    "optim/rundir.py:_TERM_INSTALLED": ("process", "whether this process installed its signal handlers"),
}


def _name(node: ast.expr) -> str | None:
    node = node.func if isinstance(node, ast.Call) else node
    return node.attr if isinstance(node, ast.Attribute) else node.id if isinstance(node, ast.Name) else None


def _mutable(value: ast.expr | None) -> bool:
    if isinstance(value, (ast.Dict, ast.List, ast.Set, ast.DictComp, ast.ListComp, ast.SetComp)):
        return True
    return isinstance(value, ast.Call) and _name(value) in CONTAINERS


def _module_level(body: list[ast.stmt]):
    """The statements that run at import: the module's own and those under its if, try and with."""
    for st in body:
        if isinstance(st, (ast.If, ast.Try, ast.With)):
            yield from _module_level(st.body + getattr(st, "orelse", []) + getattr(st, "finalbody", []))
            for handler in getattr(st, "handlers", []):
                yield from _module_level(handler.body)
        else:
            yield st


def _statements(node: ast.AST):
    """The statements directly inside ``node`` (body, except, else, finally and case blocks): where a ``global``
    statement or a decorated definition can stand (no expression holds one)."""
    for field in ("body", "handlers", "orelse", "finalbody", "cases"):
        block = getattr(node, field, None)
        if isinstance(block, list):
            yield from block


def found_in(source: str, rel: str, tree: ast.Module | None = None) -> dict[str, int]:
    """``rel:name`` -> line of each module-level container, cache decorator and global statement of ``source``
    (``tree``: its parsed tree, where the caller has it)."""
    tree = ast.parse(source) if tree is None else tree
    out = {}
    for st in _module_level(tree.body):
        if not isinstance(st, (ast.Assign, ast.AnnAssign)) or st.value is None:
            continue
        for target in st.targets if isinstance(st, ast.Assign) else [st.target]:
            pairs = [(target, st.value)]
            if isinstance(target, ast.Tuple) and isinstance(st.value, ast.Tuple):  # a, b = {}, 1
                pairs = list(zip(target.elts, st.value.elts))
            for t, value in pairs:
                label = ast.unparse(t)
                if _mutable(value) and not (label.startswith("__") and label.endswith("__")):  # __all__
                    out[f"{rel}:{label}"] = st.lineno

    def walk(node: ast.AST, prefix: str) -> None:
        for child in _statements(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                for d in child.decorator_list:
                    if _name(d) in MEMOS:
                        out[f"{rel}:{prefix}{child.name}"] = d.lineno
                walk(child, f"{prefix}{child.name}.")
            else:
                if isinstance(child, ast.Global):
                    for n in child.names:
                        out[f"{rel}:{n}"] = child.lineno
                walk(child, prefix)

    walk(tree, "")
    return out


@functools.cache
def _sources() -> dict[str, str]:
    return {p.relative_to(ROOT).as_posix(): p.read_text() for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


@functools.cache
def _tree(rel: str) -> ast.Module:
    return ast.parse(_sources()[rel])


@functools.cache
def _found() -> dict[str, int]:
    out = {}
    for rel, source in _sources().items():
        out.update(found_in(source, rel, _tree(rel)))
    return out


def test_every_module_level_container_cache_and_global_is_on_the_allow_list():
    hidden = sorted(f"{key} (line {line})" for key, line in _found().items() if key not in ALLOWED)
    assert hidden == [], "give it an owner (optim.runtime._caches.Caches, or a worker's state), or allow it here with its reason"


def test_the_allow_list_names_only_what_is_there_each_with_a_kind_and_a_reason():
    assert sorted(set(ALLOWED) - set(_found())) == []
    assert {kind for kind, _ in ALLOWED.values()} <= {"constant", "memo", "worker", "process"}
    assert all(reason for _, reason in ALLOWED.values())


def _all_mutations(tree: ast.Module) -> dict[str, list[int]]:
    """Name -> lines where a function of the module changes that name in place (item assignment or deletion,
    augmented assignment, a mutating method): one walk for every name of the module."""
    lines: dict[str, list[int]] = {}
    for fn in ast.walk(tree):
        if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(fn):
            if isinstance(node, (ast.Assign, ast.AugAssign, ast.Delete)):
                targets = node.targets if isinstance(node, (ast.Assign, ast.Delete)) else [node.target]
                for t in targets:
                    if isinstance(t, ast.Subscript) and isinstance(t.value, ast.Name):
                        lines.setdefault(t.value.id, []).append(node.lineno)
                    if isinstance(node, ast.AugAssign) and isinstance(t, ast.Name):
                        lines.setdefault(t.id, []).append(node.lineno)
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in MUTATORS
                    and isinstance(node.func.value, ast.Name)):
                lines.setdefault(node.func.value.id, []).append(node.lineno)
    return lines


def _mutations(tree: ast.Module, name: str) -> list[int]:
    """Lines where a function of the module changes the module-level ``name`` in place."""
    return _all_mutations(tree).get(name, [])


@functools.cache  # each module's mutations found once, for all its constants
def _mutations_in(rel: str) -> dict[str, list[int]]:
    return _all_mutations(_tree(rel))


def test_a_constant_is_never_changed_by_a_function_of_its_module():
    changed = {}
    for key, (kind, _) in ALLOWED.items():
        rel, name = key.split(":")
        if kind == "constant" and "." not in name:
            lines = _mutations_in(rel).get(name, [])
            if lines:
                changed[key] = lines
    assert changed == {}


def test_each_memo_says_on_its_decorator_line_why_it_may_stay_a_memo():
    silent = []
    for key, line in _found().items():
        if ALLOWED.get(key, ("",))[0] == "memo":
            text = _sources()[key.split(":")[0]].splitlines()[line - 1]
            if "#" not in text:
                silent.append(f"{key} (line {line})")
    assert silent == []


def test_a_new_hidden_cache_is_found():
    source = ("import functools\nSEEN = {}\nBUILT: list = list()\nA, B = set(), 1\nOK = (1, 2)\n__all__ = ['f']\n"
              "if True:\n    LATE = dict()\n"
              "@functools.lru_cache(maxsize=2)\ndef f(x):\n    global COUNT\n    return x\n"
              "class K:\n    @functools.cache\n    def g(self):\n        return 1\n")
    assert found_in(source, "m.py") == {"m.py:SEEN": 2, "m.py:BUILT": 3, "m.py:A": 4, "m.py:LATE": 8, "m.py:f": 9,
                                        "m.py:COUNT": 11, "m.py:K.g": 14}
    tree = ast.parse("T = {}\ndef put(k):\n    T[k] = 1\n    T.setdefault(k, 2)\ndef read(k):\n    return T[k]\n")
    assert _mutations(tree, "T") == [3, 4]
