"""The compiled form of an environment's grid, built once and shared by every kernel.

Sensing, Theta* and tour validation all hand the same arrays to the compiled
kernels: the occupancy packed into one bitmask per column, the slab bounds and
altitudes as contiguous float64, and for Theta* the summed-area tables and the move
masks. `voxel_grid` builds them once per `Environment` object and keeps them while
the environment lives (an environment's arrays are read-only, so they cannot go out
of date); the tables only Theta* needs are computed on first use.

Grid representation
-------------------
``colmask[i, j]`` is a uint64 whose bit k is set when voxel (k, i, j) is occupied,
so one load answers "is any level in this z-range occupied in this column"; hence at
most 64 levels. ``sat[k]`` is the summed-area table of level k, ``moves[k, i, j]``
has bit n set when the straight move to neighbour
``dicpp.geometry._theta_kernels.OFFSETS[n]`` is free.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> occ = np.zeros((2, 2, 3), bool); occ[1, 0, 2] = True
>>> grid = voxel_grid(Environment(occ, [0, 2]))
>>> int(grid.colmask[0, 2]), grid.shape     # bit 1: level 1 of column (0, 2)
(2, (2, 2, 3))
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from dicpp.errors import MapError
from dicpp.geometry import _theta_kernels as _tk
from dicpp.world.environment import Environment

__all__ = ["MAX_LEVELS", "OFFSETS", "VoxelGrid", "column_masks", "level_tables", "voxel_grid"]

MAX_LEVELS = 64

#: (26, 3) neighbour offsets (dk, di, dj): bit n of `VoxelGrid.moves` is the move by
#: ``OFFSETS[n]``.
OFFSETS = _tk.OFFSETS

# Grids of at most this many voxels get their move masks on the calling thread.
_SERIAL_VOXELS = 1 << 16


def column_masks(occ: np.ndarray) -> np.ndarray:
    """(R, C) uint64 bitmasks of the occupied levels of every column.

    Examples
    --------
    >>> occ = np.zeros((3, 1, 1), bool); occ[0] = occ[2] = True
    >>> int(column_masks(occ)[0, 0])
    5
    """
    occ = np.asarray(occ, dtype=bool)
    if occ.shape[0] > MAX_LEVELS:
        raise MapError(f"at most {MAX_LEVELS} levels are supported, got {occ.shape[0]}")
    weights = np.left_shift(np.uint64(1), np.arange(occ.shape[0], dtype=np.uint64))
    return np.tensordot(weights, occ.astype(np.uint64), axes=(0, 0)).astype(np.uint64)


def level_tables(occ: np.ndarray) -> np.ndarray:
    """(K, R + 1, C + 1) int32 summed-area tables of the occupied voxels of every level.

    Examples
    --------
    >>> occ = np.zeros((2, 2, 3), bool); occ[1, 1, 2] = True
    >>> int(level_tables(occ)[1, 2, 3]), int(level_tables(occ)[1, 1, 3])
    (1, 0)
    """
    occ = np.asarray(occ, dtype=bool)
    nk, nr, nc = occ.shape
    sat = np.zeros((nk, nr + 1, nc + 1), dtype=np.int32)
    sat[:, 1:, 1:] = occ.astype(np.int32).cumsum(axis=1).cumsum(axis=2)
    return sat


def _frozen(a: np.ndarray) -> np.ndarray:
    # Shared by every caller of the grid: nobody may write into it.
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class VoxelGrid:
    """The arrays the compiled kernels read, for one environment.

    Attributes
    ----------
    colmask : ndarray of uint64, shape (R, C)
        Bit k set when voxel (k, i, j) is occupied.
    zlo, zhi, z : ndarray of float64, shape (K,)
        Slab bounds and level altitudes in cell units.
    free : ndarray of bool, shape (K, R, C)
        True where a voxel is free.
    shape : (int, int, int)
        (K, R, C).
    sat : ndarray of int32, shape (K, R + 1, C + 1)
        Summed-area tables of the occupied voxels (computed on first use).
    moves : ndarray of uint32, shape (K, R, C)
        Free 26-neighbour moves (computed on first use, in parallel).
    """

    colmask: np.ndarray
    zlo: np.ndarray
    zhi: np.ndarray
    z: np.ndarray
    free: np.ndarray
    shape: tuple[int, int, int]

    @classmethod
    def build(cls, env: Environment) -> VoxelGrid:
        """The grid of ``env``, uncached (use `voxel_grid` to share it)."""
        return cls(
            colmask=_frozen(column_masks(env.occ)),
            zlo=np.ascontiguousarray(env.zlo, dtype=np.float64),
            zhi=np.ascontiguousarray(env.zhi, dtype=np.float64),
            z=np.ascontiguousarray(env.z, dtype=np.float64),
            free=_frozen(~env.occ),
            shape=tuple(int(n) for n in env.occ.shape),
        )

    @cached_property
    def sat(self) -> np.ndarray:
        return _frozen(level_tables(~self.free))

    @cached_property
    def moves(self) -> np.ndarray:
        # The same masks either way; a small grid's (a crop of `dicpp.planning.lazy`)
        # take less time than waking numba's threads, which under load is tens of ms.
        small = self.free.size <= _SERIAL_VOXELS
        masks = (_tk.move_masks_serial if small else _tk.move_masks)(
            self.colmask, self.zlo, self.zhi, self.free, self.z, _tk.OFFSETS
        )
        return _frozen(masks)


_GRIDS: weakref.WeakKeyDictionary[Environment, VoxelGrid] = weakref.WeakKeyDictionary()


def voxel_grid(env: Environment) -> VoxelGrid:
    """The shared `VoxelGrid` of ``env``, built on the first call for this object.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 3, 3), bool), [0, 2, 4])
    >>> voxel_grid(env) is voxel_grid(env)
    True
    >>> int(voxel_grid(env).moves[1, 1, 1]).bit_count()   # every neighbour is free
    26
    """
    grid = _GRIDS.get(env)
    if grid is None:
        grid = VoxelGrid.build(env)
        _GRIDS[env] = grid
    return grid
