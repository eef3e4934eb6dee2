"""The set covers beyond the thesis's greedy: ``reduced`` and ``exact`` (`set_cover`).

Every answer is checked against something computed independently: coverage is
recounted from the matrix, the exact size is compared with a brute-force minimum
over all subsets on tiny instances, and ``bound`` is compared with that minimum.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.sparse as sp

from dicpp.errors import CoverInputError, PlanInputError
from dicpp.geometry import coverage
from dicpp.planning import PlanOptions, single_height, two_heights
from dicpp.planning.artgallery import art_gallery, greedy_set_cover, set_cover
from dicpp.planning.context import PlanningContext
from dicpp.planning.setcover import lp_relaxation, solve_cover
from dicpp.world import Environment, Zone


def _random_instance(rng, n, m, p):
    M = rng.random((n, m)) < p
    tgt = rng.random(m) < 0.9
    cand = rng.random(n) < 0.9
    return M, tgt, cand


def _coverable(M, tgt, cand):
    return tgt & M[cand].any(axis=0)


def _covers_all(M, tgt, cand, chosen):
    """Independent recount: the chosen rows (all allowed) see every coverable target."""
    chosen = np.asarray(chosen, dtype=int)
    assert cand[chosen].all(), "a chosen row is not an allowed candidate"
    seen = M[chosen].any(axis=0) if chosen.size else np.zeros(M.shape[1], bool)
    return bool(seen[_coverable(M, tgt, cand)].all())


def _brute_minimum(M, tgt, cand):
    need = _coverable(M, tgt, cand)
    rows = np.flatnonzero(cand)
    if not need.any():
        return 0
    for k in range(1, rows.size + 1):
        for sub in itertools.combinations(rows, k):
            if M[list(sub)].any(axis=0)[need].all():
                return k
    raise AssertionError("unreachable: all candidates together cover the coverable targets")


@pytest.mark.parametrize("case", range(40))
def test_exact_equals_brute_force_and_reduced_is_between(case):
    rng = np.random.default_rng(case)
    n, m = int(rng.integers(3, 10)), int(rng.integers(3, 14))
    M, tgt, cand = _random_instance(rng, n, m, float(rng.uniform(0.15, 0.5)))
    best = _brute_minimum(M, tgt, cand)
    greedy = set_cover(M, tgt, cand, seed=case)
    reduced = set_cover(M, tgt, cand, method="reduced", seed=case)
    exact = set_cover(M, tgt, cand, method="exact", seed=case)
    for r in (greedy, reduced, exact):
        assert _covers_all(M, tgt, cand, r.chosen)
        assert r.uncovered.tolist() == np.flatnonzero(tgt & ~_coverable(M, tgt, cand)).tolist()
    assert len(exact) == best and exact.optimal and exact.bound == best
    assert best <= len(reduced) <= len(greedy)
    assert reduced.bound == 0 and not reduced.optimal


def test_greedy_method_is_the_greedy():
    rng = np.random.default_rng(7)
    M, tgt, cand = _random_instance(rng, 30, 40, 0.1)
    a = set_cover(M, tgt, cand, seed=3)
    b = greedy_set_cover(M, tgt, cand, seed=3)
    assert a.chosen.tolist() == b.chosen.tolist() and a.method == "greedy"


def test_gains_are_in_greedy_order_and_recount():
    rng = np.random.default_rng(11)
    M, tgt, cand = _random_instance(rng, 60, 80, 0.08)
    for method in ("reduced", "exact"):
        r = set_cover(M, tgt, cand, method=method, seed=1)
        seen = np.zeros(M.shape[1], bool)
        for v, g in zip(r.chosen, r.gains, strict=True):
            new = M[v] & tgt & ~seen
            assert int(new.sum()) == g >= 1
            seen |= new
        assert np.all(np.diff(r.gains) <= 0)


def _disc_field(side: int, radius: float):
    """Every cell of a side x side field sees the cells within ``radius`` (a plain disc)."""
    rc = np.argwhere(np.ones((side, side), bool))
    d = np.linalg.norm(rc[:, None, :] - rc[None, :, :], axis=2)
    return sp.csr_matrix(d <= radius)


def test_field_exact_beats_greedy_and_bound_below_size():
    # 12 x 12 field, discs of radius 2.5: the greedy's cover is not the smallest.
    M = _disc_field(12, 2.5)
    g = set_cover(M, seed=0)
    red = set_cover(M, method="reduced", seed=0)
    ex = set_cover(M, method="exact", seed=0)
    dense = M.toarray()
    every = np.ones(dense.shape[1], bool), np.ones(dense.shape[0], bool)
    for r in (g, red, ex):
        assert _covers_all(dense, *every, r.chosen)
    assert len(ex) <= len(red) <= len(g)
    assert len(ex) < len(g)
    lp = lp_relaxation(M.tocsr(), *every)
    # A disc holds at most 21 cells (radius 2.5 on the grid): 144 cells need >= 144/21.
    assert 144 / 21 - 1e-9 <= lp <= ex.bound + 1e-9 <= len(ex) + 1e-9


def test_node_limit_that_fires_still_gives_a_valid_cover(monkeypatch):
    # Gurobi off so the limit is the HiGHS one being tested (it is deterministic too).
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")
    # A random cover (150 sets of about 6 of 80 elements) has an LP gap that one node
    # does not close, unlike the disc fields, which HiGHS solves at its root.
    dense = np.random.default_rng(0).random((150, 80)) < 0.08
    M = sp.csr_matrix(dense)
    every = np.ones(dense.shape[1], bool), np.ones(dense.shape[0], bool)
    r = set_cover(M, method="exact", node_limit=1, seed=0)
    assert _covers_all(dense, *every, r.chosen)
    assert r.bound <= len(r) <= len(set_cover(M, method="reduced", seed=0))
    assert not r.optimal and r.bound < len(r)
    assert "node limit" in r.status
    again = set_cover(M, method="exact", node_limit=1, seed=0)
    assert again.chosen.tolist() == r.chosen.tolist()


@pytest.mark.parametrize("method", ["reduced", "exact"])
def test_same_seed_same_cover(method):
    M = _disc_field(10, 2.2)
    a = set_cover(M, method=method, seed=5)
    b = set_cover(M, method=method, seed=5)
    assert a.chosen.tolist() == b.chosen.tolist() and a.gains.tolist() == b.gains.tolist()


def test_gurobi_and_highs_agree_on_the_minimum(monkeypatch):
    pytest.importorskip("gurobipy", reason="gurobipy is optional")
    M = _disc_field(9, 2.0)
    with_gurobi = set_cover(M, method="exact", seed=0)
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")
    highs = set_cover(M, method="exact", seed=0)
    assert highs.solver.startswith("highs")
    assert len(highs) == len(with_gurobi) and highs.optimal and with_gurobi.optimal


def test_solve_cover_keeps_the_start_when_nothing_smaller():
    M = sp.csr_matrix(np.eye(4, dtype=bool))
    every = np.ones(4, bool)
    s = solve_cover(M, every, every, [0, 1, 2, 3], np.arange(4), node_limit=10, seed=0)
    assert s.chosen.tolist() == [0, 1, 2, 3] and s.optimal


def test_bad_arguments_are_refused():
    M = np.eye(3, dtype=bool)
    with pytest.raises(CoverInputError, match="method"):
        set_cover(M, method="fastest")
    with pytest.raises(CoverInputError, match="node_limit"):
        set_cover(M, method="exact", node_limit=0)
    with pytest.raises(CoverInputError, match="start"):
        solve_cover(sp.csr_matrix(M), np.ones(3, bool), np.ones(3, bool), [5], np.arange(3),
                    node_limit=1, seed=0)  # fmt: skip


# -- through the planners ------------------------------------------------------------------


def _open_env():
    return Environment(np.zeros((3, 14, 14), bool), [0, 2, 4], cell_m=2.0)


def test_art_gallery_exact_on_a_real_coverage():
    env = _open_env()
    cov = coverage(env, 1, 60.0)
    zone = np.ones(env.shape, bool)
    g = art_gallery(cov, zone, seed=0)
    ex = art_gallery(cov, zone, seed=0, method="exact")
    M = cov.matrix.toarray()
    assert M[ex.indices].any(axis=0).all()  # every ground cell seen
    assert len(ex) <= len(g) and ex.method == "exact"
    assert ex.viewpoints[:, 0].tolist() == [1] * len(ex)


def test_planners_thread_the_cover_method_into_the_cache_keys():
    env = _open_env()
    zone = Zone("all", 1, np.ones(env.shape, bool))
    ctx = PlanningContext(env, 60.0)
    plans = {m: single_height(env, zone, 1, 60.0, options=PlanOptions(agp=m), ctx=ctx)
             for m in ("greedy", "reduced", "exact")}  # fmt: skip
    n = {m: p.tour.n_points for m, p in plans.items()}
    assert n["exact"] <= n["reduced"] <= n["greedy"]
    assert n["exact"] < n["greedy"]  # distinct plans, not one cached answer
    sets = {m: ctx.covering_set(zone, 1, seed=0, agp=m) for m in ("greedy", "exact")}
    assert sets["exact"].agp == "exact" and sets["exact"].optimal
    assert len(sets["exact"].points) == n["exact"]
    two = two_heights(env, zone, 2, 60.0, options=PlanOptions(agp="reduced"), ctx=ctx)
    assert two.feasible
    with pytest.raises(PlanInputError, match="agp"):
        ctx.covering_set(zone, 1, agp="best")


def test_work_counts_of_the_covers():
    # The greedy's gain updates are the matrix entries of the targets it covers (each
    # covered target lowers every row that sees it once), whichever sets it picks: the
    # exact cover's second greedy pass over its chosen sets covers the same targets, so
    # it counts twice the greedy's; only the exact cover runs branch and bound.
    rng = np.random.default_rng(1)
    dense = rng.random((120, 150)) < 0.08
    greedy = set_cover(dense, seed=0)
    exact, again = (set_cover(dense, method="exact", seed=0) for _ in range(2))
    covered = np.zeros(150, bool)
    covered[dense.any(axis=0)] = True
    assert greedy.gain_updates == int(dense[:, covered].sum())
    assert exact.gain_updates == 2 * greedy.gain_updates
    assert greedy.nodes == 0 and exact.nodes >= 1 and again.nodes == exact.nodes
