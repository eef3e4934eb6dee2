"""Coverage sets: which free ground cells each candidate viewpoint sees.

The rule (design note section 2): from the centre of free voxel (k, i, j), k >= 1,
a conic camera of half apex angle alpha sees ground cell (i', j') when

* the horizontal distance between the cell centres is at most
  r_k = z_k * tan(alpha) cells (1e-9 tolerance), and
* the segment from the viewpoint to the ground point (j' + 0.5, i' + 0.5, 0) is
  free, with the same conservative voxel test that flight uses
  (`dicpp.geometry._segment_kernels.segment_free`), so what is seen is also what a straight
  flight line would clear.

One ray is cast per (viewpoint, ground cell) pair within the radius, by the compiled
`dicpp.geometry._sensing_kernels.coverage_csr` or its plain-Python twin of the same
name in `dicpp.geometry._sensing_reference`, over the environment's shared
`dicpp.geometry.grid.VoxelGrid`. The compiled kernel walks each disc offset of a level
once and tests every ray of that offset from the kept list of its walk's tests, on the
64 viewpoints of a row word at once (same answer, bit for bit; see that module).

Progress: `coverage` casts the rays in chunks of viewpoints (about `_RAYS_PER_CHUNK`
candidate rays each, every chunk still parallel inside the kernel) and, between two
chunks, logs how far it is (the share of viewpoints done and the time left, through
`dicpp._progress.Progress`) on this module's logger, ``dicpp.geometry.sensing``, at
INFO; a level done within a few seconds logs nothing. Each viewpoint's row is computed
alone, so the chunks change neither the matrix nor its dtypes.

The visibility check of a map at one field of view lives here too
(`unseen_ground_cells`, `validate_visibility`): `dicpp.world.validate` can only check
what holds at every field of view, since it stands below the sensing rule.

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

import logging
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from dicpp._progress import Progress
from dicpp._validators import check_alpha, check_choice, check_level
from dicpp.errors import UncoverableCellError
from dicpp.geometry import _sensing_kernels, _sensing_reference
from dicpp.geometry.grid import voxel_grid
from dicpp.world.environment import Environment
from dicpp.world.validate import Unreachable, roofed_ground_cells, validate_map

__all__ = [
    "Coverage",
    "coverage",
    "coverage_levels",
    "ground_radius",
    "ray_counts",
    "unseen_ground_cells",
    "validate_visibility",
]

_TWINS = {"numba": _sensing_kernels, "python": _sensing_reference}

logger = logging.getLogger(__name__)

# Candidate rays (viewpoints x disc cells) per kernel call: small enough for a level of a
# large floor plan to report its progress every few seconds, large enough for the calls
# to cost nothing next to their rays and to keep both cores busy (a level of a built-in
# map is one to a few chunks). Also bounds a call's flag array to this many bytes.
_RAYS_PER_CHUNK = 1 << 24
# Seconds before the first progress line and between two (`Progress`'s ``every``).
_PROGRESS_EVERY = 5.0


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
        The compiled kernel (`dicpp.geometry._sensing_kernels`, parallel over
        viewpoints) or its exact plain-Python twin
        (`dicpp.geometry._sensing_reference`), which is slow and meant for tests on
        small grids; both give the same matrix.

    Returns
    -------
    Coverage
    """
    radius = ground_radius(env, level, alpha_deg)
    check_choice(kernel, tuple(_TWINS), "kernel")
    viewpoints = np.argwhere(~env.occ[level]).astype(np.int64)
    ground = np.argwhere(env.free_ground).astype(np.int64)
    grid = voxel_grid(env)
    gidx = _index_grid(ground, env.shape)
    # viewpoints per chunk, from the number of disc cells a viewpoint tests at most
    disc = (2 * int(np.floor(radius + 1e-9)) + 1) ** 2
    step = max(1, _RAYS_PER_CHUNK // disc)
    progress = Progress(logger, f"coverage sets of level {level} at {float(alpha_deg):g} deg",
                        len(viewpoints), unit="viewpoints", every=_PROGRESS_EVERY)
    ptrs, parts, seen = [np.zeros(1, dtype=np.int64)], [], 0
    for start in range(0, max(len(viewpoints), 1), step):  # one call when there are none
        chunk = viewpoints[start : start + step]
        ptr, idx = _TWINS[kernel].coverage_csr(
            grid.colmask, grid.zlo, grid.zhi, chunk, float(env.z[level]), radius, gidx
        )
        ptrs.append(ptr[1:] + seen)  # the chunk's rows after the rows before it
        parts.append(idx)
        seen += len(idx)
        progress.step(start + len(chunk))
    indptr, indices = np.concatenate(ptrs), np.concatenate(parts)
    data = np.ones(len(indices), dtype=bool)
    matrix = sp.csr_matrix((data, indices, indptr), shape=(len(viewpoints), len(ground)))
    return Coverage(level, float(alpha_deg), radius, viewpoints, ground, matrix)


def ray_counts(env: Environment, cov: Coverage) -> np.ndarray:
    """(n,) int64: rays `coverage` casts from each viewpoint of ``cov``, one per row.

    A ray is one segment test (viewpoint, free ground cell within the radius): the
    pairs the definition tests (`dicpp.geometry._sensing_reference` calls its segment
    test exactly once for each), whichever kernel computed the sets. Counted here from
    the inputs alone, so the count is the same on every machine, for every kernel, and
    for sets read from a cache: the number of free ground cells in the viewpoint's
    disc ``di^2 + dj^2 <= r^2 + 1e-9``, clipped to the map.

    Examples
    --------
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 5, 5), bool), [0, 2], cell_m=2.0)
    >>> counts = ray_counts(env, coverage(env, 1, 45.0))   # r = 1: a plus of 5 cells
    >>> int(counts[12]), int(counts[0]), int(counts.sum())  # centre, corner, all
    (5, 3, 105)
    """
    from scipy.ndimage import correlate  # only here: the sets themselves do not need it

    r = float(cov.radius)
    reach = int(np.floor(r + 1e-9))
    d = np.arange(-reach, reach + 1)
    disc = ((d[:, None] ** 2 + d[None, :] ** 2) <= r * r + 1e-9).astype(np.int64)
    ground = np.zeros(env.shape, dtype=np.int64)
    ground[cov.ground[:, 0], cov.ground[:, 1]] = 1
    near = correlate(ground, disc, mode="constant", cval=0)
    return near[cov.viewpoints[:, 0], cov.viewpoints[:, 1]].astype(np.int64)


def coverage_levels(env: Environment, alpha_deg: float) -> dict[int, Coverage]:
    """`coverage` of every flight level 1 .. K-1, keyed by level."""
    return {k: coverage(env, k, alpha_deg) for k in range(1, env.n_levels)}


def unseen_ground_cells(env: Environment, alpha_deg: float) -> np.ndarray:
    """(N, 2) rows and columns of free ground cells no viewpoint of their zone sees at alpha.

    Only the cells that fail the check for every field of view
    (`dicpp.world.validate.roofed_ground_cells`: the voxel straight above at level 1 is
    occupied) can be unseen; each is checked with the full sensing rule at
    ``alpha_deg``, from every free viewpoint of every level in the cell's zone.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((3, 5, 5), bool); occ[1, 2, 2] = True    # a block over (2, 2)
    >>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
    >>> unseen_ground_cells(env, 30.0).tolist(), unseen_ground_cells(env, 70.0).tolist()
    ([[2, 2]], [])
    """
    check_alpha(alpha_deg)
    suspects = roofed_ground_cells(env)
    if not suspects.size:
        return suspects
    seen = np.zeros(env.shape, dtype=bool)
    labels = env.division.labels() if env.division is not None else np.zeros(env.shape, int)
    for k in range(1, env.n_levels):
        cov = coverage(env, k, alpha_deg)
        vp_zone = labels[cov.viewpoints[:, 0], cov.viewpoints[:, 1]]
        coo = cov.matrix.tocoo()
        gi, gj = cov.ground[coo.col, 0], cov.ground[coo.col, 1]
        same = vp_zone[coo.row] == labels[gi, gj]
        seen[gi[same], gj[same]] = True
    return suspects[~seen[suspects[:, 0], suspects[:, 1]]]


def validate_visibility(
    env: Environment,
    alpha_deg: float,
    *,
    unreachable: Unreachable = "error",
    source: str = "",
) -> Environment:
    """`dicpp.world.validate.validate_map` with the visibility check made at one field of view.

    The zone-type and reachability checks are the world's; instead of requiring
    every free ground cell to be visible at every field of view, it requires each to
    be seen at ``alpha_deg`` by some viewpoint of its zone (`unseen_ground_cells`).

    Parameters
    ----------
    env : Environment
    alpha_deg : float
        Half apex angle of the camera, degrees, 0 < alpha < 90.
    unreachable : {"error", "obstacle"}
        As in `dicpp.world.validate.validate_map`.
    source : str
        Prefix for error messages (the map file).

    Returns
    -------
    Environment
        ``env``, or a copy with its unreachable voxels made obstacles when asked.

    Raises
    ------
    UncoverableCellError
        Naming the first free ground cell nothing sees, and how many there are.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((3, 5, 5), bool); occ[1, 2, 2] = True
    >>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
    >>> validate_visibility(env, 70.0) is env
    True
    >>> validate_visibility(env, 30.0, source="m.yaml")
    Traceback (most recent call last):
    ...
    dicpp.errors.UncoverableCellError: m.yaml: free ground cell (2, 2) cannot be seen \
from any viewpoint of its zone with alpha = 30 deg (1 such cells)
    """
    env = validate_map(env, unreachable=unreachable, any_fov=False, source=source)
    unseen = unseen_ground_cells(env, alpha_deg)
    if unseen.size:
        prefix = f"{source}: " if source else ""
        i, j = (int(v) for v in unseen[0])
        raise UncoverableCellError(
            f"{prefix}free ground cell ({i}, {j}) cannot be seen from any viewpoint of its "
            f"zone with alpha = {alpha_deg:g} deg ({len(unseen)} such cells)"
        )
    return env
