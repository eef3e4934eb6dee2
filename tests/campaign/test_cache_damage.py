"""A stage-cache entry damaged on disk is detected and recomputed, never used.

Each test computes an entry, damages its ``output.pkl`` the way a full disk, a
killed copy or a hand edit would, and checks that the next call computes the stage
again (it is in ``cold``), returns what the first computation returned and leaves a
readable entry behind. The lock files come from `filelock`.
"""

from __future__ import annotations

import logging
import pickle
from pathlib import Path

import joblib
import numpy as np
import pytest

import dicpp.campaign.cache as cache_mod
from dicpp.campaign.cache import StageCache
from tests.maps import hand_env


def _entries(root: Path, func: str) -> list[Path]:
    return sorted(p for p in root.rglob("output.pkl") if func in p.parts)


@pytest.fixture
def computed(tmp_path):
    """A cache with the coverage entry of hand_env at level 2 (85 deg) on disk."""
    env = hand_env()
    cache = StageCache(tmp_path / "cache")
    cov, sec = cache.coverage(env, 85.0, 2)
    (entry,) = _entries(cache.path, "_coverage_entry")
    return env, cache, cov, sec, entry


def _again(env, path: Path):
    fresh = StageCache(path)  # a new process's view of the same folder
    cov, sec = fresh.coverage(env, 85.0, 2)
    return fresh, cov, sec


@pytest.mark.parametrize(
    "damage",
    [
        pytest.param(lambda b: b[: len(b) // 2], id="truncated"),
        pytest.param(lambda b: b"", id="empty"),
        pytest.param(lambda b: bytes(x ^ 0xFF for x in b[:64]) + b[64:], id="garbled-header"),
    ],
)
def test_a_damaged_entry_is_recomputed(computed, damage, caplog):
    env, cache, cov, _, entry = computed
    entry.write_bytes(damage(entry.read_bytes()))
    with caplog.at_level(logging.WARNING):
        fresh, cov2, _ = _again(env, cache.path)
    assert fresh.cold == {"sensing"}  # computed again, not read
    assert (cov2.matrix != cov.matrix).nnz == 0
    # the one warning line joblib's traceback was turned into
    lines = [r.getMessage() for r in caplog.records if "stage cache" in r.getMessage()]
    assert lines and all("\n" not in ln for ln in lines)
    assert "unreadable entry recomputed" in lines[0]
    # the entry was replaced by a good one: the next reader takes it without computing
    third, cov3, _ = _again(env, cache.path)
    assert third.cold == set() and (cov3.matrix != cov.matrix).nnz == 0


def test_an_entry_holding_something_else_is_recomputed(computed, caplog):
    env, cache, cov, sec, entry = computed
    joblib.dump({"not": "a coverage"}, entry)  # readable, but not what the stage returns
    with caplog.at_level(logging.WARNING):
        fresh, cov2, _ = _again(env, cache.path)
    assert fresh.cold == {"sensing"}
    assert (cov2.matrix != cov.matrix).nnz == 0
    assert any("holds dict, not a Coverage; recomputed" in r.getMessage() for r in caplog.records)
    assert isinstance(joblib.load(entry), tuple)  # stored again
    third, _, _ = _again(env, cache.path)
    assert third.cold == set()


def test_an_unreadable_entry_is_recomputed(computed):
    env, cache, cov, _, entry = computed
    entry.unlink()
    entry.symlink_to(entry.parent / "gone.pkl")  # a name whose content cannot be read
    fresh, cov2, _ = _again(env, cache.path)
    assert fresh.cold == {"sensing"} and (cov2.matrix != cov.matrix).nnz == 0
    assert not entry.is_symlink() and isinstance(joblib.load(entry), tuple)


def test_an_entry_of_another_code_version_is_never_used(computed, monkeypatch):
    env, cache, cov, _, entry = computed
    # poison the stored entry: if it were used, the result would be the poison
    bad = (cov.__class__.__new__(cov.__class__), 123.0)
    joblib.dump(bad, entry)
    monkeypatch.setattr(cache_mod, "code_hash", lambda *a: "another-version")
    fresh, cov2, _ = _again(env, cache.path)
    assert fresh.cold == {"sensing"} and (cov2.matrix != cov.matrix).nnz == 0
    assert len(_entries(cache.path, "_coverage_entry")) == 2  # a new key beside the old


def test_an_entry_is_computed_under_a_filelock_lock(computed):
    _, cache, *_ = computed
    from filelock import FileLock, Timeout

    key = {"any": "entry"}
    with cache._lock("coverage", key):  # while one holder has it, no other can take it
        path = cache.path / "locks" / f"coverage-{joblib.hash(key)}.lock"
        with pytest.raises(Timeout):
            FileLock(path, timeout=0.05, is_singleton=False).acquire()
    with FileLock(path, timeout=0):  # released on leaving the block
        pass


def test_a_pickled_context_drops_the_cache_handle(tmp_path):
    env = hand_env()
    cache = StageCache(tmp_path / "c")
    ctx, _ = cache.zone_stage(env, 85.0, levels=[1], options=cache_mod.DEFAULT_OPTIONS)
    again = pickle.loads(pickle.dumps(ctx))
    assert again.coverage_source is None and ctx.coverage_source.func == cache.coverage
    assert np.array_equal(again.env.occ, env.occ)


def test_a_cache_context_asks_the_cache_once_per_level_and_keeps_its_seconds(tmp_path):
    """The coverage the stage cache injects is the cached entry's, with the cold seconds;
    planning asks for it through the context's ``coverage_source`` only once per level."""
    from dicpp.geometry.sensing import coverage

    env = hand_env()
    cache = StageCache(tmp_path / "c")
    calls = []
    inner = cache.coverage

    def counted(e, a, k):
        calls.append(k)
        return inner(e, a, k)

    cache.coverage = counted
    ctx = cache.context(env, 85.0)
    first = ctx.coverage(2)
    assert ctx.coverage(2) is first and calls == [2]
    assert (first.matrix != coverage(env, 2, 85.0).matrix).nnz == 0
    _, seconds = inner(env, 85.0, 2)  # the entry on disk: its seconds are the cold ones
    assert ctx.coverage_seconds[2] == seconds
    assert cache.cold == {"sensing"}
