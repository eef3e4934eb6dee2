"""Readable building descriptions -> `Environment` (how the built-in maps are made).

A description is a YAML mapping that a researcher can read and edit::

    name: A
    size: [60, 70]                    # rows, cols
    heights_m: [0, 2, 4, 6, 8, 10]
    cell_m: 2
    depot: [0, 0]
    h1_equals_h0: true                # optional: enforce the thesis property (section 5.2)
    zones:
      - {name: west, type: 1, rows: [0, 60], cols: [0, 35]}
      - {name: east, type: 2, rest: true}
    structures:
      - {kind: box, name: house, rows: [3, 7], cols: [3, 9], height_m: 5}
      - {kind: ring, name: school, rows: [10, 30], cols: [10, 30], width: 4, height_m: 9}
      - {kind: shed, name: barn, rows: [40, 46], cols: [40, 50],
         roof_from_m: 3, roof_to_m: 4.5, supports: corners, walls: [n]}

Rows and columns are 0-based and half-open, row 0 is the top row of the map
images. A zone is a rectangle (``rows`` and ``cols``), a union of rectangles
(``rects: [[[i0, i1], [j0, j1]], ...]``), a polygon (``polygon: [[r, c], ...]``,
vertices on cell corners; a cell belongs when its centre lies inside), or
``rest: true`` (every cell no other zone takes; at most one such zone).

Voxel rule. Level k stands for the horizontal plane at altitude ``h_k =
heights_m[k]``; a structure occupies voxel (k, i, j) when that plane cuts it
(bottom <= h_k < top):

* ``box``: solid from the ground up to ``height_m``; level k is occupied iff
  ``h_k < height_m``. A 3 m house fills levels 0 and 1 (0 m, 2 m) and is gone at
  4 m; a box of exactly 4 m is gone at 4 m too.
* ``ring``: a box with a courtyard; the walls are ``width`` cells thick and the
  courtyard, free at every level, is open to the sky if the ring is lower than
  the top level.
* ``shed``: a roof over free ground, occupied iff ``roof_from_m <= h_k <
  roof_to_m`` (the roof must cut at least one level). ``supports`` (a list of
  ``[i, j]`` cells inside the footprint, or ``corners``) and ``walls`` (sides among
  ``n``, ``s``, ``e``, ``w`` of the footprint) are solid from the ground up to the
  roof's top, with the box rule for ``roof_to_m``.

Structures are unioned. With ``h1_equals_h0: true`` every structure must
occupy level 1 exactly where it occupies the ground: boxes taller than
``heights_m[1]``, roofs starting above it (so level 1 is free under every roof
and the ground under a roof is seen from there). A shed's roof must lie in
type-2 zones only.

Examples
--------
>>> desc = parse_description({
...     "name": "tiny", "size": [3, 4], "heights_m": [0, 2, 4],
...     "zones": [{"name": "all", "type": 2, "rest": True}],
...     "structures": [
...         {"kind": "box", "name": "b", "rows": [0, 1], "cols": [3, 4], "height_m": 3},
...         {"kind": "shed", "name": "s", "rows": [1, 3], "cols": [0, 2],
...          "roof_from_m": 3, "roof_to_m": 5, "supports": [[2, 0]]},
...     ]})
>>> occ = description_voxels(desc)
>>> occ.astype(int)[:, 1:, :2].tolist()   # levels 0..2 under the shed
[[[0, 0], [1, 0]], [[0, 0], [1, 0]], [[1, 1], [1, 1]]]
>>> build_environment(desc).occ[:, 0, 3].tolist()   # the 3 m box is gone at 4 m
[True, True, False]
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from dicpp.errors import DicppError, MapFormatError, ZoneTypeError
from dicpp.world.environment import Division, Environment, Zone
from dicpp.world.validate import validate

__all__ = [
    "Box",
    "Ring",
    "Shed",
    "ZoneSpec",
    "Description",
    "parse_description",
    "read_description",
    "structure_voxels",
    "description_voxels",
    "zone_masks",
    "build_environment",
]

Span = tuple[int, int]
SIDES = ("n", "s", "e", "w")


@dataclass(frozen=True)
class Box:
    """Solid from the ground up to ``height_m`` over ``rows`` x ``cols``."""

    name: str
    rows: Span
    cols: Span
    height_m: float


@dataclass(frozen=True)
class Ring:
    """A box with a courtyard: walls ``width`` cells thick around a free interior."""

    name: str
    rows: Span
    cols: Span
    height_m: float
    width: int


@dataclass(frozen=True)
class Shed:
    """A roof from ``roof_from_m`` to ``roof_to_m`` over free ground, with supports and walls."""

    name: str
    rows: Span
    cols: Span
    roof_from_m: float
    roof_to_m: float
    supports: tuple[tuple[int, int], ...] = ()
    walls: tuple[str, ...] = ()


Structure = Box | Ring | Shed


@dataclass(frozen=True)
class ZoneSpec:
    """One zone of the division as written in the description.

    ``rects`` is a tuple of (rows, cols) spans, ``polygon`` a tuple of (r, c)
    corner points; ``rest`` takes the cells no other zone takes.
    """

    name: str
    type: int
    rects: tuple[tuple[Span, Span], ...] = ()
    polygon: tuple[tuple[float, float], ...] = ()
    rest: bool = False


@dataclass(frozen=True)
class Description:
    """A parsed map description (see the module docstring for the format)."""

    name: str
    size: Span
    heights_m: tuple[float, ...]
    cell_m: float
    depot: Span
    zones: tuple[ZoneSpec, ...]
    structures: tuple[Structure, ...]
    h1_equals_h0: bool = False
    source: str = ""


# -- parsing --------------------------------------------------------------------


def _fail(where: str, msg: str) -> MapFormatError:
    return MapFormatError(f"{where}: {msg}")


def _number(d: Mapping, key: str, where: str) -> float:
    if key not in d:
        raise _fail(where, f"missing field {key!r}")
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
        raise _fail(where, f"{key} must be a number, got {v!r}")
    return float(v)


def _int(v, where: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise _fail(where, f"expected an integer, got {v!r}")
    return v


def _pair(v, where: str) -> Span:
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise _fail(where, f"expected a pair [a, b], got {v!r}")
    return _int(v[0], where), _int(v[1], where)


def _span(v, where: str, limit: int) -> Span:
    a, b = _pair(v, where)
    if not 0 <= a < b <= limit:
        raise _fail(where, f"[{a}, {b}] is not a non-empty half-open range inside 0..{limit}")
    return a, b


def _name(d: Mapping, where: str) -> str:
    n = d.get("name")
    if not isinstance(n, str) or not n:
        raise _fail(where, f"missing or empty 'name', got {n!r}")
    return n


def _parse_zone(d, where: str, size: Span) -> ZoneSpec:
    if not isinstance(d, Mapping):
        raise _fail(where, f"expected a mapping, got {d!r}")
    name = _name(d, where)
    where = f"{where} ({name})"
    ztype = d.get("type")
    if ztype not in (1, 2) or isinstance(ztype, bool):
        raise _fail(where, f"type must be 1 or 2, got {ztype!r}")
    given = [k for k in ("rows", "rects", "polygon", "rest") if k in d]
    if len(given) != 1 or ("rows" in d) != ("cols" in d):
        raise _fail(where, "give exactly one of rows+cols, rects, polygon or rest: true")
    extra = sorted(set(d) - {"name", "type", "rows", "cols", "rects", "polygon", "rest"})
    if extra:
        raise _fail(where, f"unknown field {extra[0]!r}")
    if "rows" in d:
        rect = (
            _span(d["rows"], f"{where}.rows", size[0]),
            _span(d["cols"], f"{where}.cols", size[1]),
        )
        return ZoneSpec(name, ztype, rects=(rect,))
    if "rects" in d:
        rs = d["rects"]
        if not isinstance(rs, list) or not rs:
            raise _fail(f"{where}.rects", "expected a non-empty list of [[i0, i1], [j0, j1]]")
        rects = []
        for n, r in enumerate(rs):
            w = f"{where}.rects[{n}]"
            if not isinstance(r, list | tuple) or len(r) != 2:
                raise _fail(w, f"expected [[i0, i1], [j0, j1]], got {r!r}")
            rects.append((_span(r[0], w, size[0]), _span(r[1], w, size[1])))
        return ZoneSpec(name, ztype, rects=tuple(rects))
    if "polygon" in d:
        ps = d["polygon"]
        if not isinstance(ps, list) or len(ps) < 3:
            raise _fail(f"{where}.polygon", "expected a list of at least 3 [row, col] corners")
        pts = []
        for n, p in enumerate(ps):
            i, j = _pair(p, f"{where}.polygon[{n}]")
            pts.append((i, j))
        return ZoneSpec(name, ztype, polygon=tuple(pts))
    if d["rest"] is not True:
        raise _fail(f"{where}.rest", f"must be true, got {d['rest']!r}")
    return ZoneSpec(name, ztype, rest=True)


def _parse_structure(d, where: str, size: Span) -> Structure:
    if not isinstance(d, Mapping):
        raise _fail(where, f"expected a mapping, got {d!r}")
    name = _name(d, where)
    where = f"{where} ({name})"
    kind = d.get("kind")
    rows = _span(d.get("rows"), f"{where}.rows", size[0])
    cols = _span(d.get("cols"), f"{where}.cols", size[1])
    allowed = {"kind", "name", "rows", "cols"}
    if kind == "box":
        allowed |= {"height_m"}
        h = _number(d, "height_m", where)
        if h <= 0:
            raise _fail(where, f"height_m must be > 0, got {h:g}")
        s: Structure = Box(name, rows, cols, h)
    elif kind == "ring":
        allowed |= {"height_m", "width"}
        h = _number(d, "height_m", where)
        if h <= 0:
            raise _fail(where, f"height_m must be > 0, got {h:g}")
        w = _int(d.get("width"), f"{where}.width")
        if w < 1 or 2 * w >= min(rows[1] - rows[0], cols[1] - cols[0]):
            raise _fail(where, f"width {w} leaves no courtyard inside rows {rows} cols {cols}")
        s = Ring(name, rows, cols, h, w)
    elif kind == "shed":
        allowed |= {"roof_from_m", "roof_to_m", "supports", "walls"}
        lo = _number(d, "roof_from_m", where)
        hi = _number(d, "roof_to_m", where)
        if not 0 < lo < hi:
            raise _fail(where, f"need 0 < roof_from_m < roof_to_m, got {lo:g} and {hi:g}")
        sup = d.get("supports", [])
        if sup == "corners":
            (i0, i1), (j0, j1) = rows, cols
            supports = tuple(sorted({(i0, j0), (i0, j1 - 1), (i1 - 1, j0), (i1 - 1, j1 - 1)}))
        elif isinstance(sup, list):
            supports = []
            for n, p in enumerate(sup):
                i, j = _pair(p, f"{where}.supports[{n}]")
                if not (rows[0] <= i < rows[1] and cols[0] <= j < cols[1]):
                    raise _fail(f"{where}.supports[{n}]", f"({i}, {j}) is outside the roof")
                supports.append((i, j))
            supports = tuple(supports)
        else:
            raise _fail(f"{where}.supports", f"expected a list of [i, j] or 'corners', got {sup!r}")
        walls = d.get("walls", [])
        if not isinstance(walls, list) or any(w not in SIDES for w in walls):
            raise _fail(f"{where}.walls", f"expected sides among n, s, e, w, got {walls!r}")
        s = Shed(name, rows, cols, lo, hi, supports, tuple(walls))
    else:
        raise _fail(f"{where}.kind", f"must be box, ring or shed, got {kind!r}")
    extra = sorted(set(d) - allowed)
    if extra:
        raise _fail(where, f"unknown field {extra[0]!r} for a {kind}")
    return s


def parse_description(data, source: str = "") -> Description:
    """Check and parse a description mapping (the content of a description YAML).

    Parameters
    ----------
    data : mapping
    source : str
        File name used as the prefix of error messages.

    Returns
    -------
    Description

    Raises
    ------
    MapFormatError
        A field is missing or malformed; the message names it.
    """
    src = source or "description"
    if not isinstance(data, Mapping):
        raise _fail(src, "expected a mapping at the top level")
    name = _name(data, src)
    size = _pair(data.get("size"), f"{src}: size")
    if size[0] < 1 or size[1] < 1:
        raise _fail(f"{src}: size", f"must be positive, got {list(size)}")
    hs = data.get("heights_m")
    if not isinstance(hs, list) or len(hs) < 2:
        raise _fail(f"{src}: heights_m", f"expected a list of at least 2 heights, got {hs!r}")
    heights = tuple(_number({"h": h}, "h", f"{src}: heights_m") for h in hs)
    cell_m = _number(data, "cell_m", src) if "cell_m" in data else 2.0
    depot = _pair(data.get("depot", [0, 0]), f"{src}: depot")
    h1 = data.get("h1_equals_h0", False)
    if not isinstance(h1, bool):
        raise _fail(f"{src}: h1_equals_h0", f"must be true or false, got {h1!r}")
    zs = data.get("zones")
    if not isinstance(zs, list) or not zs:
        raise _fail(f"{src}: zones", "expected a non-empty list of zones")
    zones = tuple(_parse_zone(z, f"{src}: zones[{n}]", size) for n, z in enumerate(zs))
    if sum(z.rest for z in zones) > 1:
        raise _fail(f"{src}: zones", "at most one zone may be 'rest: true'")
    ss = data.get("structures", [])
    if not isinstance(ss, list):
        raise _fail(f"{src}: structures", "expected a list")
    structures = tuple(
        _parse_structure(s, f"{src}: structures[{n}]", size) for n, s in enumerate(ss)
    )
    names = [s.name for s in structures]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise _fail(f"{src}: structures", f"duplicate structure name {dup[0]!r}")
    return Description(name, size, heights, cell_m, depot, zones, structures, h1, source)


def read_description(path: str | Path) -> Description:
    """Read and parse a description YAML file.

    Raises
    ------
    MapFormatError
        The file is missing, not YAML, or malformed (the message names the file).
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise MapFormatError(f"{path}: cannot read: {e.strerror or e}") from None
    except yaml.YAMLError as e:
        first = str(e).splitlines()[0] if str(e) else "invalid YAML"
        raise MapFormatError(f"{path}: not valid YAML: {first}") from None
    return parse_description(data, str(path))


