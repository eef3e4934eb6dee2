"""numba's cache follows every kernel source: an edit anywhere can never load stale code.

`dicpp._jit.kernel` caches compiled kernels in a directory named by a digest
of all kernel sources. Checked here on temporary copies (never by editing the
package): the digest changes with any kernel byte and only then, every kernel of the
package is cached there, and end to end a kernel calling one from another file picks
up that file's edit, where numba's own cache keeps the old machine code.
"""

from __future__ import annotations

import ast
import importlib
import logging
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import pytest
from numba.core.registry import CPUDispatcher

from dicpp import _jit
from dicpp._jit import kernel, kernel_cache_dir, kernel_sources, sources_digest


@pytest.fixture()
def package_copy(tmp_path):
    """A copy of the package's kernel sources and one plain module, in their folders."""
    root = tmp_path / "dicpp"
    for path in kernel_sources() + [_jit.PACKAGE_DIR / "geometry" / "sensing.py"]:
        dest = root / path.relative_to(_jit.PACKAGE_DIR)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, dest)
    return root


def test_the_digest_changes_with_any_kernel_byte_and_only_then(package_copy):
    before = sources_digest(package_copy)
    assert before == sources_digest(_jit.PACKAGE_DIR)  # the copy holds every kernel source
    sensing = package_copy / "geometry" / "sensing.py"
    sensing.write_text(sensing.read_text() + "\n# not a kernel\n")
    assert sources_digest(package_copy) == before
    segment = package_copy / "geometry" / "_segment_kernels.py"
    source = segment.read_bytes()
    segment.write_bytes(source.replace(b"Z_EPS = 1e-9", b"Z_EPS = 1e-8"))
    edited = sources_digest(package_copy)
    assert edited != before
    assert kernel_cache_dir(package_copy, base=Path("/c")) == Path(f"/c/numba-{edited}")
    segment.write_bytes(source)
    assert sources_digest(package_copy) == before  # the bytes, not the file's times
    (package_copy / "planning" / "_new_kernels.py").write_text("X = 1\n")
    assert sources_digest(package_copy) != before


def test_kernel_sources_are_the_kernel_modules():
    rel = {p.relative_to(_jit.PACKAGE_DIR).as_posix() for p in kernel_sources()}
    assert {
        "geometry/_segment_kernels.py",
        "geometry/_sensing_kernels.py",
        "geometry/_theta_kernels.py",
        "planning/_tour_kernels.py",
        "planning/_artgallery_kernels.py",
        "tsp/_kernels.py",
    } <= rel
    assert not any("reference" in r for r in rel)


def _dispatchers(module):
    return [v for v in vars(module).values() if isinstance(v, CPUDispatcher)]


@pytest.mark.parametrize(
    "name",
    [
        "dicpp.geometry._segment_kernels",
        "dicpp.geometry._sensing_kernels",
        "dicpp.geometry._theta_kernels",
        "dicpp.planning._tour_kernels",
        "dicpp.planning._artgallery_kernels",
    ],
)
def test_every_kernel_is_cached_under_the_digest(name):
    module = importlib.import_module(name)
    found = _dispatchers(module)
    assert found
    home = str(kernel_cache_dir())
    for disp in found:
        assert disp._cache._cache_path.startswith(home), disp


def test_kernel_modules_import_only_what_the_digest_covers():
    # numba freezes globals into the machine code, so a kernel may only read
    # modules whose changes reach the digest (or the standard library and numba).
    allowed = {"numpy", "numba", "math", "__future__"}
    for path in kernel_sources():
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module]
            for n in names:
                top = n.split(".")[0]
                own = n.startswith("dicpp.") and (n.endswith("kernels") or n.endswith("._jit"))
                assert top in allowed or own, f"{path.name} imports {n}"


CALLEE = """
from pathlib import Path
from dicpp._jit import kernel, kernel_cache_dir
import numba

CACHE = kernel_cache_dir(Path(__file__).parent)
jit = kernel(cache_dir=CACHE) if {ours} else numba.njit(cache=True)

@jit
def f():
    return {value}
"""

CALLER = """
from pkg._a_kernels import jit, f

@jit
def g():
    return f() + 10
"""


def _run(root: Path) -> int:
    code = "from pkg._b_kernels import g; print(g())"
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True
    )
    return int(out.stdout.strip())


@pytest.mark.parametrize("ours", [True, False], ids=["kernel", "plain-numba"])
def test_an_edit_to_a_callee_file_reaches_its_cached_caller(tmp_path, ours):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "_b_kernels.py").write_text(textwrap.dedent(CALLER))
    callee = pkg / "_a_kernels.py"
    callee.write_text(CALLEE.format(ours=ours, value=1))
    assert _run(tmp_path) == 11
    callee.write_text(CALLEE.format(ours=ours, value=2))
    # numba stamps g's cache with its own file, unchanged: alone, it loads the old f.
    assert _run(tmp_path) == (12 if ours else 11)


# -- what a compile says -------------------------------------------------------------------


def _twice(x):
    return 2 * x


def _jit_lines(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == "dicpp._jit"]


def test_a_compile_into_a_new_cache_is_announced_and_a_load_is_silent(
    tmp_path, caplog, monkeypatch
):
    where = tmp_path / "numba-new"
    monkeypatch.setattr(_jit, "_PROGRESS_EVERY", 0.0)  # a progress line after each compile
    with caplog.at_level(logging.INFO, logger="dicpp._jit"), _jit.reporting_compiles(where):
        assert kernel(cache_dir=where)(_twice)(3) == 6
    lines = _jit_lines(caplog)
    assert lines[0] == (f"compiling the numba kernels once into {where} "
                        "(later runs load them from there)")
    assert re.fullmatch(r"numba kernels compiled so far: 1 in \d+ s", lines[1])
    assert re.fullmatch(rf"compiled 1 numba kernels in \d+ s into {re.escape(str(where))}",
                        lines[2])
    assert len(lines) == 3
    assert _jit.compiles(where).count == 1 and _jit.compiles(where).seconds > 0

    caplog.clear()  # a second dispatcher of the same function loads the cached code
    with caplog.at_level(logging.INFO, logger="dicpp._jit"), _jit.reporting_compiles(where):
        again = kernel(cache_dir=where)(_twice)
        assert again(4) == 8
    assert _jit_lines(caplog) == []
    assert sum(again.stats.cache_hits.values()) == 1
    assert _jit.compiles(where).count == 1


def test_a_cache_in_use_names_the_kernel_compiled_for_new_types(tmp_path, caplog):
    first = tmp_path / "numba-a"
    kernel(cache_dir=first)(_twice)(1)
    copy = tmp_path / "numba-b"
    shutil.copytree(first, copy)  # a cache holding the int64 version
    with caplog.at_level(logging.INFO, logger="dicpp._jit"):
        f = kernel(cache_dir=copy)
        g = f(_twice)
        assert g(2) == 4  # loaded
        assert _jit_lines(caplog) == []
        assert g(2.5) == 5.0  # float64: not in the cache
    assert _jit_lines(caplog) == [f"compiling numba kernel _twice for new argument types "
                                  f"into {copy}"]


def test_other_numba_functions_are_not_reported(tmp_path, caplog):
    with caplog.at_level(logging.INFO, logger="dicpp._jit"):
        assert numba.njit(_twice)(5) == 10
    assert _jit_lines(caplog) == []
