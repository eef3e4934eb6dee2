"""The shape of the package: layers import only downward, modules and functions stay short.

The layers, bottom to top (docs/concepts.md, "Module map"): the error tree, the shared checks,
atomic writes, the kernel decorator, progress lines and the solvers' lifecycles
(`dicpp._solvers`); the environment model and
the TSP engine; geometry; planning; io; the campaign; the report. A module may import
its own layer and the layers below it, never one above, so data flows one way and
each floor can be read alone. The library never imports Hydra: the front end (run.py)
composes the configuration.

Every command lives in the top floor, `dicpp.cli` (``dicpp show`` and ``python -m
dicpp.world show --division auto`` run the planners' division search from
`dicpp.cli.world`). A package's ``__main__`` module is an alias of one of them, an edge
like run.py: it may import any layer, and no library module may import a ``__main__``
module, so no library code depends on a command. So may a module's ``if __name__ ==
"__main__":`` block, which runs only when the file is the program.

A layer imports another one through its public modules, with one exception: a kernel
module imports the segment test of `dicpp.geometry` privately, so that numba inlines
it (`dicpp.planning._tour_kernels` imports `dicpp.geometry._segment_kernels`, and its
twin `dicpp.planning._tour_reference` imports `dicpp.geometry._segment_reference`;
see `dicpp._jit`).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from tests.test_import_graph import _is_main_guard  # one reading of the guard

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "dicpp"

#: Layer of each top-level unit of the package; higher numbers sit higher.
LAYERS = {
    "dicpp.errors": 0,
    "dicpp._validators": 1,
    "dicpp._atomic": 1,
    "dicpp._jit": 1,
    "dicpp._progress": 1,
    "dicpp._solvers": 1,
    "dicpp": 1,
    "dicpp.world": 2,
    "dicpp.tsp": 2,
    "dicpp.geometry": 3,
    "dicpp.planning": 4,
    "dicpp.io": 5,
    "dicpp.campaign": 6,
    "dicpp.report": 7,
    "dicpp.cli": 8,
}
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _unit(module: str) -> str:
    """The layer unit a module belongs to: its top-level subpackage or module."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else "dicpp"


def _walk(node: ast.AST):
    """`ast.walk` without the ``__main__`` guards: run as a program the module is
    ``__main__``, a command at the edge like a ``__main__.py`` (the alias ``python -m
    dicpp.campaign.export`` of `dicpp.cli.export`), not the library module."""
    yield node
    for child in ast.iter_child_nodes(node):
        if not (isinstance(child, ast.If) and _is_main_guard(child.test)):
            yield from _walk(child)


def _imports(path: Path) -> set[str]:
    """Every dicpp module ``path`` imports, at module level or deferred in a function."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in _walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
            # `from dicpp import errors` names a module, not an attribute
            found |= {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in found if m == "dicpp" or m.startswith("dicpp.")}


def _resolves(module: str) -> bool:
    rel = Path(*module.split("."))
    return (ROOT / rel).with_suffix(".py").is_file() or (ROOT / rel / "__init__.py").is_file()


def test_every_unit_has_a_layer():
    units = {_unit(_name(p)) for p in _modules()}
    assert units <= set(LAYERS), f"units without a layer: {sorted(units - set(LAYERS))}"


def test_layers_import_only_downward():
    upward = []
    for path in _modules():
        if path.name == "__main__.py":
            continue  # a command, an edge: it may import every layer (module docstring)
        here = _name(path)
        mine = LAYERS[_unit(here)]
        for target in sorted(_imports(path)):
            if not _resolves(target):
                continue  # an attribute (`from dicpp import __version__`), checked by its module
            unit = _unit(target)
            if unit != _unit(here) and LAYERS[unit] >= mine:
                upward.append(f"{here} imports {target}")
    assert not upward, "imports that do not go downward:\n" + "\n".join(upward)


def test_no_module_imports_a_command():
    """``__main__`` modules are commands at the edge: only the entry points may import one."""
    found = [
        f"{_name(path)} imports {target}"
        for path in _modules()
        if _unit(_name(path)) != "dicpp.cli"
        for target in sorted(_imports(path))
        if target.split(".")[-1] == "__main__"
    ]
    assert not found, "imports of a __main__ module:\n" + "\n".join(found)


def test_the_checker_sees_an_import_of_a_command(tmp_path):
    src = tmp_path / "m.py"
    src.write_text("def f():\n    from dicpp.world.__main__ import main\n")
    assert "dicpp.world.__main__" in _imports(src)


def test_the_checker_sees_an_upward_import(tmp_path):
    """The import scan finds deferred imports too (a check that cannot fail is no check)."""
    src = tmp_path / "m.py"
    src.write_text("def f():\n    from dicpp.report import build\n    import dicpp.io.results\n")
    assert _imports(src) >= {"dicpp.report", "dicpp.report.build", "dicpp.io.results"}


def _docstring(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""


def test_modules_stay_short_or_say_why():
    long = []
    for path in _modules():
        n = len(path.read_text(encoding="utf-8").splitlines())
        if n > MAX_MODULE_LINES and f"{MAX_MODULE_LINES} lines" not in _docstring(path):
            long.append(f"{path.relative_to(ROOT)}: {n} lines")
    assert not long, "modules over 500 lines without a reason in their docstring:\n" + "\n".join(
        long
    )


def _body_lines(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of a function from its first statement after the docstring to its end."""
    body = fn.body
    if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None),
                                                             ast.Constant):
        body = body[1:] or body
    return fn.end_lineno - body[0].lineno + 1


def test_functions_stay_short():
    long = []
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = _body_lines(node)
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}: {n} lines")
    assert not long, "functions over 80 lines (docstring aside):\n" + "\n".join(long)


@pytest.mark.parametrize("blocked", ["hydra", "omegaconf"])
def test_library_imports_without_the_front_end(blocked):
    """Every dicpp module imports with Hydra and OmegaConf made unimportable."""
    names = [_name(p) for p in _modules() if p.name != "__main__.py"]
    code = (
        f"import sys; sys.modules[{blocked!r}] = None\n"
        "import importlib\n"
        f"for n in {names!r}:\n"
        "    importlib.import_module(n)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-2000:]
