"""Generated map families for studies at scale: a city of roofed blocks, tiled thesis maps.

Two families, both pure functions of their arguments (the same arguments give the same
voxels, byte for byte):

* `city` - a street grid of square blocks drawn by a seeded `numpy.random.Generator`.
  Every block is one of three kinds, as the thesis's maps mix them (section 5.2):

  - *open field*: bare ground with a few trees (one-cell columns), type-1 ground;
  - *buildings*: one to four solid boxes, each up to some level between 1 and
    ``levels - 2`` (the top level stays free everywhere, so the whole map is reachable
    over the roofs);
  - *sheds*: roofs over free ground (the thesis's type-2 zones): the roof occupies
    level 2, or levels 2 and 3, on posts at its corners and at most one solid wall, so
    the ground and level 1 under it are free and open at the sides.

  A box fills the levels it cuts from the ground up and a roof the levels between its
  underside and its top, the voxel rule of `dicpp.world.buildings`; every structure
  occupies level 1 where it occupies the ground (the thesis's ``h1_equals_h0``), and no
  roof comes down to level 1, so every free ground cell is seen from the free voxel
  straight above it at level 1 (`dicpp.world.validate.roofed_ground_cells` is empty).
  Streets ``street`` cells wide run round every block and along the map's edges, so no
  yard is closed and the depot, the corner (0, 0), is a street cell. The map is divided
  into a west and an east half at a street, each typed by its geometry (2 where a roof
  stands over free ground).
* `scaled_map` - an n x n map tiled from the two zones of the thesis's map A (its west,
  type-1 zone over the west half, its east, type-2 zone over the east half), so the
  density of buildings, roofs and covering points stays A's while the area grows.

The levels are the thesis maps' (``heights_m`` 0, 2, 4, ... m, 2 m apart, cells of 2 m).

The evidence family of issue 25 (``F00`` .. ``F29``, two zones of thesis-sized maps
drawn from building descriptions) is `dicpp.world.family`.

Examples
--------
>>> env = city(40, 50, seed=3)
>>> env.shape, env.n_levels, env.heights_m.tolist()
((40, 50), 6, [0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
>>> bool(env.occ[:, 0, 0].any())        # the depot's street corner is free
False
"""

from __future__ import annotations

import numpy as np

from dicpp.errors import InputError
from dicpp.world.environment import Division, Environment, Zone, overhang_columns

__all__ = ["city", "scaled_map", "CITY_KINDS"]

#: Block kinds of `city`, in the order of its ``shares``.
CITY_KINDS = ("open", "buildings", "sheds")


def _heights(levels: int) -> np.ndarray:
    if levels < 4:
        # a shed's roof needs level 2 free of the ground's level 1 and a free level above
        raise InputError(f"levels: a city needs at least 4 levels, got {levels}")
    return 2.0 * np.arange(levels)


def _box(occ: np.ndarray, top: int, i0: int, i1: int, j0: int, j1: int) -> None:
    """A solid box from the ground up to level ``top`` (inclusive)."""
    occ[: top + 1, i0:i1, j0:j1] = True


