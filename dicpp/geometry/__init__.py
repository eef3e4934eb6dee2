"""Geometry: the free-segment test, sensing (coverage sets) and Theta* distances.

Everything here reads an `Environment` and nothing above it. Compiled kernels live
in private ``_x_kernels.py`` modules, each with a plain-Python ``_x_reference.py``
twin of the same names that the tests compare it with.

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

from dicpp.geometry.sensing import Coverage, coverage, coverage_levels, ground_radius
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
    "DistanceMatrix",
    "ThetaStarResult",
    "distance_matrix",
    "path_length",
    "theta_star",
]