# -- geometry -------------------------------------------------------------------


def _below(heights: np.ndarray, top: float) -> np.ndarray:
    """Levels whose plane lies in [0, top)."""
    return heights < top


def structure_voxels(s: Structure, heights_m, shape: Span) -> np.ndarray:
    """(K, R, C) bool voxels of one structure under the plane-cut rule.

    Examples
    --------
    >>> b = Box("b", (0, 1), (0, 2), 5.0)
    >>> structure_voxels(b, [0, 2, 4, 6], (1, 3)).astype(int).tolist()
    [[[1, 1, 0]], [[1, 1, 0]], [[1, 1, 0]], [[0, 0, 0]]]
    """
    h = np.asarray(heights_m, dtype=np.float64)
    occ = np.zeros((len(h),) + tuple(shape), dtype=bool)
    (i0, i1), (j0, j1) = s.rows, s.cols
    if isinstance(s, Box | Ring):
        occ[_below(h, s.height_m), i0:i1, j0:j1] = True
        if isinstance(s, Ring):
            w = s.width
            occ[:, i0 + w : i1 - w, j0 + w : j1 - w] = False
        return occ
    roof = (s.roof_from_m <= h) & (h < s.roof_to_m)
    occ[roof, i0:i1, j0:j1] = True
    solid = np.zeros(tuple(shape), dtype=bool)
    for i, j in s.supports:
        solid[i, j] = True
    for side in s.walls:
        if side == "n":
            solid[i0, j0:j1] = True
        elif side == "s":
            solid[i1 - 1, j0:j1] = True
        elif side == "w":
            solid[i0:i1, j0] = True
        else:
            solid[i0:i1, j1 - 1] = True
    occ[_below(h, s.roof_to_m)] |= solid
    return occ


