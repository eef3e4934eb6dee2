"""The bit-parallel test lists (64 viewpoints of a row word at once) give the CSR of the
lists one viewpoint at a time, of one walk per ray, and of the exact definition.

Three compiled implementations of one function and its plain-Python twin, over the same
arguments: `_coverage_csr_words` (what `coverage` uses on full levels),
`_coverage_csr_lists`, `_coverage_csr_exact` (one `segment_free_from_end` walk per ray)
and `dicpp.geometry._sensing_reference.coverage_csr` (the rational definition).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dicpp.geometry import _sensing_kernels, _sensing_reference
from dicpp.geometry.sensing import coverage, ground_radius
from dicpp.world import Environment
from tests.geometry.test_sensing import _adversarial_maps, _assert_same_csr, _csr

WORDS = _sensing_kernels._coverage_csr_words
LISTS = _sensing_kernels._coverage_csr_lists
EXACT = _sensing_kernels._coverage_csr_exact
REFERENCE = _sensing_reference.coverage_csr


@st.composite
def _maps(draw):
    """Small maps with thin walls, single voxels, stacked roofs, uneven levels; the
    radius often on a lattice distance, so that rays graze voxel edges and corners."""
    k = draw(st.integers(2, 5))
    rows, cols = draw(st.integers(1, 12)), draw(st.integers(1, 70))
    occ = np.zeros((k, rows, cols), bool)
    for _ in range(draw(st.integers(0, 8))):
        kind = draw(st.sampled_from(["voxel", "wall", "roof", "block"]))
        i, j = draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1))
        lev = draw(st.integers(0, k - 1))
        if kind == "voxel":
            occ[lev, i, j] = True
        elif kind == "wall":  # one cell thick, along a row or a column, some levels
            n = draw(st.integers(1, max(rows, cols)))
            top = draw(st.integers(lev, k - 1)) + 1
            if draw(st.booleans()):
                occ[lev:top, i, j : j + n] = True
            else:
                occ[lev:top, i : i + n, j] = True
        elif kind == "roof":  # a slab over free ground
            h, w = draw(st.integers(1, 5)), draw(st.integers(1, 9))
            occ[max(lev, 1), i : i + h, j : j + w] = True
        else:
            h, w = draw(st.integers(1, 4)), draw(st.integers(1, 6))
            occ[: lev + 1, i : i + h, j : j + w] = True
    occ[:, 0, 0] = False
    steps = draw(st.lists(st.sampled_from([0.5, 1.0, 1.25, 2.0, 2.5]), min_size=k - 1,
                          max_size=k - 1))  # fmt: skip
    heights = np.concatenate([[0.0], np.cumsum(steps)])
    env = Environment(occ, heights, cell_m=1.0)
    level = draw(st.integers(1, k - 1))
    lattice = [1.0, np.sqrt(2.0), 2.0, np.sqrt(5.0), np.sqrt(8.0), 3.0, np.sqrt(13.0), 5.0]
    radius = draw(st.sampled_from(lattice) | st.floats(0.3, 9.0))
    return env, level, float(radius)


@settings(max_examples=50, deadline=None)
@given(_maps(), st.randoms(use_true_random=False))
def test_words_give_the_walks_csr_on_adversarial_maps(case, rnd):
    env, level, radius = case
    vp = np.argwhere(~env.occ[level]).astype(np.int64)
    want = _csr(EXACT, env, level, radius, vp)
    _assert_same_csr(_csr(WORDS, env, level, radius, vp), want)
    _assert_same_csr(_csr(LISTS, env, level, radius, vp), want)
    # any order and any subset of the viewpoints: a CSR row per viewpoint, as given
    order = list(range(len(vp)))
    rnd.shuffle(order)
    some = vp[order[: max(1, len(order) // 2)]]
    _assert_same_csr(_csr(WORDS, env, level, radius, some), _csr(EXACT, env, level, radius, some))


@settings(max_examples=25, deadline=None)
@given(_maps())
def test_words_give_the_definitions_csr(case):
    env, level, radius = case
    radius = min(radius, 4.0)  # the rational reference is slow
    _assert_same_csr(
        _csr(WORDS, env, level, radius), _csr(REFERENCE, env, level, radius)
    )


@pytest.mark.parametrize("name", ["walls", "pillars", "strip"])
def test_words_on_the_hand_made_adversarial_maps(name):
    env = _adversarial_maps()[name]
    for level in range(1, env.n_levels):
        for radius in (1.0, np.sqrt(2.0), np.sqrt(5.0), 3.7, 5.0, np.sqrt(50.0), np.sqrt(68.0)):
            _assert_same_csr(
                _csr(WORDS, env, level, radius), _csr(EXACT, env, level, radius)
            )


def test_words_in_small_result_blocks_and_with_a_ground_numbered_at_random(monkeypatch):
    env = _adversarial_maps()["walls"]
    rng = np.random.default_rng(3)
    ground = np.argwhere(env.free_ground)
    gidx = np.full(env.shape, -1, np.int64)
    gidx[ground[:, 0], ground[:, 1]] = rng.permutation(len(ground))
    vp = np.argwhere(~env.occ[2]).astype(np.int64)
    want = _csr(EXACT, env, 2, 6.5, vp, gidx)
    _assert_same_csr(_csr(WORDS, env, 2, 6.5, vp, gidx), want)
    monkeypatch.setattr(_sensing_kernels, "_WORD_RESULT_BYTES", 1)  # 64 viewpoints a pass
    _assert_same_csr(_csr(WORDS, env, 2, 6.5, vp, gidx), want)


def test_coverage_picks_the_kernel_by_the_viewpoints_not_the_clock(monkeypatch):
    # Full levels fill their row words: the bit-parallel lists. Sparse or repeated
    # viewpoints: one at a time. Both give the walk's CSR.
    env = _adversarial_maps()["walls"]
    calls = []
    for name in ("_coverage_csr_words", "_coverage_csr_lists"):
        fn = getattr(_sensing_kernels, name)
        monkeypatch.setattr(_sensing_kernels, name,
                            lambda *a, _fn=fn, _n=name: calls.append(_n) or _fn(*a))  # fmt: skip
    vp = np.argwhere(~env.occ[3]).astype(np.int64)
    for sub, kind in ((vp, "_coverage_csr_words"), (vp[::9], "_coverage_csr_lists"),
                      (np.repeat(vp, 2, axis=0), "_coverage_csr_lists")):  # fmt: skip
        calls.clear()
        got = _csr(_sensing_kernels.coverage_csr, env, 3, 6.5, sub)
        assert calls == [kind]
        _assert_same_csr(got, _csr(EXACT, env, 3, 6.5, sub))


def test_a_viewpoint_with_nothing_around_sees_its_whole_disc():
    # an empty map wider than two row words, a disc crossing the word borders
    env = Environment(np.zeros((3, 9, 150), bool), [0, 2, 4], cell_m=1.0)
    cov = coverage(env, 2, 60.0)
    r2 = ground_radius(env, 2, 60.0) ** 2 + 1e-9
    for v in (0, 64, 150 + 127, 4 * 150 + 63, 4 * 150 + 64, len(cov.viewpoints) - 1):
        i, j = cov.viewpoints[v]
        want = [n for n, (a, b) in enumerate(cov.ground) if (a - i) ** 2 + (b - j) ** 2 <= r2]
        assert cov.matrix[v].indices.tolist() == want


def _thesis(name, alpha, levels, every=1):
    from dicpp.world import load_builtin

    env = load_builtin(name)
    for level in levels:
        radius = ground_radius(env, level, alpha)
        vp = np.argwhere(~env.occ[level]).astype(np.int64)
        got = _csr(WORDS, env, level, radius, vp)
        _assert_same_csr(got, _csr(LISTS, env, level, radius, vp))
        assert len(got[1]) > 0
        sample = vp[::every]
        _assert_same_csr(_csr(WORDS, env, level, radius, sample),
                         _csr(EXACT, env, level, radius, sample))  # fmt: skip


@pytest.mark.parametrize("name", ["A", "B", "C"])
@pytest.mark.parametrize("alpha", [60.0, 85.0])
def test_words_match_on_one_level_of_each_thesis_map(name, alpha):
    _thesis(name, alpha, [3] if alpha == 85.0 else [5], every=7)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["A", "B", "C"])
@pytest.mark.parametrize("alpha", [60.0, 85.0])
def test_words_match_on_every_level_of_the_thesis_maps(name, alpha):
    _thesis(name, alpha, range(1, 6), every=5)
