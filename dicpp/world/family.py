"""The evidence family: 30 seeded two-zone maps, ``F00`` .. ``F29``, for the thesis's question.

Does dividing the map into zones pay against planning the whole map at once? The thesis
answers on three maps (A, B, C, `dicpp.world.builtin`); the family asks it again on 30
generated ones that vary what the answer may depend on (issue 25, docs/evidence.md):

* the share of the area in the type-2 (sheds) zone: 0.25, 0.5, 0.75 (`TYPE2_SHARES`);
* the roof kind of the type-2 zone (`ROOF_KINDS`): ``flat`` sheds (a roof at 4 m on
  corner posts, at most one wall, as A's barns), ``canopy`` (a building with a roof at
  6 m reaching out over free ground, as B's entrance canopy) and ``stacked`` (a roof at
  4 m with a second one at 8 m over its middle);
* the zone shape (`ZONE_SHAPES`): a ``straight`` split at a column or row (A, B), an
  ``L`` (one zone a corner rectangle, the other the L round it) or a ``diagonal`` (a
  slanted line from the top edge to the bottom, as C);
* the depot (`DEPOTS`: the four corners and two edge midpoints);
* the size: 60 x 70 (member 0, the thesis's A) to 150 x 150 (member 29), skewed small
  (`LARGE_SIZES`), so the campaign over the family fits in about half an hour.

A member is a pure function of its index (`family_member`; `family_params` its
parameters as a `FamilyParams`): the categorical parameters run through all 27
combinations over members 0..26, and the rest is drawn from
``numpy.random.default_rng((FAMILY_SEED, i))``. The map is a building description
(`family_description`) built by `dicpp.world.buildings.build_environment`, the voxel
rule and the checks of the built-in maps (sheds only in type-2 zones, ``h1_equals_h0``,
zone types, reachability, visibility at every field of view).

Jobs select a member by name like a built-in map (``python run.py env=F07``): `NAMED_MAPS`
are the names a job can give without a folder, and `load_named` loads any of them.
`family_markdown` is the parameters table of docs/generated/family.md
(``python -m dicpp.world family --out docs/generated/family.md``).

Examples
--------
>>> env = family_member(0)
>>> env.name, env.shape, [(z.name, z.type) for z in env.zones()]
('F00', (60, 70), [('north', 1), ('south', 2)])
>>> family_params(0).roof_kind, family_params(1).roof_kind, family_params(3).zone_shape
('flat', 'canopy', 'L')
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from dicpp.errors import InputError, MapFormatError
from dicpp.world.buildings import build_environment, zone_masks
from dicpp.world.builtin import BUILTIN_NAMES, load_builtin
from dicpp.world.description import Box, Description, Shed, ZoneSpec
from dicpp.world.environment import Environment, overhang_columns

__all__ = [
    "DEPOTS", "FAMILY_SEED", "FAMILY_SIZE", "FamilyParams", "LARGE_SIZES", "NAMED_MAPS",
    "ROOF_KINDS", "TYPE2_SHARES", "ZONE_SHAPES", "family_description", "family_index",
    "family_markdown", "family_member", "family_names", "family_params", "family_table",
    "load_named",
]  # fmt: skip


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
#: member alone costs as much as about a dozen small ones (docs/evidence.md).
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


#: Every map a job names without a folder: the shipped A, B, C and the family.
NAMED_MAPS: tuple[str, ...] = BUILTIN_NAMES + family_names()


def load_named(name: str) -> Environment:
    """The map of one of `NAMED_MAPS`: a shipped one (`load_builtin`) or a family member.

    Raises
    ------
    MapFormatError
        ``name`` is none of `NAMED_MAPS` (the message lists them), or a shipped folder
        is damaged.

    Examples
    --------
    >>> load_named("F00").shape, load_named("A").shape
    ((60, 70), (60, 70))
    """
    i = family_index(name)
    if i is not None:
        return family_member(i)
    if name not in BUILTIN_NAMES:
        raise MapFormatError(f"unknown built-in map {name!r}; the built-in maps are "
                             f"{', '.join(BUILTIN_NAMES)} and the family F00..{NAMED_MAPS[-1]}")
    return load_builtin(name)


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


@cache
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
    # cached as load_builtin is: an Environment is immutable, so sharing it is safe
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