def _open_block(occ, rng, i0, i1, j0, j1, levels) -> None:
    # a few trees: one-cell columns of 1 to levels - 2 levels, never two side by side
    # (so none walls in a ground cell)
    area = (i1 - i0) * (j1 - j0)
    for _ in range(int(rng.integers(0, max(1, area // 40) + 1))):
        i = int(rng.integers(i0, i1))
        j = int(rng.integers(j0, j1))
        if occ[0, max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2].any():
            continue
        _box(occ, int(rng.integers(1, levels - 1)), i, i + 1, j, j + 1)


def _split(rng, lo: int, hi: int) -> list[tuple[int, int]]:
    """[lo, hi) as one span, or two with a gap of one or two free cells between them."""
    if hi - lo < 7 or rng.random() < 0.4:
        return [(lo, hi)]
    cut = int(rng.integers(lo + 3, hi - 3))
    gap = int(rng.integers(1, 3))
    return [(lo, cut), (min(cut + gap, hi - 1), hi)]


def _building_block(occ, rng, i0, i1, j0, j1, levels) -> None:
    for a0, a1 in _split(rng, i0, i1):
        for b0, b1 in _split(rng, j0, j1):
            _box(occ, int(rng.integers(1, levels - 1)), a0, a1, b0, b1)


def _shed_block(occ, rng, i0, i1, j0, j1, levels) -> None:
    for a0, a1 in _split(rng, i0, i1):
        for b0, b1 in _split(rng, j0, j1):
            if rng.random() < 0.25:
                # a solid building beside the sheds, as on the thesis's east zone
                _box(occ, int(rng.integers(1, levels - 1)), a0, a1, b0, b1)
                continue
            top = 2 if levels < 5 or rng.random() < 0.6 else 3
            occ[2 : top + 1, a0:a1, b0:b1] = True
            posts = np.zeros((a1 - a0, b1 - b0), bool)  # in the shed's own frame
            posts[[0, 0, -1, -1], [0, -1, 0, -1]] = True
            side = int(rng.integers(0, 6))  # one wall on a side (0..3) or none
            if side == 0:
                posts[0, :] = True
            elif side == 1:
                posts[-1, :] = True
            elif side == 2:
                posts[:, 0] = True
            elif side == 3:
                posts[:, -1] = True
            occ[: top + 1, a0:a1, b0:b1] |= posts


def city(rows: int, cols: int, *, levels: int = 6, seed: int = 0, block: int = 12,
         street: int = 4, shares: tuple[float, float, float] = (0.2, 0.5, 0.3),
         name: str | None = None) -> Environment:
    """A generated city: a street grid of open, built and roofed blocks (module docstring).

    Parameters
    ----------
    rows, cols : int
        Size of the map in cells (2 m each).
    levels : int
        Number of levels, 2 m apart from the ground (the thesis's 6: 0 to 10 m).
    seed : int
        Seed of the `numpy.random.Generator` that draws the blocks.
    block, street : int
        Side of a block and width of a street, in cells. Blocks cut by the map's far
        edges are kept when at least 3 cells wide.
    shares : (float, float, float)
        Probabilities of an open, a built and a roofed block (`CITY_KINDS`); they are
        normalised. The thesis's type-2 share is ``shares[2]``.
    name : str, optional
        The map's name (default ``city{rows}x{cols}s{seed}``).

    Returns
    -------
    Environment
        Depot (0, 0), divided into a ``west`` and an ``east`` zone at a street.

    Raises
    ------
    InputError
        On sizes or shares that cannot make a map.

    Examples
    --------
    >>> env = city(64, 64, seed=1, shares=(0, 0, 1))   # sheds only
    >>> bool(overhang_columns(env.occ).any())
    True
    >>> bool(np.array_equal(city(64, 64, seed=1).occ, city(64, 64, seed=1).occ))
    True
    """
    if min(rows, cols) < street + 3 or block < 3 or street < 1:
        raise InputError(f"city: a {rows}x{cols} map with blocks of {block} and streets of "
                         f"{street} cells has no room for a block")
    p = np.asarray(shares, np.float64)
    if p.shape != (3,) or not np.isfinite(p).all() or (p < 0).any() or p.sum() <= 0:
        raise InputError(f"city: shares must be three non-negative numbers, got {shares!r}")
    heights = _heights(levels)
    rng = np.random.default_rng(seed)
    occ = np.zeros((levels, rows, cols), bool)
    period = block + street
    fill = (_open_block, _building_block, _shed_block)

    def spans(n: int) -> list[tuple[int, int]]:
        # blocks between streets, the last one cut where the map ends (a street stays at
        # the far edge too, so a block there is reachable from all four sides)
        out = []
        for lo in range(street, n, period):
            hi = min(lo + block, n - 1)
            if hi - lo >= 3:
                out.append((lo, hi))
        return out

    for i0, i1 in spans(rows):
        for j0, j1 in spans(cols):
            kind = int(rng.choice(3, p=p / p.sum()))
            fill[kind](occ, rng, i0, i1, j0, j1, levels)
    # the division: at the street nearest the middle column
    mid = street // 2 + period * max(1, round((cols / 2 - street) / period))
    mid = min(max(mid, 1), cols - 1)
    west = np.zeros((rows, cols), bool)
    west[:, :mid] = True
    over = overhang_columns(occ)
    div = Division(tuple(Zone(zn, 2 if over[m].any() else 1, m)
                         for zn, m in (("west", west), ("east", ~west))))
    return Environment(occ, heights, cell_m=2.0, depot=(0, 0),
                       name=name or f"city{rows}x{cols}s{seed}", division=div)


def scaled_map(n: int) -> Environment:
    """An n x n map from A's two zones, tiled side by side (module docstring).

    Examples
    --------
    >>> env = scaled_map(80)
    >>> env.name, env.shape, [z.type for z in env.division]
    ('A80', (80, 80), [1, 2])
    """
    from dicpp.world.builtin import load_builtin

    a = load_builtin("A")
    west = next(z for z in a.division if z.type == 1).mask
    cols_w = np.flatnonzero(west.any(axis=0))
    tile_w = a.occ[:, :, cols_w[0] : cols_w[-1] + 1]
    tile_e = a.occ[:, :, cols_w[-1] + 1 :]
    half = n // 2
    occ = np.zeros((a.occ.shape[0], n, n), bool)
    rows = np.arange(n) % a.occ.shape[1]
    occ[:, :, :half] = tile_w[:, rows][:, :, np.arange(half) % tile_w.shape[2]]
    occ[:, :, half:] = tile_e[:, rows][:, :, np.arange(n - half) % tile_e.shape[2]]
    mask_w = np.zeros((n, n), bool)
    mask_w[:, :half] = True
    div = Division((Zone("west", 1, mask_w), Zone("east", 2, ~mask_w)))
    return Environment(occ, a.heights_m, cell_m=a.cell_m, depot=a.depot, name=f"A{n}",
                       division=div)

