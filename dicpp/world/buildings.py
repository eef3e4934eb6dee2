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
    geo: {lat: 45.499, lon: 9.2435, alt_amsl: 120, yaw_deg: 0}   # optional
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

``geo`` (optional) is the map's geodetic origin, as in ``map.yaml``
(`dicpp.world.georef`); `build_environment` takes it parsed (``geo=``), and
`dicpp.world.builtin` reads it from the description file with `description_geo`.

Structures are unioned. With ``h1_equals_h0: true`` every structure must
occupy level 1 exactly where it occupies the ground: boxes taller than
``heights_m[1]``, roofs starting above it (so level 1 is free under every roof
and the ground under a roof is seen from there). A shed's roof must lie in
type-2 zones only.

This module holds the format's documentation, the voxel rule and the builder; the
parsed form (`Box`, `Ring`, `Shed`, `ZoneSpec`, `Description`) and the parser
(`parse_description`, `read_description`) live in `dicpp.world.description` and are
re-exported here.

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

from pathlib import Path

import numpy as np
import yaml

from dicpp.errors import DicppError, MapFormatError, ZoneTypeError
from dicpp.world.description import (
    Box,
    Description,
    Ring,
    Shed,
    Span,
    Structure,
    ZoneSpec,
    parse_description,
    read_description,
)
from dicpp.world.environment import Division, Environment, Zone
from dicpp.world.georef import GeoOrigin, parse_geo
from dicpp.world.validate import validate_map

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
    "description_geo",
]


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


def description_geo(path) -> GeoOrigin | None:
    """The ``geo`` field of the description file ``path``, parsed (None when absent).

    Raises
    ------
    MapFormatError
        The file cannot be read, or its ``geo`` is malformed (the message names it).
    """
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise MapFormatError(f"{path}: cannot read the description: {e}") from None
    return parse_geo(data.get("geo") if isinstance(data, dict) else None, path)


def build_environment(
    desc: Description, *, check: bool = True, geo: GeoOrigin | None = None
) -> Environment:
    """Turn a description into an `Environment` (validated unless ``check=False``).

    ``geo`` is the map's geodetic origin (`description_geo`), carried as it is.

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
    _check_sheds_in_type_2(desc, zones, src)
    try:
        env = Environment(
            occ,
            list(desc.heights_m),
            cell_m=desc.cell_m,
            depot=desc.depot,
            name=desc.name,
            division=Division(tuple(zones)),
            geo=geo,
        )
    except DicppError as e:
        raise type(e)(f"{src}: {e}") from None
    return validate_map(env, source=src) if check else env


def _check_sheds_in_type_2(desc: Description, zones: list[Zone], src: str) -> None:
    """A roof over free ground makes a zone type 2, so no shed may reach a type-1 zone."""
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
