"""The import graph of ``optim`` and ``models``: no circles, and physics that imports nothing of ``optim``.

Read from the source with ``ast``: imports at module level and inside functions alike (not those
under ``if TYPE_CHECKING:``, which never run), relative imports resolved, and the packages a dotted import runs (``import a.b.c`` runs ``a/__init__`` and
``a/b/__init__`` first). A circle is reported as the chain of modules with the line of each import.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("optim", "models")


def _modules() -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package's __init__)."""
    out = {}
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            is_pkg = parts[-1] == "__init__"
            out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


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


def import_graph() -> dict[str, dict[str, int]]:
    """Module -> {module it imports: line of the first such import}, within ``PACKAGES``."""
    modules = _modules()
    graph: dict[str, dict[str, int]] = {m: {} for m in modules}
    for name, (path, is_pkg) in modules.items():
        here = name if is_pkg else name.rpartition(".")[0]
        for node in _executed(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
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
