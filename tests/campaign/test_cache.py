"""The code hashes of the stage cache and of the resume check cover what they must.

A module left out of `dicpp.campaign.cache.PLANNING_SOURCES` could change a cached
stage's value without invalidating it; a file left out of
`dicpp.campaign.provenance.RESULT_SOURCES` could change the stored results while a
job still counts as up to date.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path

import dicpp.campaign.cache as cache
from dicpp.campaign.cache import PLANNING_SOURCES, cache_dir, code_files, code_hash
from dicpp.campaign.provenance import RESULT_SOURCES, code_version

PACKAGE = Path(__file__).resolve().parents[2] / "dicpp"


def _module_file(module: str) -> Path | None:
    rel = Path(*module.split(".")[1:])
    for candidate in ((PACKAGE / rel).with_suffix(".py"), PACKAGE / rel / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imported_files(path: Path) -> set[Path]:
    """The dicpp files ``path`` imports, at module level or deferred, and their packages."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
        for name in names:
            parts = name.split(".")
            if parts[0] != "dicpp":
                continue
            for n in range(1, len(parts) + 1):  # importing a.b.c runs a and a.b too
                f = _module_file(".".join(parts[:n]))
                if f is not None:
                    found.add(f)
    return found


def _closure(start: Path) -> set[str]:
    """Every dicpp file ``start`` runs when imported, relative to the package."""
    seen, todo = set(), [start]
    while todo:
        f = todo.pop()
        if f not in seen:
            seen.add(f)
            todo.extend(_imported_files(f) - seen)
    return {f.relative_to(PACKAGE).as_posix() for f in seen}


def test_stage_cache_hash_covers_every_module_a_cached_stage_runs():
    covered = set(code_files(PLANNING_SOURCES))
    assert "campaign/cache.py" in covered  # the contexts it makes and the entries' keys
    needed = _closure(PACKAGE / "campaign" / "cache.py")
    assert {"planning/zones.py", "geometry/_theta_kernels.py", "tsp/__init__.py"} <= needed
    assert needed <= covered, f"not in the stage cache's hash: {sorted(needed - covered)}"
    # the layers above never change a plan, and are left out so that editing them
    # keeps the cache
    assert not any(f.startswith(("io/", "report/")) for f in covered)


def test_resume_hash_covers_the_result_writers_and_the_mcap_schemas():
    covered = set(code_files(RESULT_SOURCES))
    assert set(code_files(PLANNING_SOURCES)) <= covered
    for rel in ("io/results.py", "campaign/rows.py", "campaign/job.py"):
        assert rel in covered
    schemas = sorted(p.relative_to(PACKAGE).as_posix()
                     for p in (PACKAGE / "io" / "mcap_log" / "schemas").glob("*.json"))
    assert schemas and set(schemas) <= covered
    # every file of the package below the report (the report and the command line sit
    # above the results), bar the maps (their content is hashed by env_hash) and
    # compiled caches
    below_report = {
        p.relative_to(PACKAGE).as_posix()
        for p in PACKAGE.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
        and not p.relative_to(PACKAGE).as_posix().startswith(("report/", "cli/", "world/data/"))
    }  # fmt: skip
    assert below_report <= covered, sorted(below_report - covered)
    assert code_version()["source_hash"] == code_hash(RESULT_SOURCES)


def test_code_hash_reads_every_listed_file(tmp_path, monkeypatch):
    (tmp_path / "a.json").write_text("{}")
    (tmp_path / "m.py").write_text("x = 1\n")
    monkeypatch.setattr(cache, "_PACKAGE", tmp_path)
    assert code_files(("*.json", "*.py")) == ["a.json", "m.py"]
    before = cache.code_hash.__wrapped__(("*.json",))
    (tmp_path / "a.json").write_text('{"changed": true}')
    assert cache.code_hash.__wrapped__(("*.json",)) != before


def test_an_empty_cache_variable_counts_as_unset(monkeypatch):
    monkeypatch.setenv("DICPP_CACHE", "")
    assert cache_dir() == Path("results") / "cache"
    monkeypatch.setenv("DICPP_CACHE", "  ")
    assert cache_dir("") == cache_dir(None) == Path("results") / "cache"
    monkeypatch.setenv("DICPP_CACHE", "/shared/c")
    assert cache_dir() == Path("/shared/c") and cache_dir(" ") == Path("/shared/c")
    assert cache_dir(os.fspath("/mine")) == Path("/mine")
