"""The import graph of ``optim`` and ``models``: no circles, and physics that imports nothing of ``optim``.

Read from the source with ``ast``: imports at module level and inside functions alike (not those
under ``if TYPE_CHECKING:``, which never run), objects named ``"module:name"`` to be imported when first used, relative imports resolved, and the packages a dotted import runs (``import a.b.c`` runs ``a/__init__`` and
``a/b/__init__`` first). A circle is reported as the chain of modules with the line of each import.
"""
from __future__ import annotations

import ast
import functools
import io
import re
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("optim", "models")
# a string naming an object in a module ("optim.search._web:history"): the stage registry imports what it
# names when first used (optim.stages.registry.resolve), an import all the same
BY_NAME = re.compile(r"^(?:optim|models)(?:\.\w+)+:\w+$")


def _modules() -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package's __init__)."""
    out = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            is_pkg = parts[-1] == "__init__"
            out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


@functools.cache
def _parsed(path: Path) -> tuple[str, ast.Module]:
    """A file's source and its tree, parsed once for every check of this module (the files do not change)."""
    source = path.read_text()
    return source, ast.parse(source, str(path))


def _resolve(name: str, modules) -> str | None:
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _typing_only(node) -> bool:
    """``if TYPE_CHECKING:``: imports for the type checker, never run."""
    test = node.test
    return isinstance(node, ast.If) and (getattr(test, "id", None) == "TYPE_CHECKING" or getattr(test, "attr", None) == "TYPE_CHECKING")


