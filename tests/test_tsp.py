"""solve_tsp and its engines: brute force on tiny cases, agreement, fallbacks, bounds."""

import sys

import numpy as np
import pytest

from dicpp.errors import DicppError
from dicpp.tsp import (
    METHODS,
    TspInputError,
    _gurobi,
    _highs,
    brute_force_tsp,
    gurobi_disabled,
    solve_tsp,
    tour_cost,
)
from dicpp.tsp._common import validate_matrix
from dicpp.tsp.heuristic import _nearest_neighbour

GUROBI = _gurobi.available()
needs_gurobi = pytest.mark.skipif(
    not GUROBI, reason="gurobipy not importable or disabled by DICPP_DISABLE_GUROBI"
)


def _exact(method):
    """Methods that must prove optimality here; ``gurobi`` without Gurobi is a heuristic."""
    return method in ("auto", "highs") or (method == "gurobi" and GUROBI)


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
    a = solve_tsp(D, method="auto")
    _check(a, 80, D)
    assert a.optimal and "10010" in a.status and "highs: optimal" in a.status
    h = solve_tsp(D, method="highs")
    assert a.cost == pytest.approx(h.cost, rel=1e-9)


def test_time_limited_exact_solve_returns_a_valid_tour():
    D = validate_matrix(_euclid(150, 3))
    start = _nearest_neighbour(D)
    out = _highs.solve_highs(D, start, time_limit=0.05)
    assert out.order is not None
    assert np.array_equal(np.sort(out.order), np.arange(150)) and out.order[0] == 0
    assert out.optimal or "time limit" in out.status
    assert out.lower_bound <= tour_cost(D, out.order)
    r = solve_tsp(D, method="highs", time_limit=0.3)
    _check(r, 150, D)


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
    assert gurobi_disabled() and not _gurobi.available()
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
    assert not _gurobi.available()
    D = _grid(40, 2)
    r = solve_tsp(D, method="gurobi")
    _check(r, 40, D)
    assert "not importable" in r.status
    a = solve_tsp(D, method="auto")
    assert a.optimal and "not importable" in a.status
    assert a.cost == pytest.approx(solve_tsp(D, method="highs").cost, rel=1e-9)


def test_fast_tsp_missing_falls_back_to_local_search(monkeypatch):
    monkeypatch.setitem(sys.modules, "fast_tsp", None)
    D = _grid(40, 4)
    h = solve_tsp(D, method="heuristic", seed=3)
    _check(h, 40, D)
    assert h.solver == "local_search"
    a = solve_tsp(D, method="highs")
    assert a.optimal
    assert h.cost >= a.cost * (1 - 1e-9)
    assert h.lower_bound <= a.cost * (1 + 1e-9)
