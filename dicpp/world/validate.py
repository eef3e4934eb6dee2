"""Checks that need the geometry: zone types, reachability, visibility.

`Environment` itself checks the structure (shapes, heights, depot, zones); this
module checks what the planners rely on (design note section 3, thesis section 5.1).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy import ndimage

from dicpp.errors import InputError, UncoverableCellError, UnreachableCellError, ZoneTypeError
from dicpp.world.environment import Environment, overhang_columns

__all__ = ["validate", "unreachable_voxels", "check_zone_types", "unseen_ground_cells"]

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


def unseen_ground_cells(env: Environment, alpha_deg: float | None = None) -> np.ndarray:
    """(N, 2) rows and columns of free ground cells that no viewpoint of their zone sees.

    With ``alpha_deg=None`` the test holds for every field of view: a cell counts
    as seen when the voxel straight above it at level 1 is free (that viewpoint
    sees it at any alpha, and any higher one straight above looks through it).
    With an ``alpha_deg`` the cells failing that test are checked with the full
    sensing rule at that alpha, from every free viewpoint in the cell's zone.
    """
    suspects = env.free_ground & env.occ[1]
    if alpha_deg is None or not suspects.any():
        return np.argwhere(suspects)
    from dicpp.geometry.sensing import coverage  # deferred: sensing imports the world model

    seen = np.zeros(env.shape, dtype=bool)
    labels = env.division.labels() if env.division is not None else np.zeros(env.shape, int)
    for k in range(1, env.n_levels):
        cov = coverage(env, k, alpha_deg)
        vp_zone = labels[cov.viewpoints[:, 0], cov.viewpoints[:, 1]]
        coo = cov.matrix.tocoo()
        gi, gj = cov.ground[coo.col, 0], cov.ground[coo.col, 1]
        same = vp_zone[coo.row] == labels[gi, gj]
        seen[gi[same], gj[same]] = True
    return np.argwhere(suspects & ~seen)


def validate(
    env: Environment,
    *,
    unreachable: Unreachable = "error",
    alpha_deg: float | None = None,
    source: str = "",
) -> Environment:
    """Run every geometric check; return the environment (changed only as asked).

    Parameters
    ----------
    env : Environment
    unreachable : {"error", "obstacle"}
        What to do with free voxels that cannot be reached from the depot:
        raise `UnreachableCellError` (default, the thesis's "no closed yards"), or
        turn them into obstacles and go on.
    alpha_deg : float, optional
        Check visibility at this half apex angle; None checks it for every FOV.
    source : str
        Prefix for error messages (the map file).

    Examples
    --------
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2])
    >>> validate(env) is env
    True
    """
    prefix = f"{source}: " if source else ""
    if unreachable not in ("error", "obstacle"):
        raise InputError(f"unreachable must be 'error' or 'obstacle', got {unreachable!r}")
    try:
        check_zone_types(env)
    except ZoneTypeError as e:
        raise ZoneTypeError(prefix + str(e)) from None
    lost = unreachable_voxels(env)
    if lost.any():
        if unreachable == "error":
            k, i, j = (int(v) for v in np.argwhere(lost)[0])
            raise UnreachableCellError(
                f"{prefix}{int(lost.sum())} free voxels cannot be reached from the depot "
                f"{env.depot} in 3D, e.g. level {k} row {i} col {j} (a closed yard or "
                "room); open it, or set `unreachable: obstacle` to treat them as obstacles"
            )
        env = env.replace(occ=env.occ | lost)
        try:
            check_zone_types(env)
        except ZoneTypeError as e:
            raise ZoneTypeError(prefix + str(e)) from None
    unseen = unseen_ground_cells(env, alpha_deg)
    if unseen.size:
        i, j = (int(v) for v in unseen[0])
        if alpha_deg is None:
            # Without an alpha the check must hold for every FOV, and a narrow cone
            # sees a cell only from straight above it.
            raise UncoverableCellError(
                f"{prefix}free ground cell ({i}, {j}) lies under an obstacle at level 1, so "
                f"a narrow field of view cannot see it from any viewpoint ({len(unseen)} "
                "such cells); free the voxel above it or make the cell an obstacle"
            )
        raise UncoverableCellError(
            f"{prefix}free ground cell ({i}, {j}) cannot be seen from any viewpoint of its "
            f"zone with alpha = {alpha_deg:g} deg ({len(unseen)} such cells)"
        )
    return env
