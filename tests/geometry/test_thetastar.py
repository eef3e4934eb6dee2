"""Theta*: hand-computed geometry, bounds, paths, and the compiled kernels vs their twins.

The twin `dicpp.geometry._theta_reference` is Basic Theta* written from the paper's
pseudocode (line-of-sight test first, then path 2 or path 1) with heapq and the
exact rational segment test; it shares no code with the kernels. Both run the
hand-computed cases; on random grids their distances agree to 1e-9. The bounds come
from oracles written here: 26-connected Dijkstra by scipy and the visibility graph.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from dicpp.errors import UnreachableCellError
from dicpp.geometry import _segment_kernels, _segment_reference, _theta_reference
from dicpp.geometry import _theta_kernels as tk
from dicpp.geometry.grid import column_masks, level_tables
from dicpp.geometry.thetastar import distance_matrix, path_length, theta_star
from dicpp.world import Environment
from tests.maps import open_field

TWINS = [tk, _theta_reference]

NEIGHBOURS = [
    (dk, di, dj)
    for dk in (-1, 0, 1)
    for di in (-1, 0, 1)
    for dj in (-1, 0, 1)
    if (dk, di, dj) != (0, 0, 0)
]


class RefGrid:
    """A (K, R, C) grid with memoised exact segment tests."""

    def __init__(self, env: Environment):
        self.occ = np.asarray(env.occ)
        self.colmask = column_masks(self.occ)
        self.z = [float(v) for v in env.z]
        self.zlo, self.zhi = env.zlo, env.zhi
        self.shape = self.occ.shape
        self._seg: dict = {}

    def free(self, a, b) -> bool:
        key = (a, b) if a <= b else (b, a)
        if key not in self._seg:
            (k0, i0, j0), (k1, i1, j1) = key
            self._seg[key] = bool(
                not self.occ[k0, i0, j0]
                and not self.occ[k1, i1, j1]
                and _segment_reference.segment_free(
                    self.colmask, self.zlo, self.zhi, i0, j0, self.z[k0], i1, j1, self.z[k1]
                )
            )
        return self._seg[key]

    def dist(self, a, b) -> float:
        dx = float(b[2] - a[2])
        dy = float(b[1] - a[1])
        dz = self.z[b[0]] - self.z[a[0]]
        return math.sqrt(dx * dx + dy * dy + dz * dz)

    def neighbours(self, s):
        nk, nr, nc = self.shape
        for dk, di, dj in NEIGHBOURS:
            t = (s[0] + dk, s[1] + di, s[2] + dj)
            if 0 <= t[0] < nk and 0 <= t[1] < nr and 0 <= t[2] < nc and self.free(s, t):
                yield t

    def flat(self, v) -> int:
        return (v[0] * self.shape[1] + v[1]) * self.shape[2] + v[2]


def search(twin, env: Environment, source):
    """(g, parent) as (K, R, C) arrays of ``twin``'s Theta* with its own move masks."""
    cm = column_masks(env.occ)
    moves = twin.move_masks(cm, env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
    src = int(np.ravel_multi_index(tuple(source), env.occ.shape))
    sat = level_tables(env.occ)
    g, parent = twin.theta_star_from(cm, sat, env.zlo, env.zhi, moves, env.z, tk.OFFSETS, src)
    return g.reshape(env.occ.shape), parent.reshape(env.occ.shape)


def dijkstra26_scipy(grid: RefGrid, source) -> np.ndarray:
    """26-connected grid distances by scipy on a graph built with the exact test."""
    nk, nr, nc = grid.shape
    rows, cols, w = [], [], []
    for v in np.ndindex(grid.shape):
        if grid.occ[v]:
            continue
        for t in grid.neighbours(v):
            rows.append(grid.flat(v))
            cols.append(grid.flat(t))
            w.append(grid.dist(v, t))
    n = nk * nr * nc
    graph = sp.csr_matrix((w, (rows, cols)), shape=(n, n))
    return dijkstra(graph, indices=grid.flat(tuple(source))).reshape(grid.shape)


def visibility_graph_ref(grid: RefGrid, source) -> np.ndarray:
    """Shortest polyline through voxel centres with free segments (a lower bound)."""
    free = [tuple(int(x) for x in v) for v in np.argwhere(~grid.occ)]
    n = len(free)
    dense = np.zeros((n, n))
    for a in range(n):
        for b in range(a + 1, n):
            if grid.free(free[a], free[b]):
                dense[a, b] = dense[b, a] = grid.dist(free[a], free[b])
    d = dijkstra(sp.csr_matrix(dense), indices=free.index(tuple(source)))
    out = np.full(grid.shape, np.inf)
    for v, val in zip(free, d, strict=True):
        out[v] = val
    return out


def random_env(seed: int, shape=(3, 6, 7), fill=0.25) -> Environment:
    rng = np.random.default_rng(seed)
    nk, nr, nc = shape
    # Buildings (prefix columns) plus floating voxels (roofs), unevenly spaced levels.
    heights = rng.integers(0, nk + 1, size=(nr, nc)) * (rng.random((nr, nc)) < fill)
    occ = np.arange(nk)[:, None, None] < heights[None]
    occ |= rng.random(shape) < fill / 3
    occ[0, 0, 0] = False
    # Dyadic altitudes: slab boundaries are then exact floats, where the exact reference
    # and the kernel's 1e-9 z tolerance agree (elsewhere the kernel is more conservative).
    steps = rng.choice([1.0, 1.5, 2.0, 3.0], size=nk - 1)
    return Environment(occ, np.concatenate([[0.0], np.cumsum(steps)]), cell_m=2.0)


def euclid(env: Environment, a, b) -> float:
    dz = env.z[b[0]] - env.z[a[0]]
    return math.sqrt((b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2 + dz * dz)


def assert_path_ok(env: Environment, path, start, end, length):
    path = np.asarray(path)
    assert path[0].tolist() == list(start) and path[-1].tolist() == list(end)
    cm = column_masks(env.occ)
    for (k0, i0, j0), (k1, i1, j1) in zip(path[:-1], path[1:], strict=True):
        assert _segment_reference.segment_free(
            cm, env.zlo, env.zhi, i0, j0, env.z[k0], i1, j1, env.z[k1]
        )
    assert path_length(env, path) == pytest.approx(length, abs=1e-9)


# -- free space and hand-computed geometry ------------------------------------------


def test_free_space_is_euclidean():
    env = open_field(4, 9, 11, heights_m=[0, 2, 3, 7], cell_m=2.0)  # z = 0, 1, 1.5, 3.5
    rng = np.random.default_rng(0)
    k, i, j = np.indices(env.occ.shape)
    for _ in range(3):
        src = (int(rng.integers(4)), int(rng.integers(9)), int(rng.integers(11)))
        res = theta_star(env, src)
        want = np.sqrt((i - src[1]) ** 2 + (j - src[2]) ** 2 + (env.z[k] - env.z[src[0]]) ** 2)
        np.testing.assert_allclose(res.g, want, rtol=0, atol=1e-9)
        tgt = (int(rng.integers(4)), int(rng.integers(9)), int(rng.integers(11)))
        if tgt != src:
            assert res.path_to(tgt).tolist() == [list(src), list(tgt)]
    pts = np.stack([rng.integers(0, s, size=12) for s in env.occ.shape], axis=1)
    dm = distance_matrix(env, pts)
    want = np.array([[euclid(env, a, b) for b in pts] for a in pts])
    np.testing.assert_allclose(dm.D, want, rtol=0, atol=1e-9)


def test_pillar_goes_round_its_corner():
    # Pillar [2,3]x[2,3] at all levels; from (0.5, 2.5) to (4.5, 2.5) the best bend is
    # the centre (2.5, 3.5) (or its mirror (2.5, 1.5)): the segment to it crosses
    # x = 2 at y = 3.25 > 3, clear of the pillar's closed box. 2 * sqrt(2^2 + 1^2).
    occ = np.zeros((3, 5, 5), bool)
    occ[:, 2, 2] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    res = theta_star(env, (1, 2, 0))
    assert res.g[1, 2, 4] == pytest.approx(2 * math.sqrt(5), abs=1e-9)
    assert visibility_graph_ref(RefGrid(env), (1, 2, 0))[1, 2, 4] == pytest.approx(2 * math.sqrt(5))
    path = res.path_to((1, 2, 4))
    assert len(path) == 3 and path[1].tolist() in ([1, 1, 2], [1, 3, 2])
    assert_path_ok(env, path, (1, 2, 0), (1, 2, 4), 2 * math.sqrt(5))


def test_wall_with_gap():
    # Wall at column 3 (x in [3, 4]) over all levels, gap in row 3 (y in [3, 4]).
    occ = np.zeros((2, 7, 7), bool)
    occ[:, :, 3] = True
    occ[:, 3, 3] = False
    env = Environment(occ, [0, 2], cell_m=2.0)
    grid = RefGrid(env)
    # S = (2.5, 0.5) and T = (4.5, 0.5) hug the wall. Shortcuts from (2.5, 3.5) towards
    # T's side, e.g. to (4.5, 2.5), meet x = 4 at y = 2.75 or lower, on the wall's
    # closed box; so the taut polyline is up 3, across the gap 2, down 3.
    res = theta_star(env, (1, 0, 2))
    assert res.g[1, 0, 4] == pytest.approx(8.0, abs=1e-9)
    assert visibility_graph_ref(grid, (1, 0, 2))[1, 0, 4] == pytest.approx(8.0)
    path = res.path_to((1, 0, 4))
    assert path.tolist() == [[1, 0, 2], [1, 3, 2], [1, 3, 4], [1, 0, 4]]
    assert_path_ok(env, path, (1, 0, 2), (1, 0, 4), 8.0)
    # Basic Theta* is not optimal among cell-centre polylines: from (0.5, 0.5) to
    # (6.5, 0.5) the best one is (1.5, 2.5) -> (3.5, 3.5) -> (5.5, 2.5), four legs of
    # sqrt(5), but Theta* labels (2.5, 3.5) straight from S (the farthest vertex it
    # sees) and then goes across the gap: sqrt(13) + 2 + sqrt(13).
    res = theta_star(env, (1, 0, 0))
    assert visibility_graph_ref(grid, (1, 0, 0))[1, 0, 6] == pytest.approx(4 * math.sqrt(5))
    assert res.g[1, 0, 6] == pytest.approx(2 + 2 * math.sqrt(13), abs=1e-9)
    assert res.path_to((1, 0, 6)).tolist() == [[1, 0, 0], [1, 3, 2], [1, 3, 4], [1, 0, 6]]
    # Through the gap in a straight line: (0.5, 3.5) -> (6.5, 3.5) is free.
    assert theta_star(env, (1, 3, 0)).g[1, 3, 6] == pytest.approx(6.0, abs=1e-9)
    # Slanted through the gap: (0.5, 2.5) -> (6.5, 4.5) meets x = 3 and x = 4 at
    # y = 3 1/3 and 3 2/3, strictly inside the gap.
    assert theta_star(env, (1, 2, 0)).g[1, 4, 6] == pytest.approx(math.sqrt(40), abs=1e-9)
    # The 45-degree line (1.5, 1.5) -> (5.5, 5.5) runs through the wall corner (3, 3):
    # blocked, so the path bends at (2.5, 3.5) and (4.5, 3.5): 2 + 2 * sqrt(1 + 4).
    assert theta_star(env, (1, 1, 1)).g[1, 5, 5] == pytest.approx(2 + 2 * math.sqrt(5), abs=1e-9)


def test_low_wall_is_flown_over_clear_of_its_top_edge():
    # Wall at column 3 (x in [3, 4]), levels 0-1 (top z = 1.5), every row. From
    # S = (x 0.5, z 1) to T = (x 6.5, z 2) the straight line is at z = 1.42 at x = 3:
    # blocked. One bend B at level 2, then flat to T. B = (x 5.5, z 2) would graze the
    # wall's top edge (3, z 1.5) exactly, which the closed-box rule forbids; B =
    # (x 4.5, z 2) clears it (z = 1.625 at x = 3): sqrt(4^2 + 1^2) + 2, shorter than
    # B = (x 3.5, z 2): sqrt(3^2 + 1^2) + 3.
    occ = np.zeros((4, 3, 7), bool)
    occ[:2, :, 3] = True
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    res = theta_star(env, (1, 1, 0))
    want = math.sqrt(17) + 2
    assert res.g[2, 1, 6] == pytest.approx(want, abs=1e-9)
    assert visibility_graph_ref(RefGrid(env), (1, 1, 0))[2, 1, 6] == pytest.approx(want)
    path = res.path_to((2, 1, 6))
    assert path.tolist() == [[1, 1, 0], [2, 1, 4], [2, 1, 6]]
    assert_path_ok(env, path, (1, 1, 0), (2, 1, 6), want)
    cm = column_masks(env.occ)
    assert not _segment_reference.segment_free(cm, env.zlo, env.zhi, 1, 0, 1.0, 1, 5, 2.0)


def test_diagonal_squeeze_between_obstacles_is_blocked():
    # Cells (0, 1) and (1, 0) occupied at every level: the only way out of (0, 0)
    # is the diagonal through the corner point (1, 1) that both obstacles touch.
    occ = np.zeros((3, 4, 4), bool)
    occ[:, 0, 1] = occ[:, 1, 0] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    res = theta_star(env, (1, 0, 0))
    assert np.isfinite(res.g).sum() == 3  # the column (k, 0, 0)
    assert res.g[2, 0, 0] == pytest.approx(1.0)
    assert np.isinf(res.g[1, 1, 1]) and res.parent[1, 1, 1] == -1
    with pytest.raises(UnreachableCellError, match=r"\(1, 1, 1\)"):
        res.path_to((1, 1, 1))
    dm = distance_matrix(env, [[1, 0, 0], [1, 1, 1], [0, 0, 0]])
    assert np.isinf(dm.D[0, 1]) and np.isinf(dm.D[1, 2]) and dm.D[0, 2] == pytest.approx(1.0)
    with pytest.raises(UnreachableCellError):
        dm.path(1, 0)
    # One obstacle removed: the diagonal still touches the other's corner, so two
    # axis moves; both removed: the diagonal is legal.
    occ = occ.copy()
    occ[:, 1, 0] = False
    env1 = Environment(occ.copy(), [0, 2, 4], cell_m=2.0)
    assert theta_star(env1, (1, 0, 0)).g[1, 1, 1] == pytest.approx(2.0, abs=1e-9)
    occ[:, 0, 1] = False
    env2 = Environment(occ, [0, 2, 4], cell_m=2.0)
    assert theta_star(env2, (1, 0, 0)).g[1, 1, 1] == pytest.approx(math.sqrt(2), abs=1e-9)


def test_closed_room_is_unreachable():
    occ = np.zeros((2, 7, 7), bool)
    occ[:, 2:7, 2] = occ[:, 2:7, 6] = occ[:, 2, 2:7] = occ[:, 6, 2:7] = True
    env = Environment(occ, [0, 2], cell_m=2.0)
    res = theta_star(env, (0, 0, 0))
    inside = np.zeros_like(occ)
    inside[:, 3:6, 3:6] = True
    assert np.isinf(res.g[inside]).all()
    assert np.isfinite(res.g[~inside & ~occ]).all()


# -- the twins on the hand-computed cases -------------------------------------------


def test_twins_share_names_and_signatures():
    for name in _theta_reference.__all__:
        kernel = getattr(tk, name).py_func
        ref = getattr(_theta_reference, name)
        assert list(inspect.signature(kernel).parameters) == list(inspect.signature(ref).parameters)


@pytest.mark.parametrize("twin", TWINS, ids=["kernel", "reference"])
def test_twins_on_the_hand_computed_cases(twin):
    # The geometry of each case is worked out in the tests above.
    occ = np.zeros((3, 5, 5), bool)
    occ[:, 2, 2] = True
    g, parent = search(twin, Environment(occ, [0, 2, 4], cell_m=2.0), (1, 2, 0))
    assert g[1, 2, 4] == pytest.approx(2 * math.sqrt(5), abs=1e-9)
    assert g[1, 2, 0] == 0.0 and parent[1, 2, 0] == -1
    occ = np.zeros((2, 7, 7), bool)
    occ[:, :, 3] = True
    occ[:, 3, 3] = False
    wall = Environment(occ, [0, 2], cell_m=2.0)
    assert search(twin, wall, (1, 0, 2))[0][1, 0, 4] == pytest.approx(8.0, abs=1e-9)
    assert search(twin, wall, (1, 0, 0))[0][1, 0, 6] == pytest.approx(2 + 2 * math.sqrt(13))
    occ = np.zeros((4, 3, 7), bool)
    occ[:2, :, 3] = True
    low = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    assert search(twin, low, (1, 1, 0))[0][2, 1, 6] == pytest.approx(math.sqrt(17) + 2)
    occ = np.zeros((3, 4, 4), bool)
    occ[:, 0, 1] = occ[:, 1, 0] = True
    g, parent = search(twin, Environment(occ, [0, 2, 4], cell_m=2.0), (1, 0, 0))
    assert np.isfinite(g).sum() == 3 and (parent[np.isinf(g)] == -1).all()


@pytest.mark.parametrize("seed", range(3))
def test_twins_agree_on_random_grids(seed):
    env = random_env(30 + seed, shape=(3, 6, 6), fill=0.3)
    free = np.argwhere(~env.occ)
    cm = column_masks(env.occ)
    kernel_moves = tk.move_masks(cm, env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
    ref_moves = _theta_reference.move_masks(cm, env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
    np.testing.assert_array_equal(kernel_moves, ref_moves)
    for src in free[np.random.default_rng(seed).choice(len(free), size=3, replace=False)]:
        g, _ = search(tk, env, src)
        ref, _ = search(_theta_reference, env, src)
        np.testing.assert_allclose(g, ref, rtol=0, atol=1e-9)
        flat = int(np.ravel_multi_index(tuple(src), env.occ.shape))
        d, _ = tk.dijkstra26_from(kernel_moves, env.z, tk.OFFSETS, flat)
        d_ref, _ = _theta_reference.dijkstra26_from(ref_moves, env.z, tk.OFFSETS, flat)
        np.testing.assert_allclose(d, d_ref, rtol=0, atol=1e-9)


# -- properties on random grids -------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_kernel_matches_its_twin_and_bounds(seed):
    env = random_env(seed)
    grid = RefGrid(env)
    free = np.argwhere(~env.occ)
    rng = np.random.default_rng(100 + seed)
    for src in free[rng.choice(len(free), size=3, replace=False)]:
        src = tuple(int(v) for v in src)
        res = theta_star(env, src)
        ref, _ = search(_theta_reference, env, src)
        np.testing.assert_allclose(res.g, ref, rtol=0, atol=1e-9)
        d26 = dijkstra26_scipy(grid, src)
        vg = visibility_graph_ref(grid, src)
        k, i, j = np.indices(env.occ.shape)
        eu = np.sqrt((i - src[1]) ** 2 + (j - src[2]) ** 2 + (env.z[k] - env.z[src[0]]) ** 2)
        reach = np.isfinite(d26)
        assert (np.isfinite(res.g) == reach).all()
        assert (res.g[reach] >= vg[reach] - 1e-9).all()
        assert (vg[reach] >= eu[reach] - 1e-9).all()
        assert (res.g[reach] <= d26[reach] + 1e-9).all()
        # Every path is flyable and as long as its g.
        for tgt in np.argwhere(reach)[::3]:
            assert_path_ok(env, res.path_to(tgt), src, tgt, res.g[tuple(tgt)])


@pytest.mark.parametrize("twin", TWINS, ids=["kernel", "reference"])
@pytest.mark.parametrize("seed", range(2))
def test_dijkstra_matches_scipy(twin, seed):
    env = random_env(10 + seed, shape=(3, 7, 6))
    grid = RefGrid(env)
    cm = column_masks(env.occ)
    moves = twin.move_masks(cm, env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
    src = (1, 3, 3) if not env.occ[1, 3, 3] else (0, 0, 0)
    g, parent = twin.dijkstra26_from(moves, env.z, tk.OFFSETS, grid.flat(src))
    np.testing.assert_allclose(g.reshape(env.occ.shape), dijkstra26_scipy(grid, src), atol=1e-9)
    # The parents describe shortest paths: every reached voxel's g is its parent's plus a step.
    for v in np.flatnonzero(parent >= 0):
        a = np.unravel_index(int(parent[v]), env.occ.shape)
        b = np.unravel_index(int(v), env.occ.shape)
        assert g[v] == pytest.approx(g[parent[v]] + grid.dist(a, b), abs=1e-12)


@pytest.mark.parametrize("twin", TWINS, ids=["kernel", "reference"])
def test_move_masks_match_exact_segment_test(twin):
    env = random_env(7, shape=(3, 5, 6), fill=0.35)
    grid = RefGrid(env)
    cm = column_masks(env.occ)
    moves = twin.move_masks(cm, env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
    for v in np.ndindex(env.occ.shape):
        want = 0
        if not env.occ[v]:
            for n, t in enumerate(NEIGHBOURS):
                u = (v[0] + t[0], v[1] + t[1], v[2] + t[2])
                if all(0 <= u[a] < env.occ.shape[a] for a in range(3)) and grid.free(v, u):
                    want |= 1 << n
        assert int(moves[v]) == want, v


def test_box_fast_path_never_changes_a_segment_answer():
    rng = np.random.default_rng(3)
    for seed in range(3):
        env = random_env(20 + seed, shape=(4, 12, 12), fill=0.15)
        cm = column_masks(env.occ)
        sat = level_tables(env.occ)
        accepted = 0
        for _ in range(400):
            k0, k1 = rng.integers(0, 4, size=2)
            i0, j0, i1, j1 = rng.integers(0, 12, size=4)
            args = (env.zlo, env.zhi, i0, j0, env.z[k0], i1, j1, env.z[k1])
            exact = _segment_kernels.segment_free(cm, *args)
            if tk._box_free(sat, *args):
                accepted += 1
                assert exact
            assert tk._line_of_sight(cm, sat, *args) == exact
        assert accepted > 0


# -- distance matrix -------------------------------------------------------------------


def test_distance_matrix_symmetric_with_consistent_paths():
    env = random_env(3, shape=(4, 7, 8))
    rng = np.random.default_rng(5)
    free = np.argwhere(~env.occ[1:]) + [1, 0, 0]
    pts = np.vstack([[0, *env.depot], free[rng.choice(len(free), size=9, replace=False)]])
    dm = distance_matrix(env, pts)
    n = len(pts)
    assert dm.D.shape == (n, n) and (dm.D == dm.D.T).all() and (np.diag(dm.D) == 0).all()
    rows = [theta_star(env, p).g[tuple(pts.T)] for p in pts]
    directed = np.array(rows)
    np.testing.assert_array_equal(dm.D, np.minimum(directed, directed.T))
    for a in range(n):
        for b in range(n):
            if not np.isfinite(dm.D[a, b]):
                with pytest.raises(UnreachableCellError):
                    dm.path(a, b)
                continue
            path = dm.path(a, b)
            assert_path_ok(env, path, pts[a], pts[b], dm.D[a, b])
            assert (path[::-1] == dm.path(b, a)).all()
    raw = distance_matrix(env, pts, symmetrize="none")
    np.testing.assert_array_equal(raw.D, directed)
    assert_path_ok(env, raw.path(2, 1), pts[2], pts[1], directed[2, 1])


def test_distance_matrix_keeps_the_shorter_direction():
    # Find a pair whose two Theta* directions differ, and check that the shorter one wins.
    for seed in range(40):
        env = random_env(seed, shape=(3, 8, 8), fill=0.3)
        free = np.argwhere(~env.occ)
        dm = distance_matrix(env, free[:: max(1, len(free) // 25)])
        raw = distance_matrix(env, dm.points, symmetrize="none")
        diff = np.argwhere(np.isfinite(raw.D) & (np.abs(raw.D - raw.D.T) > 1e-9))
        if len(diff):
            break
    else:
        pytest.skip("no asymmetric pair found")
    a, b = diff[0]
    short = min(raw.D[a, b], raw.D[b, a])
    assert dm.D[a, b] == dm.D[b, a] == short
    for x, y in ((a, b), (b, a)):
        assert_path_ok(env, dm.path(x, y), dm.points[x], dm.points[y], short)


def test_bad_points_are_named():
    occ = np.zeros((2, 4, 4), bool)
    occ[1, 2, 3] = True
    env = Environment(occ, [0, 2], cell_m=2.0)
    with pytest.raises(ValueError, match=r"points\[1\]: voxel \(1, 2, 3\) is inside an obstacle"):
        distance_matrix(env, [[0, 0, 0], [1, 2, 3]])
    with pytest.raises(ValueError, match=r"points\[0\].*outside the 2x4x4 grid"):
        distance_matrix(env, [[2, 0, 0]])
    with pytest.raises(ValueError, match=r"points: expected an integer \(n, 3\)"):
        distance_matrix(env, [[0, 0], [1, 1]])
    with pytest.raises(ValueError, match=r"source: voxel \(1, 2, 3\) is inside an obstacle"):
        theta_star(env, (1, 2, 3))
    with pytest.raises(ValueError, match=r"target: voxel \(-1, 0, 0\) is outside"):
        theta_star(env, (0, 0, 0)).path_to((-1, 0, 0))
    with pytest.raises(ValueError, match="symmetrize"):
        distance_matrix(env, [[0, 0, 0]], symmetrize="max")


def test_path_length_uses_level_altitudes():
    env = open_field(3, 2, 5, heights_m=[0, 2, 6], cell_m=2.0)  # z = 0, 1, 3
    assert path_length(env, [[0, 0, 0], [2, 0, 4], [2, 1, 4]]) == pytest.approx(6.0)
    assert path_length(env, [[1, 1, 1]]) == 0.0
    with pytest.raises(ValueError, match="path"):
        path_length(env, [[0.5, 0, 0], [1, 0, 0]])


def test_distance_matrix_of_no_points_is_empty():
    env = open_field(2, 3, 3)
    dm = distance_matrix(env, [])
    assert dm.D.shape == (0, 0) and dm.points.shape == (0, 3)
