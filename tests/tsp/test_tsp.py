"""solve_tsp and its engines: brute force on tiny cases, agreement, fallbacks, bounds."""

import sys
import time
import tracemalloc

import numpy as np
import pytest

import dicpp.tsp._solve as solve_module
from dicpp.errors import DicppError
from dicpp.tsp import (
    METHODS,
    TspInputError,
    TspSettings,
    _gurobi,
    _highs,
    brute_force_tsp,
    gurobi_available,
    gurobi_disabled,
    solve_tsp,
    tour_cost,
)
from dicpp.tsp._common import (
    Outcome,
    canonical,
    degree_matrix,
    edge_data,
    validate_matrix,
)
from dicpp.tsp.bound import OneTreeBound
from dicpp.tsp.heuristic import _nearest_neighbour, heuristic_tour

GUROBI = gurobi_available()
needs_gurobi = pytest.mark.skipif(
    not GUROBI, reason="gurobipy not importable or disabled by DICPP_DISABLE_GUROBI"
)


def _exact(method):
    """Methods that must prove optimality here; ``gurobi`` without Gurobi is a heuristic."""
    return method in ("local", "certified", "highs") or (method == "gurobi" and GUROBI)


def _euclid(n, seed, scale=70.0):
    P = np.random.default_rng(seed).random((n, 2)) * scale
    return np.linalg.norm(P[:, None] - P[None], axis=-1)