def description_voxels(desc: Description) -> np.ndarray:
    """(K, R, C) bool union of all structures' voxels, with the description's checks.

    Raises
    ------
    MapFormatError
        A roof cuts no level, or (with ``h1_equals_h0``) a structure occupies
        level 1 differently from the ground.
    """
    src = desc.source or desc.name
    occ = np.zeros((len(desc.heights_m),) + desc.size, dtype=bool)
    h1 = desc.heights_m[1]
    hs = np.asarray(desc.heights_m, dtype=np.float64)
    for n, s in enumerate(desc.structures):
        what = f"{src}: structures[{n}]: {type(s).__name__.lower()} {s.name!r}"
        v = structure_voxels(s, desc.heights_m, desc.size)
        if isinstance(s, Shed) and not ((s.roof_from_m <= hs) & (hs < s.roof_to_m)).any():
            raise MapFormatError(
                f"{what}: roof from {s.roof_from_m:g} m to {s.roof_to_m:g} m cuts no "
                f"level plane of heights_m {[float(h) for h in hs]}"
            )
        if desc.h1_equals_h0 and (v[0] != v[1]).any():
            if isinstance(s, Shed) and s.roof_from_m <= h1:
                why = f"its roof starts at {s.roof_from_m:g} m, not above level 1 ({h1:g} m)"
            else:
                top = s.roof_to_m if isinstance(s, Shed) else s.height_m
                why = f"it ends at {top:g} m, not above level 1 ({h1:g} m)"
            raise MapFormatError(f"{what}: h1_equals_h0 is set but {why}")
        occ |= v
    return occ


