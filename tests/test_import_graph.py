"""The module import graph of ``dicpp`` has no cycle, function-level imports included.

`import_graph` parses every module of the package with `ast` and draws an edge from a
module to each ``dicpp`` module it imports, wherever the import statement sits (module
level, inside a function, inside a ``try``). How a statement becomes edges:

* ``import a.b.c``: an edge to ``a.b.c`` (the deepest part that is a module). The
  parent packages it also initialises are not edges: see the last rule.
* ``from a.b import name``: an edge to ``a.b.name`` when that is a module, else to
  ``a.b``.
* Relative forms (``from . import x``, ``from ..io import results``) are resolved
  against the importing module's package first, then read as above.
* A module importing from a package it belongs to (``from dicpp.campaign import x``
  inside ``dicpp.campaign.job``, or ``from dicpp import __version__`` anywhere) gets an
  edge to the module the package's ``__init__`` takes ``x`` from (followed through
  re-exports), and no edge when the ``__init__`` defines ``x`` itself: a package's
  ``__init__`` always runs before its own submodules, so that edge is one of import
  order Python already fixes, while the edge to the defining module is the real
  dependency (an edge to the ``__init__`` would make every package that re-exports
  its submodules one big cycle).
* Imports under ``if TYPE_CHECKING:`` never run: they are annotations, not edges.
  Imports under ``if __name__ == "__main__":`` run only when the file is the program,
  whose module is ``__main__`` (a command at the edge), not this module: no edges.

`find_cycles` runs Tarjan's strongly connected components over the graph; a
component of two or more modules (or a module importing itself) holds a cycle, and
`cycle_in` names one, module by module, for the failure message.

The checker works on any root (``root``/``package``), so the tests below also run it
on packages made for them, where a cycle must be found. Run on main at 1f92ce5 it
found the two cycles issue 22 names: ``dicpp.campaign.job -> dicpp.campaign.export
-> dicpp.campaign.job`` and ``dicpp.report.beyond -> dicpp.report.division ->
dicpp.report.beyond``.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _modules(root: Path, package: str) -> dict[str, Path]:
    """Module name -> file, for each ``.py`` of ``root/package`` (``__init__``: the package)."""
    out = {}
    for p in sorted((root / package).rglob("*.py")):
        if "__pycache__" in p.parts:
            continue
        parts = p.relative_to(root).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _is_main_guard(test: ast.expr) -> bool:
    """``__name__ == "__main__"``."""
    return (isinstance(test, ast.Compare) and isinstance(test.left, ast.Name)
            and test.left.id == "__name__"
            and any(isinstance(c, ast.Constant) and c.value == "__main__"
                    for c in test.comparators))  # fmt: skip


def _import_nodes(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    """Every import statement of ``tree``, at any depth, but those under ``if TYPE_CHECKING``."""
    found: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.If) and _is_main_guard(node.test):
            return  # run only as the program, whose module is __main__, not this one
        if isinstance(node, ast.Import | ast.ImportFrom):
            found.append(node)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _own_package(name: str, path: Path) -> str:
    """The package a relative import in module ``name`` starts from."""
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def _base(node: ast.ImportFrom, name: str, path: Path) -> str:
    """The absolute module a ``from ... import`` statement names."""
    if node.level == 0:
        return node.module or ""
    base = _own_package(name, path)
    for _ in range(node.level - 1):
        base = base.rpartition(".")[0]
    return f"{base}.{node.module}" if node.module else base


class _Graph:
    def __init__(self, root: Path, package: str) -> None:
        self.files = _modules(root, package)
        self.trees = {m: ast.parse(p.read_text(encoding="utf-8")) for m, p in self.files.items()}

    def _defined_by(self, pkg: str, attr: str, seen: frozenset = frozenset()) -> str | None:
        """The module the package ``pkg``'s ``__init__`` takes ``attr`` from (None: itself)."""
        if f"{pkg}.{attr}" in self.files:
            return f"{pkg}.{attr}"
        if pkg not in self.trees or pkg in seen:
            return None
        for node in _import_nodes(self.trees[pkg]):
            if not isinstance(node, ast.ImportFrom):
                continue
            for a in node.names:
                if (a.asname or a.name) != attr:
                    continue
                src = _base(node, pkg, self.files[pkg])
                if src not in self.files:
                    return None  # taken from outside the package
                if self.files[src].name == "__init__.py":  # a package re-exporting in turn
                    return self._defined_by(src, a.name, seen | {pkg}) or src
                return src
        return None

    def _target(self, importer: str, module: str, attr: str | None) -> str | None:
        """The edge of importing ``attr`` (or the module itself) from ``module``."""
        if attr is not None and f"{module}.{attr}" in self.files:
            return f"{module}.{attr}"
        if module not in self.files:
            return None
        if importer.startswith(module + ".") and attr is not None:
            # from a package of one's own: the module that defines the name (module docstring)
            return self._defined_by(module, attr)
        if importer.startswith(module + "."):
            return None  # `import dicpp` inside dicpp.x: the package already ran
        return module

    def edges(self, package: str) -> dict[str, set[str]]:
        graph: dict[str, set[str]] = {m: set() for m in self.files}
        for name, tree in self.trees.items():
            for node in _import_nodes(tree):
                if isinstance(node, ast.Import):
                    targets = []
                    for a in node.names:
                        parts = a.name.split(".")
                        deepest = next((".".join(parts[:n]) for n in range(len(parts), 0, -1)
                                        if ".".join(parts[:n]) in self.files), None)
                        targets.append(None if deepest is None else
                                       self._target(name, deepest, None))
                else:
                    base = _base(node, name, self.files[name])
                    targets = [self._target(name, base, a.name) for a in node.names]
                graph[name] |= {t for t in targets if t is not None and
                                (t == package or t.startswith(package + "."))}
        return graph


