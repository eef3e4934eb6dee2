"""The Theta* tables of the thesis maps, bit for bit against the code before issue 23.

Issue 23 made `distance_matrix` faster on the condition that no bit of its output
moves. The point sets are those the faithful campaign tables (A, B, C at 60 deg, the
zone table and the whole-map table of each) were built over, recorded in
``benchmarks/data/thesis_table_points.npz`` (the planner run at default options, each set as
`dicpp.planning.tour.PointTable.build` passed it on). Two independent checks:

* ``data/thesis_table_digests.json`` holds a SHA-256 of every table's points, ``D``,
  ``kept``, ``sight`` and path chains (CSR pointers and nodes, which fix every path)
  computed by the code of 49543cd, in another process;
* `tests.geometry._theta_v1` is a frozen copy of the old kernels; the new table must
  equal its arrays exactly, and every path must be the same.

The fast test checks the chain pass a search with goals keeps: each goal's ``g`` is the
length of its parent chain summed from the source, the same float operations in the
same order, so equal bits.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from dicpp.geometry import _theta_kernels as tk
from dicpp.geometry.grid import voxel_grid
from dicpp.geometry.thetastar import distance_matrix
from dicpp.world import Environment

DATA = Path(__file__).parent / "data"
POINTS = Path(__file__).parents[2] / "benchmarks" / "data" / "thesis_table_points.npz"
TABLES = ["A60_zone", "A60_whole", "B60_zone", "B60_whole", "C60_zone", "C60_whole"]


def _points(name: str) -> np.ndarray:
    with np.load(POINTS) as f:
        return f[name].astype(np.int64)


def _env(name: str) -> Environment:
    from dicpp.world.builtin import load_builtin

    return load_builtin(name[0])


def table_digest(dm) -> str:
    """SHA-256 over the points, D, kept, sight and the path chains of a `DistanceMatrix`."""
    h = hashlib.sha256()
    for a in (dm.points, dm.D, dm.kept, dm.sight, dm._ptr, dm._nodes):
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


#: The tables the suite rebuilds: each takes 15-25 s of CPU and `make test` must stay well
#: inside CI's 20 minutes. After a change to the kernels, check all of TABLES:
#: ``DICPP_ALL_TABLES=1 python -m pytest tests/geometry/test_thetastar_tables.py``.
CHECKED = TABLES if os.environ.get("DICPP_ALL_TABLES") else ["C60_zone"]


@pytest.mark.slow
@pytest.mark.parametrize("name", CHECKED)
def test_table_matches_recorded_digest(name):
    recorded = json.loads((DATA / "thesis_table_digests.json").read_text())
    assert table_digest(distance_matrix(_env(name), _points(name))) == recorded[name]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["C60_whole"])
def test_table_matches_frozen_old_kernels(name):
    from tests.geometry._theta_v1 import distance_matrix_v1

    env, pts = _env(name), _points(name)
    new = distance_matrix(env, pts)
    old = distance_matrix_v1(env, pts)
    for field, got in (("D", new.D), ("kept", new.kept), ("sight", new.sight),
                       ("ptr", new._ptr), ("nodes", new._nodes)):  # fmt: skip
        assert got.dtype == old[field].dtype and np.array_equal(got, old[field]), field
    n = len(pts)
    shape = voxel_grid(env).shape
    for a in range(n):
        for b in range(n):
            if not np.isfinite(new.D[a, b]) or old["sight"][a, b]:
                continue
            src, dst = (a, b) if old["kept"][a, b] else (b, a)
            q = src * n + dst
            chain = old["nodes"][old["ptr"][q] : old["ptr"][q + 1]][::-1]
            poly = np.stack(np.unravel_index(chain.astype(np.int64), shape), axis=1)
            if src != a:
                poly = poly[::-1]
            assert np.array_equal(new.path(a, b), poly), (a, b)


def test_goal_lengths_are_their_chains_summed_from_the_source():
    rng = np.random.default_rng(7)
    occ = rng.random((4, 14, 15)) < 0.25
    occ[:, 0, 0] = False
    env = Environment(occ, [0.0, 2.0, 3.0, 5.5], cell_m=2.0)
    grid = voxel_grid(env)
    free = np.flatnonzero(grid.moves.reshape(-1) != 0)
    sources = rng.choice(free, 6, replace=False)
    targets = rng.choice(free, 40, replace=False)
    need = rng.random((6, 40)) < 0.3
    need[0] = False  # a row with no goal is not searched
    dist, parents, _ = tk.theta_star_rows(grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves,
                                          grid.z, tk.OFFSETS, sources, targets, need)  # fmt: skip
    assert np.isinf(dist[0]).all()
    z = [float(v) for v in env.z]
    checked = 0
    for a in range(1, 6):
        for b in np.flatnonzero(need[a]):
            chain = [int(targets[b])]
            while parents[a, chain[-1]] >= 0:
                chain.append(int(parents[a, chain[-1]]))
            if chain[-1] != sources[a]:
                assert np.isinf(dist[a, b])  # unreached
                continue
            length = 0.0
            pts = [np.unravel_index(v, grid.shape) for v in chain[::-1]]
            for (k0, i0, j0), (k1, i1, j1) in zip(pts[:-1], pts[1:], strict=True):
                dx, dy, dz = float(j1 - j0), float(i1 - i0), z[k1] - z[k0]
                length = length + math.sqrt(dx * dx + dy * dy + dz * dz)
            assert dist[a, b] == length, (a, b)
            checked += 1
    assert checked > 20