def _grid(n, seed):
    """Lattice points (many equal distances), the shape of dicpp's covering points."""
    rng = np.random.default_rng(seed)
    cells = rng.choice(40 * 35, size=n, replace=False)
    P = np.stack([cells % 40, cells // 40], axis=1) * 2.0
    return np.abs(P[:, None] - P[None]).sum(-1).astype(float)  # Manhattan: many ties


def _check(r, n, D):
    assert r.order[0] == 0
    assert np.array_equal(np.sort(r.order), np.arange(n))
    assert r.cost == pytest.approx(tour_cost(D, r.order), rel=1e-12, abs=1e-12)
    assert r.gap >= 0
    assert r.lower_bound <= r.cost
    if r.optimal:
        assert r.gap == 0


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", range(3))
def test_solve_tsp_equals_brute_force(method, seed):
    for n in (4, 6, 9):
        D = _euclid(n, seed * 10 + n)
        _, opt = brute_force_tsp(D)
        r = solve_tsp(D, method=method, seed=seed)
        _check(r, n, D)
        assert r.lower_bound <= opt + 1e-9
        assert r.cost >= opt - 1e-9
        if _exact(method) or r.optimal:
            assert r.optimal
            assert r.cost == pytest.approx(opt, rel=1e-9)


def _bad_start(D):
    return np.arange(D.shape[0], dtype=np.int64)


@pytest.mark.parametrize("seed", range(5))
def test_highs_engine_equals_brute_force_from_a_bad_start(seed):
    n = 7 + seed % 3
    D = validate_matrix(_grid(n, seed) if seed % 2 else _euclid(n, seed))
    _, opt = brute_force_tsp(D)
    out = _highs.solve_highs(D, _bad_start(D))
    assert out.optimal
    assert tour_cost(D, out.order) == pytest.approx(opt, rel=1e-9)
    assert out.lower_bound <= opt + 1e-9


@needs_gurobi
@pytest.mark.parametrize("seed", range(5))
def test_gurobi_engine_equals_brute_force_from_a_bad_start(seed):
    n = 7 + seed % 3
    D = validate_matrix(_grid(n, seed) if seed % 2 else _euclid(n, seed))
    _, opt = brute_force_tsp(D)
    out = _gurobi.solve_gurobi(D, _bad_start(D))
    if out.order is None:
        pytest.skip(f"gurobi could not run: {out.status}")
    assert out.optimal
    assert tour_cost(D, out.order) == pytest.approx(opt, rel=1e-9)


@pytest.mark.parametrize("n", [30, 60])
@pytest.mark.parametrize("shape", ["euclid", "grid"])
def test_all_methods_agree_on_the_optimum(n, shape):
    D = validate_matrix(_euclid(n, n) if shape == "euclid" else _grid(n, n))
    start = _nearest_neighbour(D)
    ref = _highs.solve_highs(D, start)  # from a poor start: the MIP has to work
    assert ref.optimal
    opt = tour_cost(D, ref.order)
    if GUROBI:
        g = _gurobi.solve_gurobi(D, start)
        if g.order is not None:
            assert g.optimal
            assert tour_cost(D, g.order) == pytest.approx(opt, rel=1e-9)
    for method in METHODS:
        r = solve_tsp(D, method=method)
        _check(r, n, D)
        assert r.lower_bound <= opt * (1 + 1e-9)
        if not _exact(method):
            assert r.cost >= opt * (1 - 1e-9)
        else:
            assert r.optimal
            assert r.cost == pytest.approx(opt, rel=1e-9)


@needs_gurobi
def test_gurobi_over_the_licence_size_falls_back_cleanly():
    D = _euclid(80, 7)
    r = solve_tsp(D, method="gurobi")
    _check(r, 80, D)
    if "10010" not in r.status:
        pytest.skip(f"this Gurobi licence accepted n = 80: {r.status}")
    assert r.solver != "gurobi"
    assert "too large" in r.status
    a = solve_tsp(D, method="certified")
    _check(a, 80, D)
    assert a.optimal and "10010" in a.status and "highs: optimal" in a.status
    h = solve_tsp(D, method="highs")
    assert a.cost == pytest.approx(h.cost, rel=1e-9)


def test_time_limited_exact_solve_returns_a_valid_tour():
    D = validate_matrix(_euclid(150, 3))
    start = _nearest_neighbour(D)
    out = _highs.solve_highs(D, start, deadline=time.perf_counter() + 0.05)
    assert out.order is not None
    assert np.array_equal(np.sort(out.order), np.arange(150)) and out.order[0] == 0
    assert out.stopped_by_clock and "time limit" in out.status
    assert out.lower_bound <= tour_cost(D, out.order)
    r = solve_tsp(D, method="highs", time_limit=0.3)
    _check(r, 150, D)
    assert r.stopped_by_clock and "stopped by the clock" in r.status


def test_highs_runs_after_another_caller_sized_its_scheduler():
    """HiGHS sizes one task scheduler per process at its first solve; a later solve
    with threads=1 refused to run ("Not Set") until dicpp rebuilt the scheduler."""
    import highspy

    other = highspy.Highs()
    other.setOptionValue("output_flag", False)
    other.setOptionValue("threads", 2)
    highspy.Highs.resetGlobalScheduler(True)
    other.addVar(0.0, 1.0)
    other.run()
    D = validate_matrix(_grid(40, 3))
    out = _highs.solve_highs(D, _bad_start(D), lower_bound=0.0)
    assert out.optimal and "Not Set" not in out.status
    assert tour_cost(D, out.order) == pytest.approx(solve_tsp(D, method="highs").cost)


def test_highs_node_and_round_limits_are_reported():
    D = validate_matrix(_grid(60, 60))
    start = _nearest_neighbour(D)
    one = TspSettings(mip_rounds=1, mip_max_nodes=1)
    out = _highs.solve_highs(D, start, settings=one)
    assert not out.stopped_by_clock
    assert out.lower_bound <= tour_cost(D, out.order) + 1e-9
    assert out.optimal or "limit" in out.status
    lp = _highs.solve_highs(D, start, mip=False)
    assert lp.optimal or "subtour LP bound" in lp.status


@pytest.mark.parametrize("method", METHODS)
def test_tiny_and_degenerate_instances(method):
    for n in (1, 2, 3):
        D = _euclid(n, n)
        r = solve_tsp(D, method=method)
        _check(r, n, D)
        assert r.optimal and r.cost == pytest.approx(brute_force_tsp(D)[1])
    assert solve_tsp([[0.0, 2.5], [2.5, 0.0]], method=method).cost == 5.0
    # duplicate points: zero distances between distinct nodes
    P = np.random.default_rng(5).random((6, 2))
    P = np.concatenate([P, P[[1, 3]], P[[0]]])
    D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    r = solve_tsp(D, method=method)
    _check(r, 9, D)
    _, opt = brute_force_tsp(D)
    assert r.lower_bound <= opt + 1e-9
    if _exact(method):
        assert r.optimal and r.cost == pytest.approx(opt, rel=1e-9)
    # every point the same
    Z = np.zeros((7, 7))
    r = solve_tsp(Z, method=method)
    _check(r, 7, Z)
    assert r.cost == 0 and r.optimal and r.gap == 0


@pytest.mark.parametrize(
    "D, word",
    [
        (np.zeros((3, 4)), "square"),
        (np.zeros((0, 0)), "square"),
        (np.array([[0, np.nan], [np.nan, 0]]), "finite"),
        (np.array([[0, -1.0], [-1.0, 0]]), ">= 0"),
        (np.array([[0, 1.0, 2], [1.1, 0, 1], [2, 1, 0]]), "symmetric"),
        ([["a", "b"], ["c", "d"]], "float"),
    ],
)
def test_bad_matrices_are_rejected_with_a_clear_error(D, word):
    with pytest.raises(TspInputError, match=word) as exc:
        solve_tsp(D)
    assert isinstance(exc.value, DicppError)
    assert str(exc.value).startswith("D:")


def test_bad_method_and_time_limit_are_rejected():
    with pytest.raises(TspInputError, match="method"):
        solve_tsp(np.zeros((4, 4)), method="concorde")
    with pytest.raises(TspInputError, match="time_limit"):
        solve_tsp(np.zeros((4, 4)), time_limit=-1)


def test_disable_gurobi_env_var(monkeypatch):
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")
    assert gurobi_disabled() and not gurobi_available()
    reached = 0
    for seed in range(5):
        D = _grid(30, seed)
        r = solve_tsp(D, method="gurobi")
        _check(r, 30, D)
        if "Held-Karp bound meets" in r.status:
            continue  # proven before any exact engine was needed
        reached += 1
        assert "DICPP_DISABLE_GUROBI" in r.status
        a = solve_tsp(D)
        assert a.optimal and "DICPP_DISABLE_GUROBI" in a.status and "highs: optimal" in a.status
    assert reached > 0
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "0")
    assert not gurobi_disabled()


def test_gurobipy_missing(monkeypatch):
    monkeypatch.delenv("DICPP_DISABLE_GUROBI", raising=False)
    monkeypatch.setitem(sys.modules, "gurobipy", None)  # makes `import gurobipy` fail
    assert not gurobi_available()
    D = _grid(40, 2)
    r = solve_tsp(D, method="gurobi")
    _check(r, 40, D)
    assert "not importable" in r.status
    a = solve_tsp(D, method="certified")
    assert a.optimal and "not importable" in a.status
    assert a.cost == pytest.approx(solve_tsp(D, method="highs").cost, rel=1e-9)


def test_fast_tsp_on_request_is_flagged_as_clock_stopped():
    pytest.importorskip("fast_tsp")
    D = _grid(40, 4)
    h = solve_tsp(D, method="heuristic", settings=TspSettings(heuristic="fast_tsp"))
    _check(h, 40, D)
    assert h.solver == "fast_tsp" and h.stopped_by_clock
    a = solve_tsp(D, method="highs")
    assert a.optimal and not a.stopped_by_clock
    assert h.cost >= a.cost * (1 - 1e-9)
    assert h.lower_bound <= a.cost * (1 + 1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_a_time_limit_that_fires_is_reported(method):
    D = _euclid(200, 11)
    r = solve_tsp(D, method=method, time_limit=0.0)
    _check(r, 200, D)
    assert r.stopped_by_clock and "stopped by the clock" in r.status
    assert r.cost <= tour_cost(D, _nearest_neighbour(validate_matrix(D))) + 1e-9


@pytest.mark.parametrize("method", METHODS)
def test_no_time_limit_means_no_clock(method, monkeypatch):
    """Without a time_limit the engines never read the clock for a decision: a clock
    that jumps a day ahead at every reading changes nothing."""
    D = _grid(70, 5)
    ref = solve_tsp(D, method=method, seed=4)
    real = time.perf_counter
    calls = []

    def jumpy():
        calls.append(1)
        return real() + 86400.0 * len(calls)

    monkeypatch.setattr(time, "perf_counter", jumpy)
    r = solve_tsp(D, method=method, seed=4)
    monkeypatch.undo()
    assert not r.stopped_by_clock and not ref.stopped_by_clock
    assert np.array_equal(r.order, ref.order) and r.cost == ref.cost
    assert r.lower_bound == ref.lower_bound and _status(r) == _status(ref)


def _status(r):
    """The status without the note that the licence refusal was remembered."""
    return r.status.replace(", known from an earlier try", "")


@pytest.mark.parametrize("method", ["heuristic", "local", "certified"])
@pytest.mark.parametrize("shape", ["euclid", "grid"])
def test_same_input_gives_the_same_answer(method, shape):
    D = _euclid(120, 8) if shape == "euclid" else _grid(120, 8)
    a = solve_tsp(D, method=method, seed=2)
    b = solve_tsp(D.copy(), method=method, seed=2)
    assert np.array_equal(a.order, b.order)
    assert a.cost == b.cost and a.lower_bound == b.lower_bound and _status(a) == _status(b)


def test_different_seeds_take_different_walks():
    D = _euclid(200, 9)
    few = TspSettings(iterations=40)
    orders = {tuple(solve_tsp(D, method="heuristic", seed=s, settings=few).order)
              for s in range(4)}
    assert len(orders) > 1


@pytest.mark.parametrize("seed", range(3))
def test_never_worse_than_the_start_tour(seed):
    D = _grid(90, seed)
    A = validate_matrix(D)
    # a good start (an optimal tour) and a bad one (random)
    good = _highs.solve_highs(A, _nearest_neighbour(A)).order
    bad = np.random.default_rng(seed).permutation(90)
    for start in (good, bad, np.roll(good[::-1], 7)):
        for method in ("heuristic", "local", "certified"):
            r = solve_tsp(D, method=method, start=start, settings=TspSettings(iterations=30))
            _check(r, 90, D)
            assert r.cost <= tour_cost(A, start) + 1e-12 * tour_cost(A, start)
        h = heuristic_tour(D, start=start, settings=TspSettings(iterations=10), seed=seed)
        assert h.cost <= tour_cost(A, start) + 1e-12 * tour_cost(A, start)


@pytest.mark.parametrize(
    "start, word",
    [([0, 1, 2], "permutation"), ([0, 1, 2, 3, 4, 5, 6, 6], "permutation"),
     ([["a"]], "start")],
)
def test_bad_start_is_rejected(start, word):
    with pytest.raises(TspInputError, match=word):
        solve_tsp(_euclid(8, 0), start=start)


@pytest.mark.parametrize(
    "kw, word",
    [(dict(mip_max_nodes=0), "mip_max_nodes"), (dict(iterations=-1), "iterations"),
     (dict(threshold=float("nan")), "threshold"), (dict(heuristic="lkh"), "heuristic"),
     (dict(neighbours=2.5), "neighbours")],
)
def test_bad_settings_are_rejected(kw, word):
    with pytest.raises(TspInputError, match=word):
        TspSettings(**kw)
    with pytest.raises(TspInputError, match="settings"):
        solve_tsp(_euclid(8, 0), settings={"iterations": 3})


def _weak_bound(D, **kw):
    """A valid but useless bound, so that solve_tsp has to call the exact engine."""
    return OneTreeBound(0.0, np.zeros(len(D)), 0, False)


@pytest.mark.parametrize("engine", ["gurobi", "highs"])
@pytest.mark.parametrize("same", [True, False])
def test_solver_label_compares_tours_not_spellings(monkeypatch, engine, same):
    """An exact engine that hands back the heuristic tour reversed (and rotated) found
    nothing new, so the heuristic keeps the credit; a genuinely different tour does not."""
    D = _euclid(8, 5)
    h = heuristic_tour(D, seed=0)
    heur, heur_engine = h.order, h.engine
    if same:
        back = np.roll(heur[::-1], 3)
        assert not np.array_equal(back, heur)
    else:
        back = _nearest_neighbour(validate_matrix(D))[::-1]
        if np.array_equal(canonical(back), canonical(heur)):
            back = np.array([0, 2, 1, *range(3, 8)])
    seen = []

    def fake(A, start, **kw):
        seen.append(np.asarray(start).copy())
        return Outcome(np.asarray(back, dtype=np.int64), 0.0, True, "optimal (fake)")

    monkeypatch.setattr(solve_module, "held_karp_bound", _weak_bound)
    monkeypatch.setattr(_gurobi if engine == "gurobi" else _highs, f"solve_{engine}", fake)
    if engine == "highs":
        monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")
    r = solve_tsp(D, method=engine, seed=0)
    assert len(seen) == 1 and np.array_equal(seen[0], heur)
    assert np.array_equal(r.order, canonical(back))
    assert r.solver == (heur_engine if same else engine)


def test_degree_matrix_is_the_dense_incidence_matrix():
    for n in range(2, 9):
        iu, ju, colmap = edge_data(n)
        dense = np.zeros((n, iu.size))
        for e, (i, j) in enumerate(zip(iu, ju, strict=True)):
            assert i < j and colmap[i, j] == colmap[j, i] == e
            dense[i, e] = dense[j, e] = 1.0
        M = degree_matrix(n, iu, ju)
        assert M.shape == (n, n * (n - 1) // 2) and M.nnz == n * (n - 1)
        assert M.has_sorted_indices
        assert np.array_equal(M.toarray(), dense)
        assert np.all(np.diag(colmap) == -1)


@needs_gurobi
def test_gurobi_model_over_the_licence_is_refused_without_a_dense_matrix(monkeypatch):
    """At n = 400 a dense n x n(n-1)/2 incidence matrix is 255 MB; the sparse one is a
    few MB, so Python's peak allocation while Gurobi refuses the model stays small."""
    monkeypatch.setattr(_gurobi.LICENCE, "smallest", None)  # really build the model
    n = 400
    A = validate_matrix(_euclid(n, 1))
    tracemalloc.start()
    try:
        out = _gurobi.solve_gurobi(A, np.arange(n))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    if "10010" not in out.status:
        pytest.skip(f"this Gurobi licence did not refuse n = {n}: {out.status}")
    assert out.order is None
    assert peak < 100e6, f"peak Python allocation {peak / 1e6:.0f} MB"


def test_certified_above_lp_max_n_keeps_the_held_karp_bound_and_builds_no_highs_model(monkeypatch):
    D = validate_matrix(_euclid(90, 7))
    settings = TspSettings(lp_max_n=50, iterations=200)

    def refuse(*args, **kwargs):
        raise AssertionError("no HiGHS model above lp_max_n")

    monkeypatch.setattr(_highs, "solve_highs", refuse)
    r = solve_tsp(D, method="certified", settings=settings, seed=3)
    heur = solve_tsp(D, method="heuristic", settings=settings, seed=3)
    assert "lp_max_n = 50" in r.status
    assert np.array_equal(r.order, heur.order) and r.lower_bound == heur.lower_bound
    assert r.optimal or r.gap == pytest.approx((r.cost - r.lower_bound) / r.lower_bound)


@pytest.mark.parametrize("target", [0.02, 0.004, 0.0005])
def test_highs_target_gap_certifies_the_start_and_never_bounds_above_the_optimum(target):
    D = validate_matrix(_euclid(80, 11))
    start = heuristic_tour(D, seed=0, settings=TspSettings(iterations=50)).order
    opt = tour_cost(D, _highs.solve_highs(D, start).order)
    assert _highs.solve_highs(D, start).optimal
    out = _highs.solve_highs(D, start, target_gap=target)
    ub = tour_cost(D, out.order)
    assert out.lower_bound <= opt + 1e-9  # a valid bound, though edges were dropped
    assert ub <= tour_cost(D, start) + 1e-9
    if not out.optimal:
        assert "target gap" in out.status or "limit" in out.status
        if "target gap" in out.status:
            assert out.lower_bound >= tour_cost(D, start) / (1 + target) - 1e-9


@pytest.mark.parametrize("seed", range(3))
def test_exact_method_stops_at_its_gap_and_proves_without_one(monkeypatch, seed):
    """``exact`` settles for a bound within ``exact_rel_gap`` (Gurobi's MIPGap); with 0 it
    proves the optimum that an independent HiGHS solve from a poor start proves."""
    monkeypatch.setattr(solve_module, "held_karp_bound", _weak_bound)
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")  # a full licence would prove n = 80
    D = validate_matrix(_euclid(80, 40 + seed))
    ref = _highs.solve_highs(D, _nearest_neighbour(D))
    assert ref.optimal
    opt = tour_cost(D, ref.order)
    proved = solve_tsp(D, method="exact", settings=TspSettings(exact_rel_gap=0.0))
    _check(proved, 80, D)
    assert proved.optimal and proved.cost == pytest.approx(opt, rel=1e-9)
    loose = solve_tsp(D, method="exact", settings=TspSettings(exact_rel_gap=0.05))
    _check(loose, 80, D)
    assert loose.cost >= opt * (1 - 1e-9)
    # the subtour LP bound of these instances is 0.2-0.7 % under the optimum: within 5 %
    assert 0 < loose.gap <= 0.05 and not loose.optimal
    assert "subtour LP bound within the target gap 5.00%" in loose.status
    assert TspSettings().exact_rel_gap == 1e-4


def test_local_above_the_line_is_the_shorter_search_and_its_bound():
    # n = 90 > local_exact_n: local is the heuristic with max(5000, 30 n) = 5000 kicks
    # and never builds a HiGHS model; the same kicks given by hand give the same answer
    D = _euclid(90, 21)
    s = TspSettings()
    assert s.local_exact_n == 63 and s.local_kicks_per_node == 30
    loc = solve_tsp(D, method="local", seed=4)
    same = solve_tsp(D, method="heuristic", seed=4, settings=TspSettings(iterations=5000))
    assert np.array_equal(loc.order, same.order) and loc.lower_bound == same.lower_bound
    assert loc.optimal or "local_exact_n = 63" in loc.status


def test_local_below_the_line_proves_what_the_bound_does_not():
    # n = 40 <= 63: when the Held-Karp bound does not meet the tour an exact engine does
    D = _grid(40, 5)
    r = solve_tsp(D, method="local", seed=1)
    assert r.optimal and r.gap == 0.0
    assert r.cost == pytest.approx(_highs_cost(D), rel=1e-9)


def _highs_cost(D):
    return solve_tsp(D, method="highs").cost
