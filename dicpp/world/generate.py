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

Examples
--------
>>> env = city(40, 50, seed=3)
>>> env.shape, env.n_levels, env.heights_m.tolist()
((40, 50), 6, [0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
>>> bool(env.occ[:, 0, 0].any())        # the depot's street corner is free
False
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dicpp.errors import InputError
from dicpp.world.description import Box, Description, Shed, ZoneSpec
from dicpp.world.environment import Division, Environment, Zone, overhang_columns

__all__ = [
    "CITY_KINDS", "DEPOTS", "FAMILY_SIZE", "FamilyParams", "ROOF_KINDS", "TYPE2_SHARES",
    "ZONE_SHAPES", "city", "family_description", "family_index", "family_member",
    "family_markdown", "family_names", "family_params", "family_table", "scaled_map",
]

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


# -- the evidence family (issue 25) ------------------------------------------------------

#: Number of members of the evidence family (`family_member`), named ``F00`` .. ``F29``.
FAMILY_SIZE = 30
#: The family's seed: member i draws from ``numpy.random.default_rng((FAMILY_SEED, i))``.
FAMILY_SEED = 25
#: Roof kinds of the type-2 zone (`family_member`), zone shapes, type-2 shares.
ROOF_KINDS = ("flat", "canopy", "stacked")
ZONE_SHAPES = ("straight", "L", "diagonal")
TYPE2_SHARES = (0.25, 0.5, 0.75)
#: Depot positions: the four corners and two edge midpoints.
DEPOTS = ("nw", "ne", "sw", "se", "n", "w")
#: The sizes (rows, cols) of the few large members; every other member is drawn from
#: 60..75 rows x 70..85 cols (the thesis maps' sizes), and member 0 is the smallest,
#: 60 x 70 (the thesis's A). Kept few: the faithful plan's time grows with the covering
#: points to the power 1.7 (`dicpp.planning.regime.forecast_faithful`), so the 150 x 150
#: member alone costs as much as about 15 small ones (docs/evidence.md).
LARGE_SIZES = {14: (100, 100), 29: (150, 150)}
#: Free cells along the map's edges and between lots (streets): no yard is closed.
_MARGIN, _GAPS = 2, (2, 3)
_LEVELS_M = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0)


@dataclass(frozen=True)
class FamilyParams:
    """The parameters of one member of the evidence family (`family_member`).

    Attributes
    ----------
    index : int
    name : str
        ``F{index:02d}``: the name jobs select it by (``env=F07``) and the rows' ``env``.
    rows, cols : int
        Size in cells of 2 m.
    type2_share : float
        Share of the map's area in the type-2 (sheds) zone, as designed; `family_table`
        reports the share of the grid's cells as well.
    roof_kind : str
        One of `ROOF_KINDS`: ``flat`` (a roof at 4 m on corner posts, at most one wall),
        ``canopy`` (a building with a roof at 6 m reaching out over free ground) or
        ``stacked`` (a roof at 4 m with a second one at 8 m over part of it).
    zone_shape : str
        One of `ZONE_SHAPES`: ``straight`` (split at a column or row), ``L`` (one zone a
        corner rectangle, the other the L round it) or ``diagonal`` (split by a slanted
        line from the top edge to the bottom edge).
    depot : str
        One of `DEPOTS` (``nw`` the cell (0, 0), ``n`` the middle of the top edge, ...).
    depot_cell : (int, int)
    seed : tuple of int
        The seed of the generator that places the structures.
    """

    index: int
    name: str
    rows: int
    cols: int
    type2_share: float
    roof_kind: str
    zone_shape: str
    depot: str
    depot_cell: tuple[int, int]
    seed: tuple[int, int]


def family_names() -> tuple[str, ...]:
    """``('F00', ..., 'F29')``: the names of the family's members.

    >>> family_names()[:2], len(family_names())
    (('F00', 'F01'), 30)
    """
    return tuple(f"F{i:02d}" for i in range(FAMILY_SIZE))


def family_index(name: str) -> int | None:
    """The index of family member ``name`` (``'F07'`` -> 7), None if it names none.

    >>> family_index("F07"), family_index("F7"), family_index("A")
    (7, None, None)
    """
    names = family_names()
    return names.index(name) if name in names else None


def _depot_cell(depot: str, rows: int, cols: int) -> tuple[int, int]:
    return {"nw": (0, 0), "ne": (0, cols - 1), "sw": (rows - 1, 0), "se": (rows - 1, cols - 1),
            "n": (0, cols // 2), "w": (rows // 2, 0)}[depot]  # fmt: skip


def family_params(i: int) -> FamilyParams:
    """The parameters of member ``i`` (`FamilyParams`), a pure function of ``i``.

    The three categorical parameters run through every combination over members 0..26
    (roof kind fastest, then zone shape, then type-2 share); members 27..29 repeat the
    first three combinations. Size and depot are drawn from the member's seed.

    Raises
    ------
    InputError
        ``i`` outside 0 .. `FAMILY_SIZE` - 1.

    Examples
    --------
    >>> p = family_params(0)
    >>> p.name, (p.rows, p.cols), p.roof_kind, p.zone_shape, p.type2_share
    ('F00', (60, 70), 'flat', 'straight', 0.25)
    >>> family_params(29).rows, family_params(29).cols
    (150, 150)
    """
    if isinstance(i, bool) or not isinstance(i, int | np.integer) or not 0 <= i < FAMILY_SIZE:
        raise InputError(f"family member: index must be an integer in 0..{FAMILY_SIZE - 1}, "
                         f"got {i!r}")  # fmt: skip
    i = int(i)
    seed = (FAMILY_SEED, i)
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(60, 76)), int(rng.integers(70, 86))
    if i == 0:
        rows, cols = 60, 70
    rows, cols = LARGE_SIZES.get(i, (rows, cols))
    depot = DEPOTS[int(rng.integers(len(DEPOTS)))]
    k = i % 27
    return FamilyParams(
        index=i, name=f"F{i:02d}", rows=rows, cols=cols,
        type2_share=TYPE2_SHARES[(k // 9) % 3], roof_kind=ROOF_KINDS[k % 3],
        zone_shape=ZONE_SHAPES[(k // 3) % 3], depot=depot,
        depot_cell=_depot_cell(depot, rows, cols), seed=seed,
    )  # fmt: skip


def _zone_specs(p: FamilyParams, rng: np.random.Generator) -> tuple[ZoneSpec, ZoneSpec]:
    """The type-1 and type-2 zones of member ``p`` (rectangles or a polygon, on cell corners)."""
    R, C, s = p.rows, p.cols, p.type2_share
    if p.zone_shape == "straight":
        if rng.random() < 0.5:  # west / east
            cut = round(C * (1 - s)) if rng.random() < 0.5 else round(C * s)
            first_is_2 = cut == round(C * s)
            a = ZoneSpec("west", 2 if first_is_2 else 1, rects=(((0, R), (0, cut)),))
            b = ZoneSpec("east", 1 if first_is_2 else 2, rest=True)
        else:  # north / south
            cut = round(R * (1 - s)) if rng.random() < 0.5 else round(R * s)
            first_is_2 = cut == round(R * s)
            a = ZoneSpec("north", 2 if first_is_2 else 1, rects=(((0, cut), (0, C)),))
            b = ZoneSpec("south", 1 if first_is_2 else 2, rest=True)
    elif p.zone_shape == "L":
        # one zone a corner rectangle with the other's proportions of the map's sides
        rect_type = int(rng.integers(1, 3))
        f = np.sqrt(s if rect_type == 2 else 1 - s)
        h, w = max(round(R * f), 1), max(round(C * f), 1)
        top, left = bool(rng.random() < 0.5), bool(rng.random() < 0.5)
        r = (0, h) if top else (R - h, R)
        c = (0, w) if left else (C - w, C)
        a = ZoneSpec("corner", rect_type, rects=((r, c),))
        b = ZoneSpec("ell", 3 - rect_type, rest=True)
    else:  # a slanted line from (0, top) to (R, bottom): the west part is the polygon
        west_type = int(rng.integers(1, 3))
        mid = C * (s if west_type == 2 else 1 - s)
        d = 0.8 * min(mid, C - mid)
        top, bottom = (mid - d, mid + d) if rng.random() < 0.5 else (mid + d, mid - d)
        poly = ((0, 0), (0, round(top)), (R, round(bottom)), (R, 0))
        a = ZoneSpec("west", west_type, polygon=poly)
        b = ZoneSpec("east", 3 - west_type, rest=True)
    return (a, b) if a.type == 1 else (b, a)


def _spans(n: int, rng: np.random.Generator) -> list[tuple[int, int]]:
    """Lots of 6..12 cells along one axis, streets of 2 or 3 cells between, edges free."""
    out, lo = [], _MARGIN
    while True:
        hi = lo + int(rng.integers(6, 13))
        if hi > n - _MARGIN:
            if n - _MARGIN - lo >= 4:
                out.append((lo, n - _MARGIN))
            return out
        out.append((lo, hi))
        lo = hi + int(rng.integers(_GAPS[0], _GAPS[1] + 1))


def _corners(r: tuple[int, int], c: tuple[int, int]) -> tuple[tuple[int, int], ...]:
    return tuple(sorted({(r[0], c[0]), (r[0], c[1] - 1), (r[1] - 1, c[0]),
                         (r[1] - 1, c[1] - 1)}))  # fmt: skip


def _roofs(kind: str, r: tuple[int, int], c: tuple[int, int], n: int,
           rng: np.random.Generator) -> list:  # fmt: skip
    """The structures of one roofed lot of ``kind`` (`FamilyParams.roof_kind`)."""
    if kind == "flat":  # level 2 (4 m), one wall or none, as A's barns and carports
        walls = () if rng.random() < 0.5 else (str(rng.choice(["n", "s", "e", "w"])),)
        return [Shed(f"shed{n}", r, c, 3.0, 4.5, _corners(r, c), walls)]
    if kind == "canopy":  # a building with a canopy at 6 m reaching out over free ground
        if r[1] - r[0] >= c[1] - c[0]:
            m = (r[0] + r[1]) // 2
            house, roof = Box(f"house{n}", (r[0], m), c, 7.0), (m, r[1])
            return [house, Shed(f"canopy{n}", roof, c, 5.0, 7.0, _corners(roof, c))]
        m = (c[0] + c[1]) // 2
        house, roof = Box(f"house{n}", r, (c[0], m), 7.0), (m, c[1])
        return [house, Shed(f"canopy{n}", r, roof, 5.0, 7.0, _corners(r, roof))]
    # stacked: a roof at 4 m over the lot, a second at 8 m over its middle
    inner_r = (r[0] + 1, r[1] - 1) if r[1] - r[0] >= 5 else r
    inner_c = (c[0] + 1, c[1] - 1) if c[1] - c[0] >= 5 else c
    return [Shed(f"lower{n}", r, c, 3.0, 4.5, _corners(r, c)),
            Shed(f"upper{n}", inner_r, inner_c, 7.0, 9.0, _corners(inner_r, inner_c))]


def family_description(i: int) -> Description:
    """The building description (`dicpp.world.buildings`) of family member ``i``.

    Lots of 6..12 cells separated by streets of 2..3 cells, with 2 free cells along
    the map's edges. A lot wholly in the type-2 zone is roofed (the member's roof kind)
    with probability 0.7, else a building; a lot wholly in the type-1 zone is a building
    (one box, 3 to 9 m), a few trees or open ground; a lot across the zone boundary is a
    building or open ground. The first type-2 lot is always roofed, so the zone's type
    holds. Box heights and roofs keep ``h1_equals_h0`` and leave the top level (10 m)
    free, so every free voxel is reachable and every free ground cell is seen from the
    level-1 voxel above it.

    >>> d = family_description(3)
    >>> d.name, d.size, [z.type for z in d.zones]
    ('F03', (65, 78), [1, 2])
    """
    from dicpp.world.buildings import zone_masks

    p = family_params(i)
    rng = np.random.default_rng((*p.seed, 1))
    zones = _zone_specs(p, rng)
    base = Description(p.name, (p.rows, p.cols), _LEVELS_M, 2.0, p.depot_cell, zones, (),
                       h1_equals_h0=True, source=f"family member {p.name}")  # fmt: skip
    m1, m2 = zone_masks(base)
    structures: list = []
    roofed = False
    for r in _spans(p.rows, rng):
        for c in _spans(p.cols, rng):
            n = len(structures)
            lot1, lot2 = m1[r[0]:r[1], c[0]:c[1]], m2[r[0]:r[1], c[0]:c[1]]
            u = rng.random()
            height = float(rng.choice([3.0, 5.0, 7.0, 9.0]))
            if lot2.all() and (u < 0.7 or not roofed):
                structures += _roofs(p.roof_kind, r, c, n, rng)
                roofed = True
            elif lot2.all() or (lot1.all() and u < 0.5) or (not lot1.all() and u < 0.5):
                structures.append(Box(f"building{n}", r, c, height))
            elif lot1.all() and u < 0.7:  # trees: one-cell columns two cells apart
                for t, (a, b) in enumerate(zip(range(r[0], r[1], 3), range(c[0], c[1], 3),
                                               strict=False)):  # fmt: skip
                    structures.append(Box(f"tree{n}.{t}", (a, a + 1), (b, b + 1), height))
    if not roofed:
        raise InputError(f"family member {p.name}: no lot lies wholly in the type-2 zone")
    return Description(p.name, (p.rows, p.cols), _LEVELS_M, 2.0, p.depot_cell, zones,
                       tuple(structures), h1_equals_h0=True,
                       source=f"family member {p.name}")  # fmt: skip


def family_member(i: int) -> Environment:
    """Member ``i`` of the evidence family: a validated two-zone map, a pure function of ``i``.

    Built from `family_description` by `dicpp.world.buildings.build_environment` (the
    voxel rule and the checks of the built-in maps: sheds only in the type-2 zone, zone
    types, reachability, visibility at every field of view).

    Examples
    --------
    >>> env = family_member(0)
    >>> env.name, env.shape, [z.type for z in env.zones()]
    ('F00', (60, 70), [1, 2])
    """
    from dicpp.world.buildings import build_environment

    return build_environment(family_description(i))


def family_table() -> list[dict]:
    """One record per member: its parameters and what its grid holds (for the docs).

    Columns: name, size, type-2 share (designed, and of the grid's cells), roof kind,
    zone shape, depot, the number of structures, of roofed (overhang) columns and of
    free ground cells.
    """
    out = []
    for i in range(FAMILY_SIZE):
        p = family_params(i)
        env = family_member(i)
        z2 = next(z for z in env.zones() if z.type == 2)
        out.append({
            "name": p.name, "rows": p.rows, "cols": p.cols,
            "type2_share": p.type2_share,
            "type2_cells": round(float(z2.mask.mean()), 3),
            "roof_kind": p.roof_kind, "zone_shape": p.zone_shape,
            "depot": f"{p.depot} {p.depot_cell}",
            "structures": len(family_description(i).structures),
            "roofed_columns": int(overhang_columns(env.occ).sum()),
            "free_ground": int(env.free_ground.sum()),
        })  # fmt: skip
    return out


def family_markdown() -> str:
    """`family_table` as a Markdown page section (docs/generated/family.md is this text).

    >>> family_markdown().splitlines()[0].split(" | ")[:4]
    ['| member', 'size', 'type-2 share', 'of the cells']
    """
    head = ("member", "size", "type-2 share", "of the cells", "roof kind", "zone shape",
            "depot", "structures", "roofed columns", "free ground cells")  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in family_table():
        cells = (r["name"], f"{r['rows']} x {r['cols']}", f"{r['type2_share']:g}",
                 f"{r['type2_cells']:.3f}", r["roof_kind"], r["zone_shape"], r["depot"],
                 str(r["structures"]), str(r["roofed_columns"]), str(r["free_ground"]))  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
