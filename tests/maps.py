"""The hand-made maps that more than one test file builds, in one place.

Plain builder functions (no pytest here): each call returns a fresh
:class:`~dicpp.world.Environment`, so a test may change its map without touching
another test's. Import them by their package path, ``from tests.maps import hand_env``
(``tests/`` is a package; pytest puts the repository root on ``sys.path``). Maps used
by one test file only stay in that file, next to the hand computations that rely on
them; the fixtures built on these maps (``walls_tours``) are in ``tests/conftest.py``.

Grids below are drawn row 0 at the top, column 0 at the left; ``#`` is an obstacle
from the ground up, ``^`` one over free ground (a roof or canopy, so its zone is of
type 2), ``x`` an obstacle on one level only, ``D`` the depot. Levels are the
default ``heights_m = 0, 2, 4, ...`` m with ``cell_m = 2`` (z = 0, 1, 2, ... cells)
unless a builder says otherwise.

The maps
--------
``open_field(k, r, c)``
    No obstacle at all: Theta* distances are Euclidean and a viewpoint sees its whole
    disc, so expected answers come from coordinates alone; also the smallest valid
    map for argument checks (``open_field(2, 3, 3)``).
``split_at_column(shape, col)``
    Not a map but the division most divided test maps use: columns ``0..col-1`` are
    the first zone (``west``, type 1 by default), the rest the second (``east``, type
    2). ``names=("left", "right")`` and other ``types`` serve the validation tests.
``wall_with_gap()``
    7 x 9 cells, 3 levels, a full-height wall in column 4 over rows 0-4; rows 5-6 are
    the gap, so a tour between the halves needs via points::

        . . . . # . . . .
        . . . . # . . . .
        . . . . # . . . .
        . . . . # . . . .
        . . . . # . . . .
        . . . . . . . . .
        x . . . . . . . .   x: voxel (1, 6, 0) with one_level_obstacle=True

``walls_env()``
    ``wall_with_gap`` in awkward metres (heights 0, 2.5, 4.1 m, ``cell_m`` 1.7, depot
    (0, 1), named ``walls``) so that no waypoint value is trivially an integer; the
    io and campaign tests write and read its tours (``walls_tours`` in conftest.py).
``hand_env()`` and ``shed_env()``
    12 x 16 cells, 4 levels, depot (0, 0), ``split_at_column((12, 16), 8)``; small
    enough for every planner and merge to run in well under a second, and shaped so
    that their tours can be worked out by hand (tests/planning/test_zones.py gives
    the geometry)::

        rows   hand (alpha 85 deg)                shed (alpha 60 deg)
        0      D . . . . . . . | . . . . . . . .  D . . . . . . . | . . . . . . . .
        1-4    . . . . . . . . | . . . . . . . .  . . . . . . . . | . . . . . . . .
        5-7    . . . . . . . . | . . . . . . . .  . . . . . . . . | ^ ^ ^ ^ ^ ^ ^ ^
        8-9    . . . # # . . . | . . . . . . . .  . . # # . . . . | ^ ^ ^ ^ ^ ^ ^ ^
        10-11  . . . . . . . . | . . . . . . ^ ^  . . . . . . . . | ^ ^ ^ ^ ^ ^ ^ ^

    hand: the box is one level high (level 0), the roof covers levels 2-3.
    shed: the box is two levels high (levels 0-1), the canopy covers levels 2-3 over
    rows 5-11, columns 8-15. Both are checked with ``validate_visibility`` at their
    field of view. ``HAND_SHED_SHAPE``, ``DEPOT_XYZ`` and ``voxel_xyz`` are the
    shape, the depot's point and the cell-unit point of a voxel the hand checks use.
``tiny_env()``
    10 x 14 cells, 4 levels, ``split_at_column((10, 14), 7)``: the map the report
    tests run through the whole campaign pipeline (two alphas, four methods)::

        . . . . . . . | . . . . . . .
        . . . . . . . | . . . . . . .
        . . # # . . . | . . . . . . .    #: rows 2-3, cols 2-3, levels 0-2
        . . # # . . . | . . ^ ^ ^ . .    ^: rows 3-5, cols 9-11, levels 2-3
        . . . . . . . | . . ^ ^ ^ . .
        . . . . . . . | . . ^ ^ ^ . .
        . . . . # # . | . . . . . . .    #: rows 6-7, cols 4-5, levels 0-1
        . . . . # # . | . . . # . . .    #: rows 7-8, col 10, every level
        . . . . . . . | . . . # . . .
        . . . . . . . | . . . . . . .

>>> open_field(2, 3, 3).shape
(3, 3)
>>> [z.name for z in hand_env().division.zones]
['west', 'east']
"""

