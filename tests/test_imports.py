"""carrt's import graph has no cycle: no two modules import each other, directly or around a
loop (docs/ARCHITECTURE.md, "Modules": a module imports only from its own layer or below).

Every import counts, wherever it is written: at module level, inside a function, under
`if TYPE_CHECKING:`. A function-local import breaks a cycle at import time, not in the design:
the modules still need each other. The graph is read from the source with `ast`, not by
importing, so that it sees every import whatever runs.

An edge goes to the module an import names, as import-linter and pydeps draw it: `import a.b`
and `from a.b import name` to `a.b` (to `a.b.name` when that is a module), a relative import
resolved against the importing module's package. The package `__init__` that Python runs on
the way to a submodule is not an edge of its own: otherwise every module of a package whose
`__init__` imports its submodules would sit in a loop with its siblings.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "carrt"


def module_names(root: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package under `root`: dotted name -> its file."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imported(
    node: ast.Import | ast.ImportFrom, module: str, is_package: bool, modules: dict
) -> Iterator[str]:
    """The package's modules an import statement names, relative ones resolved: `from a
    import b` names a.b when that is a module, else a."""
    if isinstance(node, ast.Import):
        for alias in node.names:
            if alias.name in modules:
                yield alias.name
        return
    base = node.module or ""
    if node.level:
        package = module.split(".") if is_package else module.split(".")[:-1]
        up = package[: len(package) - (node.level - 1)]
        base = ".".join([*up, base] if base else up)
    for alias in node.names:
        if f"{base}.{alias.name}" in modules:
            yield f"{base}.{alias.name}"
        elif base in modules:
            yield base


def import_graph(root: Path = PACKAGE) -> dict[str, dict[str, list[str]]]:
    """module -> {module it imports: where (file:line, and the function it is in)}, for the
    package's own modules."""
    modules = module_names(root)
    graph: dict[str, dict[str, list[str]]] = {name: {} for name in modules}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        is_package = path.name == "__init__.py"
        # every node's enclosing function (the innermost), to say where a local import is
        scopes: dict[ast.AST, str] = {}
        for outer in ast.walk(tree):
            if isinstance(outer, ast.FunctionDef | ast.AsyncFunctionDef):
                for inner in ast.walk(outer):
                    if inner is not outer:
                        scopes[inner] = outer.name
        for node in ast.walk(tree):
            if not isinstance(node, ast.Import | ast.ImportFrom):
                continue
            where = f"{path.relative_to(root.parent)}:{node.lineno}"
            if node in scopes:
                where += f" (in {scopes[node]})"
            for target in dict.fromkeys(_imported(node, name, is_package, modules)):
                if target != name:
                    graph[name].setdefault(target, []).append(where)
    return graph


def strongly_connected(graph: dict[str, dict[str, list[str]]]) -> list[list[str]]:
    """The graph's strongly connected components of two modules or more (Tarjan's)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def shortest_cycle(graph: dict[str, dict[str, list[str]]], component: list[str]) -> list[str]:
    """A shortest loop through the component's first module, within the component."""
    inside = set(component)
    start = component[0]
    came_from: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v]):
                if w not in inside:
                    continue
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(came_from[path[-1]])
                    return [start, *reversed(path[:-1]), start]
                if w not in came_from:
                    came_from[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{component} is not a loop")


def describe(graph: dict[str, dict[str, list[str]]], cycle: list[str]) -> str:
    return "\n".join(
        f"  {a} -> {b}   ({'; '.join(graph[a][b])})" for a, b in zip(cycle, cycle[1:], strict=False)
    )


def test_carrts_modules_import_no_loop():
    graph = import_graph()
    loops = strongly_connected(graph)
    message = "\n".join(
        f"import cycle among {', '.join(c)}:\n{describe(graph, shortest_cycle(graph, c))}"
        for c in loops
    )
    assert not loops, message


def test_the_view_does_not_import_the_simulator():
    """The Simulator builds its view; the view reads what it is given (`MapSource`), which
    the Simulator is."""
    from carrt.sim import Simulator
    from carrt.view import FirstPersonView, MapSource

    assert "carrt.sim" not in import_graph()["carrt.view"]
    sim = Simulator.make("CARRT/DualHallway-v0", 0)
    assert isinstance(sim, MapSource)
    assert isinstance(sim.fpv, FirstPersonView) and sim.fpv.sim is sim


# -- the graph reader itself: it must see what it is meant to see ---------------------------------


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "pkg"
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


@pytest.mark.parametrize(
    "b_imports_a",
    [
        "from pkg import a",
        "import pkg.a",
        "from . import a",
        "from pkg.a import thing",
        "from .a import thing",
        "def f():\n    from pkg.a import thing\n",
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.a import thing\n",
        "class C:\n    def m(self):\n        import pkg.a\n",
    ],
)
def test_every_form_of_import_makes_an_edge(tmp_path, b_imports_a):
    root = _package(
        tmp_path, {"__init__.py": "", "a.py": "from pkg.b import x\n", "b.py": b_imports_a}
    )
    graph = import_graph(root)
    assert "pkg.a" in graph["pkg.b"], graph
    assert strongly_connected(graph) == [["pkg.a", "pkg.b"]]


def test_from_a_package_import_a_name_and_a_module_makes_both_edges(tmp_path):
    root = _package(
        tmp_path,
        {
            "__init__.py": "",
            "p/__init__.py": "x = 1\n",
            "p/m.py": "",
            "a.py": "from pkg.p import x, m\n",
        },
    )
    assert set(import_graph(root)["pkg.a"]) == {"pkg.p", "pkg.p.m"}


def test_a_loop_of_three_is_printed_in_order(tmp_path):
    root = _package(
        tmp_path,
        {
            "__init__.py": "",
            "sub/__init__.py": "from .c import z\n",
            "a.py": "import pkg.sub.c\n",
            "b.py": "def f():\n    from pkg import a\n",
            "sub/c.py": "from ..b import f\n",
        },
    )
    graph = import_graph(root)
    (component,) = strongly_connected(graph)
    assert component == ["pkg.a", "pkg.b", "pkg.sub.c"]
    assert shortest_cycle(graph, component) == ["pkg.a", "pkg.sub.c", "pkg.b", "pkg.a"]
    assert "(in f)" in describe(graph, shortest_cycle(graph, component))


def test_a_package_reached_through_is_no_edge(tmp_path):
    """`pkg/__init__` imports its submodule `a`; `a` importing its sibling `b` by its full name
    is no loop through the package."""
    root = _package(
        tmp_path,
        {"__init__.py": "from pkg.a import x\n", "a.py": "import pkg.b\n", "b.py": "y = 1\n"},
    )
    assert strongly_connected(import_graph(root)) == []
