"""Coverage sets: which free ground cells each candidate viewpoint sees.

The rule (design note section 2): from the centre of free voxel (k, i, j), k >= 1,
a conic camera of half apex angle alpha sees ground cell (i', j') when

* the horizontal distance between the cell centres is at most
  r_k = z_k * tan(alpha) cells (1e-9 tolerance), and
* the segment from the viewpoint to the ground point (j' + 0.5, i' + 0.5, 0) is
  free, with the same conservative voxel test that flight uses
  (`dicpp.geometry._segment_kernels.segment_free`), so what is seen is also what a straight
  flight line would clear.

One ray is cast per (viewpoint, ground cell) pair within the radius.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 5, 5), bool), [0, 2], cell_m=2.0)
>>> cov = coverage(env, 1, 45.0)       # r = 1 cell at z = 1
>>> int(cov.matrix[12].sum())          # the centre viewpoint sees a plus shape
5
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from dicpp._validators import check_alpha, check_choice, check_level
from dicpp.geometry import _segment_kernels as _kernels
from dicpp.geometry._segment_reference import coverage_ref
from dicpp.world.environment import Environment

__all__ = ["Coverage", "coverage", "coverage_levels", "ground_radius"]


def ground_radius(env: Environment, level: int, alpha_deg: float) -> float:
    """Radius in cells of the ground disc seen from ``level``: z_k * tan(alpha).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 2, 2), bool), [0, 2, 4], cell_m=2.0)
    >>> round(ground_radius(env, 2, 60.0), 4)
    3.4641
    """
    check_alpha(alpha_deg)
    check_level(level, env.n_levels)
    return float(env.z[level] * np.tan(np.radians(alpha_deg)))


@dataclass(frozen=True, eq=False)
class Coverage:
    """Visibility of the free ground cells from the free voxels of one level.

    Attributes
    ----------
    level : int
    alpha_deg : float
    radius : float
        Ground radius in cells.
    viewpoints : ndarray of int64, shape (n, 2)
        (row, col) of the free voxels at ``level``, row-major order; row v of
        ``matrix``.
    ground : ndarray of int64, shape (m, 2)
        (row, col) of the free ground cells, row-major order; column g of ``matrix``.
    matrix : scipy.sparse.csr_matrix of bool, shape (n, m)
        ``matrix[v, g]`` is True when viewpoint v sees ground cell g.
    """

    level: int
    alpha_deg: float
    radius: float
    viewpoints: np.ndarray
    ground: np.ndarray
    matrix: sp.csr_matrix

    def ground_index(self, shape: tuple[int, int]) -> np.ndarray:
        """(R, C) int64: column of ``matrix`` for each free ground cell, -1 elsewhere."""
        return _index_grid(self.ground, shape)

    def viewpoint_index(self, shape: tuple[int, int]) -> np.ndarray:
        """(R, C) int64: row of ``matrix`` for each free voxel of the level, -1 elsewhere."""
        return _index_grid(self.viewpoints, shape)


def _index_grid(cells: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(R, C) int64 grid holding n at ``cells[n]`` and -1 elsewhere."""
    g = np.full(shape, -1, dtype=np.int64)
    g[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
    return g


def coverage(
    env: Environment,
    level: int,
    alpha_deg: float,
    *,
    kernel: Literal["numba", "python"] = "numba",
) -> Coverage:
    """Coverage sets of every free voxel of ``level`` over the free ground cells.

    Parameters
    ----------
    env : Environment
    level : int
        Flight level, 1 .. K-1.
    alpha_deg : float
        Half apex angle of the camera cone, in degrees, 0 < alpha < 90.
    kernel : {"numba", "python"}
        The compiled kernel (parallel over viewpoints) or the exact plain-Python
        reference, which is slow and meant for tests on small grids.

    Returns
    -------
    Coverage
    """
    radius = ground_radius(env, level, alpha_deg)
    viewpoints = np.argwhere(~env.occ[level]).astype(np.int64)
    ground = np.argwhere(env.free_ground).astype(np.int64)
    zv = float(env.z[level])
    shape = (len(viewpoints), len(ground))
    if kernel == "python":
        dense = coverage_ref(env.occ, env.zlo, env.zhi, level, zv, radius)
        matrix = sp.csr_matrix(dense, shape=shape, dtype=bool)
    elif kernel == "numba":
        gidx = _index_grid(ground, env.shape)
        colmask = _kernels.column_masks(env.occ)
        indptr, indices = _kernels.coverage_csr(
            colmask, env.zlo, env.zhi, viewpoints, zv, radius, gidx
        )
        data = np.ones(len(indices), dtype=bool)
        matrix = sp.csr_matrix((data, indices, indptr), shape=shape)
    else:
        check_choice(kernel, ("numba", "python"), "kernel")
    return Coverage(level, float(alpha_deg), radius, viewpoints, ground, matrix)


def coverage_levels(env: Environment, alpha_deg: float) -> dict[int, Coverage]:
    """`coverage` of every flight level 1 .. K-1, keyed by level."""
    return {k: coverage(env, k, alpha_deg) for k in range(1, env.n_levels)}