from __future__ import annotations

import numpy as np

from dicpp.geometry.sensing import validate_visibility
from dicpp.world import Division, Environment, Zone

HAND_SHED_SHAPE = (12, 16)
#: The depot (0, 0) of hand and shed as a point (x, y, z) in cells: its ground voxel's centre.
DEPOT_XYZ = np.array([0.5, 0.5, 0.0])


def open_field(k: int, r: int, c: int, *, heights_m=None, **kw) -> Environment:
    """``k`` levels of ``r`` x ``c`` free cells; heights 0, 2, 4, ... m unless given."""
    if heights_m is None:
        heights_m = [2 * level for level in range(k)]
    return Environment(np.zeros((k, r, c), bool), heights_m, **kw)


def split_at_column(shape, col: int, *, types=(1, 2), names=("west", "east")) -> Division:
    """Two zones of a ``shape`` (rows, cols) map: columns before ``col``, and the rest."""
    first = np.zeros(shape, bool)
    first[:, :col] = True
    return Division((Zone(names[0], types[0], first), Zone(names[1], types[1], ~first)))


def wall_with_gap(*, heights_m=(0, 2, 4), one_level_obstacle: bool = False, **kw) -> Environment:
    """7 x 9 cells, 3 levels; a full-height wall in column 4, rows 0-4 (gap at rows 5-6).

    ``one_level_obstacle`` also blocks voxel (1, 6, 0), so the levels' grids differ.
    Other keywords (``cell_m``, ``depot``, ``name``) go to the Environment.
    """
    occ = np.zeros((3, 7, 9), bool)
    occ[:, :5, 4] = True
    if one_level_obstacle:
        occ[1, 6, 0] = True
    return Environment(occ, list(heights_m), **kw)


def walls_env(*, one_level_obstacle: bool = False) -> Environment:
    """``wall_with_gap`` at heights 0, 2.5, 4.1 m, ``cell_m`` 1.7, depot (0, 1), "walls"."""
    return wall_with_gap(
        heights_m=(0, 2.5, 4.1),
        cell_m=1.7,
        depot=(0, 1),
        name="walls",
        one_level_obstacle=one_level_obstacle,
    )


def hand_env() -> Environment:
    """The ``hand`` map (module docstring), checked for visibility at alpha = 85 deg."""
    occ = np.zeros((4, *HAND_SHED_SHAPE), bool)
    occ[0, 8:10, 3:5] = True
    occ[2:4, 10:12, 14:16] = True
    division = split_at_column(HAND_SHED_SHAPE, 8)
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="hand", division=division)
    return validate_visibility(env, 85.0)


def shed_env() -> Environment:
    """The ``shed`` map (module docstring), checked for visibility at alpha = 60 deg."""
    occ = np.zeros((4, *HAND_SHED_SHAPE), bool)
    occ[0:2, 8:10, 2:4] = True
    occ[2:4, 5:12, 8:16] = True
    division = split_at_column(HAND_SHED_SHAPE, 8)
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="shed", division=division)
    return validate_visibility(env, 60.0)


def voxel_xyz(env: Environment, p) -> np.ndarray:
    """The centre of voxel ``p = (level, row, col)`` as (x, y, z) in cells."""
    return np.array([p[2] + 0.5, p[1] + 0.5, env.z[p[0]]])


def tiny_env() -> Environment:
    """The ``tiny`` map of the report tests (module docstring)."""
    occ = np.zeros((4, 10, 14), bool)
    occ[:3, 2:4, 2:4] = True       # west: a building up to level 2
    occ[:2, 6:8, 4:6] = True       # west: a lower one
    occ[2:, 3:6, 9:12] = True      # east: a roof over free ground (type 2)
    occ[:, 7:9, 10:11] = True      # east: a pillar through every level
    division = split_at_column((10, 14), 7)
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="tiny", division=division)