def _polygon_mask(poly, shape: Span) -> np.ndarray:
    # Even-odd crossing test on cell centres in doubled integer coordinates, so
    # that centres lying exactly on an edge are decided exactly, not by rounding.
    r = 2 * np.arange(shape[0])[:, None] + 1
    c = 2 * np.arange(shape[1])[None, :] + 1
    inside = np.zeros(shape, dtype=bool)
    pts = [(2 * int(a), 2 * int(b)) for a, b in poly]
    for (r1, c1), (r2, c2) in zip(pts, pts[1:] + pts[:1], strict=True):
        if r1 == r2:
            continue
        crosses = (r1 > r) != (r2 > r)
        d = r2 - r1
        lhs = (c - c1) * d
        rhs = (r - r1) * (c2 - c1)
        left = lhs < rhs if d > 0 else lhs > rhs
        inside ^= crosses & left
    return inside


def zone_masks(desc: Description) -> list[np.ndarray]:
    """The (R, C) bool footprint of every zone, in the description's order."""
    masks: list[np.ndarray | None] = []
    for z in desc.zones:
        if z.rest:
            masks.append(None)
            continue
        m = np.zeros(desc.size, dtype=bool)
        for (i0, i1), (j0, j1) in z.rects:
            m[i0:i1, j0:j1] = True
        if z.polygon:
            m = _polygon_mask(z.polygon, desc.size)
        masks.append(m)
    taken = np.zeros(desc.size, dtype=bool)
    for m in masks:
        if m is not None:
            taken |= m
    return [~taken if m is None else m for m in masks]