def _executed(tree):
    """Every node of ``tree`` but those under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(child for child in ast.iter_child_nodes(node) if not (isinstance(child, ast.If) and _typing_only(child)))


def _blocks(node):
    """The statements directly inside ``node`` (its body, else, finally, except and case blocks), in order: the
    only places an import can stand (an expression holds no statement, a lambda's body included)."""
    for field in ("body", "handlers", "orelse", "finalbody", "cases"):
        block = getattr(node, field, None)
        if isinstance(block, list):
            yield from block


def _executed_statements(tree):
    """Every statement of ``tree`` (and except or case clause) but those under ``if TYPE_CHECKING:``: the nodes
    that can be imports, a tenth of all nodes, so the graph walks every node only where a string may name a module."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(child for child in _blocks(node) if not (isinstance(child, ast.If) and _typing_only(child)))


# a string literal that begins like a module of the packages: only a file holding one can import by name
NAMES_A_MODULE = re.compile(r"""["'](?:optim|models)\.""")


@functools.cache
def import_graph() -> dict[str, dict[str, int]]:
    """Module -> {module it imports: line of the first such import}, within ``PACKAGES`` (built once; read only)."""
    modules = _modules()
    graph: dict[str, dict[str, int]] = {m: {} for m in modules}
    for name, (path, is_pkg) in modules.items():
        here = name if is_pkg else name.rpartition(".")[0]
        source, tree = _parsed(path)
        for node in (_executed if NAMES_A_MODULE.search(source) else _executed_statements)(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and BY_NAME.match(node.value):
                targets = [node.value.partition(":")[0]]  # a module imported by its name when first used
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = here.split(".")[: len(here.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            else:
                continue
            for target in targets:
                found = _resolve(target, modules)
                if found is None:
                    continue
                if found != name:
                    graph[name].setdefault(found, node.lineno)
                parts = found.split(".")
                for k in range(1, len(parts)):  # the packages importing it runs first, but the importer's own
                    dep = ".".join(parts[:k])  # (they are being imported already)
                    if dep in modules and dep != name and not name.startswith(dep + "."):
                        graph[name].setdefault(dep, node.lineno)
    return graph


def circles(graph) -> list[list[str]]:
    """One circle through each strongly connected group of modules (Tarjan, then a path back)."""
    index, low, stack, on, groups, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = set()
            while True:
                w = stack.pop()
                on.discard(w)
                group.add(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(group)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    out = []
    for group in groups:
        start = min(group)
        paths, seen = {start: [start]}, {start}
        frontier = [start]
        while frontier:  # breadth first inside the group, back to the start
            nxt = []
            for v in frontier:
                for w in sorted(graph[v]):
                    if w == start:
                        out.append(paths[v] + [start])
                        nxt = []
                        break
                    if w in group and w not in seen:
                        seen.add(w)
                        paths[w] = paths[v] + [w]
                        nxt.append(w)
                else:
                    continue
                break
            frontier = nxt
    return out


def _chain(graph, circle) -> str:
    return " -> ".join(f"{a} (line {graph[a][b]})" for a, b in zip(circle, circle[1:])) + f" -> {circle[-1]}"


def test_the_graph_sees_module_and_function_level_imports():
    graph = import_graph()
    assert "optim.study" in graph["optim.pipeline"]  # at module level
    assert "optim.routes._checks" in graph["optim.routes._kind"]  # inside a function
    assert "optim.solvers" in graph["optim.solvers._ipopt"]  # a package's names


def test_the_graph_sees_modules_imported_by_name():
    graph = import_graph()
    # the registry names each stage's module, block, section and web figures; it imports them when they are used
    assert {"optim.search._spec", "optim.search._sections", "optim.search._web"} <= set(graph["optim.stages.registry"])


def test_the_finder_reports_a_circle():
    graph = {"a": {"b": 1}, "b": {"c": 2}, "c": {"a": 3}, "d": {"a": 4}}
    assert circles(graph) == [["a", "b", "c", "a"]]
    assert _chain(graph, ["a", "b", "c", "a"]) == "a (line 1) -> b (line 2) -> c (line 3) -> a"


def test_no_import_circles():
    graph = import_graph()
    assert len(graph) > 100
    found = circles(graph)
    assert not found, "import circles:\n" + "\n".join(_chain(graph, c) for c in found)


def test_physics_imports_nothing_from_optim():
    graph = import_graph()
    leaks = {m: sorted(d for d in deps if d.startswith("optim")) for m, deps in graph.items() if m.startswith("models")}
    assert not {m: d for m, d in leaks.items() if d}


def uncommented_function_imports(source: str, tree: ast.Module | None = None) -> list[int]:
    """Lines of the imports inside functions of ``source`` that say nothing of why they are there: no comment on
    the import's own lines, none on a comment line just before it, and not straight after such an import (a run of
    imports under one comment)."""
    lines = source.splitlines()

    @functools.cache  # tokenized only for a file with an import inside a function (a third have none)
    def comment_lines() -> set[int]:
        return {tok.start[0] for tok in tokenize.generate_tokens(io.StringIO(source).readline) if tok.type == tokenize.COMMENT}

    def said(node, prev_said) -> bool:
        comments = comment_lines()
        own = any(k in comments for k in range(node.lineno, node.end_lineno + 1))
        above = node.lineno - 1 in comments and lines[node.lineno - 2].lstrip().startswith("#")
        return own or above or prev_said

    out = []

    def visit(node, in_function):
        for field in ("body", "orelse", "finalbody"):
            block = getattr(node, field, None)
            if not (in_function and isinstance(block, list)):
                continue
            prev, prev_said = None, False
            for statement in block:
                if isinstance(statement, (ast.Import, ast.ImportFrom)):
                    chained = isinstance(prev, (ast.Import, ast.ImportFrom)) and prev_said and prev.end_lineno == statement.lineno - 1
                    prev_said = said(statement, chained)
                    if not prev_said:
                        out.append(statement.lineno)
                prev = statement
        for child in _blocks(node):  # statements only: no expression holds an import
            visit(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)))

    visit(tree if tree is not None else ast.parse(source), False)
    return sorted(out)


def test_the_comment_check_finds_an_uncommented_import():
    source = (
        "import os\n"
        "def f():\n"
        "    x = 1  # a comment on the line before, about something else\n"
        "    import json\n"
        "    # lazy: a reason on the line before\n"
        "    import csv\n"
        "    import re\n"
        "    if x:\n"
        "        import zlib  # lazy: a reason on its line\n"
        "    else:\n"
        "        import gzip\n"
        "    try:\n"
        "        import bz2\n"
        "    except ImportError:\n"
        "        pass\n"
        "    import lzma\n"
    )
    assert uncommented_function_imports(source) == [4, 11, 13, 16]
    nested = (
        "class C:\n"
        "    def m(self):\n"
        "        try:\n"
        "            pass\n"
        "        except ImportError:\n"
        "            import pickle\n"
        "        match self:\n"
        "            case 1:\n"
        "                import shelve\n"
        "        f = lambda: __import__('x')  # not an import statement\n"
        "        s = '# not a comment'\n"
        "        import glob\n"
    )
    assert uncommented_function_imports(nested) == [6, 9, 12]  # in a method, an except block, a case block


def test_every_import_inside_a_function_says_why():
    """Module level unless it costs start-up time (``python -X importtime``) or would close a circle; either
    reason is written beside the import."""
    silent = {
        str(path.relative_to(ROOT)): lines
        for pkg in PACKAGES
        for path in sorted((ROOT / pkg).rglob("*.py"))
        if (lines := uncommented_function_imports(*_parsed(path)))
    }
    assert not silent, f"imports inside functions without a comment saying why (file: lines): {silent}"