def import_graph(root: Path = ROOT, package: str = "dicpp") -> dict[str, set[str]]:
    """Module -> the modules of ``package`` it imports (rules in the module docstring)."""
    return _Graph(root, package).edges(package)


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components holding a cycle (Tarjan), each sorted.

    >>> find_cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}})
    [['a', 'b']]
    >>> find_cycles({"a": {"b"}, "b": set()}), find_cycles({"a": {"a"}})
    ([], [['a']])
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def strongconnect(v: str) -> None:  # recursion depth: the graph's longest path
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strongconnect(v)
    return sorted(out)


def cycle_in(graph: dict[str, set[str]], component: list[str]) -> list[str]:
    """One cycle through the first module of ``component``: ``[a, b, ..., a]`` (breadth first).

    >>> cycle_in({"a": {"b"}, "b": {"c"}, "c": {"a"}}, ["a", "b", "c"])
    ['a', 'b', 'c', 'a']
    """
    start, members = component[0], set(component)
    prev: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:  # back at the start: walk the predecessors from v
                    path = [v]
                    while path[-1] != start:
                        path.append(prev[path[-1]])
                    return [*reversed(path), start]
                if w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"no cycle through {start}")


def _cycles_text(graph: dict[str, set[str]]) -> str:
    return "\n".join(" -> ".join(cycle_in(graph, c)) for c in find_cycles(graph))


def test_dicpp_has_no_import_cycle():
    graph = import_graph()
    assert "dicpp.campaign.job" in graph and graph["dicpp.campaign.job"], "the scan saw no edge"
    assert not find_cycles(graph), "import cycles:\n" + _cycles_text(graph)


# -- the checker on packages made for it: it finds what it must --------------------------


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / "pkg" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


def test_a_function_level_cycle_is_found(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a.py": "from pkg.b import g\n\ndef f():\n    return g()\n",
        "b.py": "def g():\n    from pkg.a import f  # hidden in a function\n    return f\n",
    })  # fmt: skip
    graph = import_graph(root, "pkg")
    assert find_cycles(graph) == [["pkg.a", "pkg.b"]]
    assert cycle_in(graph, ["pkg.a", "pkg.b"]) == ["pkg.a", "pkg.b", "pkg.a"]


def test_relative_and_dotted_forms_are_edges(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "sub/__init__.py": "",
        "sub/x.py": "from . import y\n",
        "sub/y.py": "from ..z import thing\n",
        "z.py": "import pkg.sub.x\nthing = 1\n",
    })  # fmt: skip
    graph = import_graph(root, "pkg")
    assert graph["pkg.sub.x"] == {"pkg.sub.y"}
    assert graph["pkg.sub.y"] == {"pkg.z"}
    assert graph["pkg.z"] == {"pkg.sub.x"}
    assert find_cycles(graph) == [["pkg.sub.x", "pkg.sub.y", "pkg.z"]]


def test_own_package_imports_resolve_to_the_defining_module(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "from pkg.a import f\nfrom pkg.b import g\nVERSION = '1'\n",
        "a.py": "from pkg import VERSION\n",     # defined by the __init__: no edge
        "b.py": "def g():\n    from pkg import f\n",  # re-exported: an edge to pkg.a
        "c.py": "import pkg\nfrom pkg import b\n",
    })  # fmt: skip
    graph = import_graph(root, "pkg")
    assert graph["pkg"] == {"pkg.a", "pkg.b"}
    assert graph["pkg.a"] == set()
    assert graph["pkg.b"] == {"pkg.a"}
    assert graph["pkg.c"] == {"pkg.b"}
    assert find_cycles(graph) == []


def test_type_checking_imports_are_not_edges(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.b import B\n",
        "b.py": "from pkg.a import thing\n",
    })  # fmt: skip
    graph = import_graph(root, "pkg")
    assert graph["pkg.a"] == set() and find_cycles(graph) == []


def test_main_guard_imports_are_not_edges_but_a_function_inside_one_is_seen(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a.py": 'if __name__ == "__main__":\n    from pkg.b import main\n',
        "b.py": "from pkg.a import thing\n",
        "c.py": "def f():\n    from pkg.d import x\n",
        "d.py": "import pkg.c\n",
    })  # fmt: skip
    graph = import_graph(root, "pkg")
    assert graph["pkg.a"] == set()
    assert find_cycles(graph) == [["pkg.c", "pkg.d"]]  # the guard hides only itself