def build_environment(desc: Description, *, check: bool = True) -> Environment:
    """Turn a description into an `Environment` (validated unless ``check=False``).

    Raises
    ------
    MapFormatError, ZoneTypeError, DicppError
        Malformed description, a shed roof in a type-1 zone, or any failure of
        `dicpp.world.validate`.
    """
    src = desc.source or desc.name
    occ = description_voxels(desc)
    try:
        zones = [
            Zone(z.name, z.type, m) for z, m in zip(desc.zones, zone_masks(desc), strict=True)
        ]
    except DicppError as e:
        raise type(e)(f"{src}: {e}") from None
    for n, s in enumerate(desc.structures):
        if not isinstance(s, Shed):
            continue
        for z in zones:
            sub = z.mask[s.rows[0] : s.rows[1], s.cols[0] : s.cols[1]]
            if z.type == 1 and sub.any():
                i, j = (int(v) for v in np.argwhere(sub)[0])
                raise ZoneTypeError(
                    f"{src}: structures[{n}]: shed {s.name!r} reaches into type-1 zone "
                    f"{z.name!r} at cell "
                    f"({i + s.rows[0]}, {j + s.cols[0]}); sheds belong in type-2 zones"
                )
    try:
        env = Environment(
            occ,
            list(desc.heights_m),
            cell_m=desc.cell_m,
            depot=desc.depot,
            name=desc.name,
            division=Division(tuple(zones)),
        )
    except DicppError as e:
        raise type(e)(f"{src}: {e}") from None
    return validate(env, source=src) if check else env
