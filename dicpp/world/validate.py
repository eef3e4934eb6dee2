"""Checks that need the geometry: zone types, reachability, visibility.

`Environment` itself checks the structure (shapes, heights, depot, zones); this
module checks what the planners rely on (design note section 3, thesis section 5.1).
It stands on the environment model alone, so its visibility check is the one that
holds at every field of view; the check at one half apex angle needs the sensing
rule and lives above, in `dicpp.geometry.sensing.validate_visibility`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy import ndimage

from dicpp.errors import InputError, UncoverableCellError, UnreachableCellError, ZoneTypeError
from dicpp.world.environment import Environment, overhang_columns

__all__ = ["validate_map", "unreachable_voxels", "check_zone_types", "roofed_ground_cells"]

Unreachable = Literal["error", "obstacle"]


def unreachable_voxels(env: Environment) -> np.ndarray:
    """(K, R, C) bool: free voxels not connected to the depot through free voxels.

    Connectivity is through shared faces (6-neighbourhood): under the conservative
    free-segment rule a diagonal move is possible only when every voxel it touches
    is free, so 26-neighbour flight reaches exactly the face-connected component.
    A yard walled in at the ground but open to the sky is reachable from above.

    Examples
    --------
    >>> occ = np.zeros((2, 3, 3), bool); occ[:, 1, :] = True  # a full-height wall
    >>> env = Environment(occ, [0, 2])
    >>> int(unreachable_voxels(env).sum())   # the far row, on both levels
    6
    """
    free = ~env.occ
    structure = ndimage.generate_binary_structure(3, 1)
    labels, _ = ndimage.label(free, structure=structure)
    di, dj = env.depot
    return free & (labels != labels[0, di, dj])


def check_zone_types(env: Environment) -> None:
    """Raise `ZoneTypeError` if a zone's declared type contradicts the grid.

    Type 1 requires that no column of the zone has a free voxel under an occupied
    one; type 2 requires at least one such column (a roof over free space).
    """
    if env.division is None:
        return
    over = overhang_columns(env.occ)
    for zone in env.division:
        cells = np.argwhere(over & zone.mask)
        if zone.type == 1 and cells.size:
            i, j = (int(v) for v in cells[0])
            k = int(np.nonzero(env.occ[1:, i, j] & ~env.occ[:-1, i, j])[0][0]) + 1
            raise ZoneTypeError(
                f"zones: zone {zone.name!r} is declared type 1 (open field) but column "
                f"({i}, {j}) has an obstacle at level {k} over a free level {k - 1} "
                f"({len(cells)} such columns); declare it type 2 or fix the grid"
            )
        if zone.type == 2 and not cells.size:
            raise ZoneTypeError(
                f"zones: zone {zone.name!r} is declared type 2 (sheds) but no column of it "
                "has a free level under an obstacle; declare it type 1"
            )


def roofed_ground_cells(env: Environment) -> np.ndarray:
    """(N, 2) rows and columns of free ground cells under an obstacle at level 1.

    These are the cells some field of view cannot see.

    The test holds for every field of view: a cell counts as seen when the voxel
    straight above it at level 1 is free (that viewpoint sees it at any alpha, and
    any higher one straight above looks through it). For the check at one alpha,
    see `dicpp.geometry.sensing.unseen_ground_cells`, which checks only these.

    Examples
    --------
    >>> occ = np.zeros((2, 2, 3), bool); occ[1, 0, 2] = True   # a block over (0, 2)
    >>> roofed_ground_cells(Environment(occ, [0, 2])).tolist()
    [[0, 2]]
    """
    return np.argwhere(env.free_ground & env.occ[1])


def validate_map(
    env: Environment,
    *,
    unreachable: Unreachable = "error",
    any_fov: bool = True,
    source: str = "",
    obstacle_hint: str = "set `unreachable: obstacle`",
) -> Environment:
    """Run every geometric check; return the environment (changed only as asked).

    Parameters
    ----------
    env : Environment
    unreachable : {"error", "obstacle"}
        What to do with free voxels that cannot be reached from the depot:
        raise `UnreachableCellError` (default, the thesis's "no closed yards"), or
        turn them into obstacles and go on.
    any_fov : bool
        Check that every free ground cell is visible at every field of view
        (`roofed_ground_cells`). False leaves visibility to the caller, as
        `dicpp.geometry.sensing.validate_visibility` does to check it at one alpha.
    source : str
        Prefix for error messages (the map file).
    obstacle_hint : str
        How the caller asks for ``unreachable="obstacle"``, for the error's hint: the
        map.yaml key by default; an importer's command line names its flag instead.

    Examples
    --------
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2])
    >>> validate_map(env) is env
    True
    """
    prefix = f"{source}: " if source else ""
    if unreachable not in ("error", "obstacle"):
        raise InputError(f"unreachable must be 'error' or 'obstacle', got {unreachable!r}")
    _check_zone_types(env, prefix)
    env = _reachable(env, unreachable, prefix, obstacle_hint)
    if any_fov:
        _check_visible_at_any_fov(env, prefix)
    return env


def _check_zone_types(env: Environment, prefix: str) -> None:
    try:
        check_zone_types(env)
    except ZoneTypeError as e:
        raise ZoneTypeError(prefix + str(e)) from None


def _reachable(env: Environment, unreachable: Unreachable, prefix: str,
               obstacle_hint: str) -> Environment:
    """``env``, or with its unreachable voxels made obstacles (and zone types checked again)."""
    lost = unreachable_voxels(env)
    if not lost.any():
        return env
    if unreachable == "error":
        k, i, j = (int(v) for v in np.argwhere(lost)[0])
        raise UnreachableCellError(
            f"{prefix}{int(lost.sum())} free voxels cannot be reached from the depot "
            f"{env.depot} in 3D, e.g. level {k} row {i} col {j} (a closed yard or "
            f"room); open it, or {obstacle_hint} to treat them as obstacles"
        )
    env = env.replace(occ=env.occ | lost)
    _check_zone_types(env, prefix)
    return env


def _check_visible_at_any_fov(env: Environment, prefix: str) -> None:
    unseen = roofed_ground_cells(env)
    if unseen.size:
        i, j = (int(v) for v in unseen[0])
        # The check must hold for every FOV, and a narrow cone sees a cell only from
        # straight above it.
        raise UncoverableCellError(
            f"{prefix}free ground cell ({i}, {j}) lies under an obstacle at level 1, so "
            f"a narrow field of view cannot see it from any viewpoint ({len(unseen)} "
            "such cells); free the voxel above it or make the cell an obstacle"
        )
