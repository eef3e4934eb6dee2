"""Geometry: the free-segment test, sensing (coverage sets) and Theta* distances.

Everything here reads an `Environment` and nothing above it. The compiled form of
an environment (`VoxelGrid`: column bit masks, slab bounds, level tables, move
masks) is built once per environment by `voxel_grid` and shared by sensing, Theta*
and tour validation. Compiled kernels live in private ``_x_kernels.py`` modules,
decorated by `dicpp._jit.kernel` (numba's cache keyed on every kernel
source), each with a plain-Python ``_x_reference.py`` twin of the same names and
signatures that the tests run on the same cases.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2])
>>> coverage(env, 1, 45.0).matrix.shape      # 9 viewpoints at level 1, 9 ground cells
(9, 9)
>>> round(float(distance_matrix(env, [(0, 0, 0), (0, 2, 2)]).D[0, 1]), 4)
2.8284
"""

from dicpp.geometry.grid import VoxelGrid, voxel_grid
from dicpp.geometry.sensing import (
    Coverage,
    coverage,
    coverage_levels,
    ground_radius,
    unseen_ground_cells,
    validate_visibility,
)
from dicpp.geometry.thetastar import (
    DistanceMatrix,
    ThetaStarResult,
    distance_matrix,
    path_length,
    theta_star,
)

__all__ = [
    "Coverage",
    "coverage",
    "coverage_levels",
    "ground_radius",
    "unseen_ground_cells",
    "validate_visibility",
    "DistanceMatrix",
    "ThetaStarResult",
    "distance_matrix",
    "path_length",
    "theta_star",
    "VoxelGrid",
    "voxel_grid",
]
