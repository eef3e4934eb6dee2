"""Building descriptions as data: the parsed form and the parser of a description YAML.

The format (boxes, courtyard rings, sheds, zones) and its voxel rule are documented in
`dicpp.world.buildings`, which turns a `Description` into an `Environment`. Here a
description mapping is checked field by field; every error is a `MapFormatError`
whose message starts with the file and names the field at fault.

Examples
--------
>>> desc = parse_description({
...     "name": "tiny", "size": [3, 4], "heights_m": [0, 2, 4],
...     "zones": [{"name": "all", "type": 2, "rest": True}],
...     "structures": [{"kind": "box", "name": "b", "rows": [0, 1], "cols": [3, 4],
...                     "height_m": 3}]})
>>> desc.size, desc.structures
((3, 4), (Box(name='b', rows=(0, 1), cols=(3, 4), height_m=3.0),))
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from dicpp.errors import MapFormatError

__all__ = [
    "SIDES",
    "Box",
    "Description",
    "Ring",
    "Shed",
    "Span",
    "Structure",
    "ZoneSpec",
    "parse_description",
    "read_description",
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


_ZONE_KEYS = {"name", "type", "rows", "cols", "rects", "polygon", "rest"}


def _parse_zone(d, where: str, size: Span) -> ZoneSpec:
    """One entry of ``zones``: a rectangle, rectangles, a polygon or the rest."""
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
    extra = sorted(set(d) - _ZONE_KEYS)
    if extra:
        raise _fail(where, f"unknown field {extra[0]!r}")
    if "rows" in d:
        rect = (
            _span(d["rows"], f"{where}.rows", size[0]),
            _span(d["cols"], f"{where}.cols", size[1]),
        )
        return ZoneSpec(name, ztype, rects=(rect,))
    if "rects" in d:
        return ZoneSpec(name, ztype, rects=_zone_rects(d["rects"], where, size))
    if "polygon" in d:
        return ZoneSpec(name, ztype, polygon=_zone_polygon(d["polygon"], where))
    if d["rest"] is not True:
        raise _fail(f"{where}.rest", f"must be true, got {d['rest']!r}")
    return ZoneSpec(name, ztype, rest=True)


def _zone_rects(rs, where: str, size: Span) -> tuple[tuple[Span, Span], ...]:
    if not isinstance(rs, list) or not rs:
        raise _fail(f"{where}.rects", "expected a non-empty list of [[i0, i1], [j0, j1]]")
    rects = []
    for n, r in enumerate(rs):
        w = f"{where}.rects[{n}]"
        if not isinstance(r, list | tuple) or len(r) != 2:
            raise _fail(w, f"expected [[i0, i1], [j0, j1]], got {r!r}")
        rects.append((_span(r[0], w, size[0]), _span(r[1], w, size[1])))
    return tuple(rects)


def _zone_polygon(ps, where: str) -> tuple[Span, ...]:
    if not isinstance(ps, list) or len(ps) < 3:
        raise _fail(f"{where}.polygon", "expected a list of at least 3 [row, col] corners")
    return tuple(_pair(p, f"{where}.polygon[{n}]") for n, p in enumerate(ps))


def _height(d: Mapping, where: str) -> float:
    h = _number(d, "height_m", where)
    if h <= 0:
        raise _fail(where, f"height_m must be > 0, got {h:g}")
    return h


def _box(d: Mapping, name: str, rows: Span, cols: Span, where: str) -> Box:
    return Box(name, rows, cols, _height(d, where))


def _ring(d: Mapping, name: str, rows: Span, cols: Span, where: str) -> Ring:
    h = _height(d, where)
    w = _int(d.get("width"), f"{where}.width")
    if w < 1 or 2 * w >= min(rows[1] - rows[0], cols[1] - cols[0]):
        raise _fail(where, f"width {w} leaves no courtyard inside rows {rows} cols {cols}")
    return Ring(name, rows, cols, h, w)


def _shed(d: Mapping, name: str, rows: Span, cols: Span, where: str) -> Shed:
    lo = _number(d, "roof_from_m", where)
    hi = _number(d, "roof_to_m", where)
    if not 0 < lo < hi:
        raise _fail(where, f"need 0 < roof_from_m < roof_to_m, got {lo:g} and {hi:g}")
    supports = _supports(d.get("supports", []), rows, cols, where)
    walls = d.get("walls", [])
    if not isinstance(walls, list) or any(w not in SIDES for w in walls):
        raise _fail(f"{where}.walls", f"expected sides among n, s, e, w, got {walls!r}")
    return Shed(name, rows, cols, lo, hi, supports, tuple(walls))


def _supports(sup, rows: Span, cols: Span, where: str) -> tuple[tuple[int, int], ...]:
    """A shed's ``supports``: ``corners`` or a list of [i, j] cells under the roof."""
    if sup == "corners":
        (i0, i1), (j0, j1) = rows, cols
        return tuple(sorted({(i0, j0), (i0, j1 - 1), (i1 - 1, j0), (i1 - 1, j1 - 1)}))
    if not isinstance(sup, list):
        raise _fail(f"{where}.supports", f"expected a list of [i, j] or 'corners', got {sup!r}")
    supports = []
    for n, p in enumerate(sup):
        i, j = _pair(p, f"{where}.supports[{n}]")
        if not (rows[0] <= i < rows[1] and cols[0] <= j < cols[1]):
            raise _fail(f"{where}.supports[{n}]", f"({i}, {j}) is outside the roof")
        supports.append((i, j))
    return tuple(supports)


# Per kind: the parser and the fields it reads besides kind, name, rows and cols.
_KINDS = {
    "box": (_box, {"height_m"}),
    "ring": (_ring, {"height_m", "width"}),
    "shed": (_shed, {"roof_from_m", "roof_to_m", "supports", "walls"}),
}


def _parse_structure(d, where: str, size: Span) -> Structure:
    """One entry of ``structures``: a box, a ring or a shed."""
    if not isinstance(d, Mapping):
        raise _fail(where, f"expected a mapping, got {d!r}")
    name = _name(d, where)
    where = f"{where} ({name})"
    kind = d.get("kind")
    rows = _span(d.get("rows"), f"{where}.rows", size[0])
    cols = _span(d.get("cols"), f"{where}.cols", size[1])
    if kind not in tuple(_KINDS):
        raise _fail(f"{where}.kind", f"must be box, ring or shed, got {kind!r}")
    parse, fields = _KINDS[kind]
    s = parse(d, name, rows, cols, where)
    extra = sorted(set(d) - {"kind", "name", "rows", "cols"} - fields)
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
