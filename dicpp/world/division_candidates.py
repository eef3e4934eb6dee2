"""Candidate divisions of a map into zones, from the occupancy grid alone (no planning).

The thesis draws a map's division by hand; `dicpp.planning.division` searches for one
among the candidates made here. Every candidate is a `Candidate`: a name saying how it
was made, its `CandidateRule`, and a `Division` whose zones are typed by their columns.

Zone types
----------
`column_types` classifies every column: 2 where a free level lies under an occupied
one (a roof; the rule of `dicpp.world.environment.overhang_columns`, which
`dicpp.world.validate.check_zone_types` applies to declared types), else 1. A zone is
type 2 when it holds a roofed column, else type 1, so every candidate passes the
loader's type check by construction.

The rules
---------
All rules are deterministic; the seed only drives the grouping of buildings.

* ``cut`` (`axis_cuts`): two zones, split by one axis-aligned cut at every row
  1 .. R-1 (north / south) and every column 1 .. C-1 (west / east).
* ``recursive`` (`refinements`): one zone of a division split by an axis cut through
  its bounding box, every ``stride`` rows and columns, giving one zone more. The
  search applies it to its best two-zone divisions (3 zones) and their best
  refinements (4 zones).
* ``roofs`` (`roof_regions`): the connected roofed regions (8-connected type-2
  columns, `scipy.ndimage.label`), their bounding boxes grown by each margin of
  `ROOF_MARGINS` cells: the union of the boxes is one type-2 zone "roofs" and the rest
  the type-1 zone "open"; when the grown boxes are 2 or 3 disjoint ones, also each box
  its own zone.
* ``corridors`` (`corridor_regions`): the buildings (columns occupied at some flight
  level, 8-connected) are grouped into g = 2, 3, 4 groups by k-means on their centres
  (`scipy.cluster.vq.kmeans2`, seeded), and every cell joins the group of its nearest
  building cell (`scipy.ndimage.distance_transform_edt`), so zone borders run down the
  middle of the free corridors between buildings.

`check_candidate` applies the loader's own checks (`Environment` for disjoint zones
covering the map, `dicpp.world.validate.validate_map` for the zone types and
reachability) and requires a free ground cell in every zone; generators keep only
the candidates it accepts, each partition once (`candidate_divisions`).

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> occ = np.zeros((3, 4, 6), bool); occ[2, 1:3, 4:6] = True     # a roof in the east
>>> env = Environment(occ, [0, 2, 4])
>>> column_types(env.occ)[1].tolist()
[1, 1, 1, 1, 2, 2]
>>> cands = axis_cuts(env)
>>> len(cands), cands[0].name, [(z.name, z.type) for z in cands[0].division]
(8, 'cut row 1', [('north', 1), ('south', 2)])
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from scipy import ndimage
from scipy.cluster.vq import kmeans2

from dicpp.errors import MapError
from dicpp.world.environment import Division, Environment, Zone, overhang_columns
from dicpp.world.validate import validate_map

__all__ = [
    "ROOF_MARGINS",
    "Candidate",
    "CandidateRule",
    "axis_cuts",
    "candidate_divisions",
    "check_candidate",
    "column_types",
    "corridor_regions",
    "make_division",
    "partition_key",
    "refinements",
    "roof_regions",
]

#: Cells by which the bounding box of a roofed region is grown (rule ``roofs``).
ROOF_MARGINS = (0, 2, 4)

_EIGHT = np.ones((3, 3), dtype=bool)  # 8-connectivity of ndimage.label


class CandidateRule(StrEnum):
    """How a candidate division was made (module docstring)."""

    cut = "cut"
    recursive = "recursive"
    roofs = "roofs"
    corridors = "corridors"
    whole = "whole"  # the undivided map, scored beside the candidates for reference


@dataclass(frozen=True, eq=False)
class Candidate:
    """One candidate division.

    Attributes
    ----------
    name : str
        How it was made, e.g. ``"cut col 35"`` or ``"cut col 35; west at row 20"``.
    rule : CandidateRule
    division : Division
        Zones typed by their columns.
    """

    name: str
    rule: CandidateRule
    division: Division

    @property
    def k(self) -> int:
        """Number of zones."""
        return len(self.division)


def column_types(occ: np.ndarray) -> np.ndarray:
    """(R, C) int8: 2 for a column with a free level under an occupied one, else 1.

    Examples
    --------
    >>> occ = np.zeros((3, 1, 2), bool); occ[2, 0, 1] = True   # a roof over (0, 1)
    >>> column_types(occ).tolist()
    [[1, 2]]
    """
    return np.where(overhang_columns(occ), 2, 1).astype(np.int8)


def make_division(masks: Sequence[np.ndarray], names: Sequence[str], occ: np.ndarray) -> Division:
    """The zones ``masks`` named ``names``, each typed by its columns (2 if any is roofed).

    Examples
    --------
    >>> occ = np.zeros((3, 1, 2), bool); occ[2, 0, 1] = True
    >>> west = np.array([[True, False]])
    >>> [(z.name, z.type) for z in make_division([west, ~west], ["w", "e"], occ)]
    [('w', 1), ('e', 2)]
    """
    roofed = overhang_columns(occ)
    return Division(
        tuple(
            Zone(n, 2 if (roofed & m).any() else 1, m)
            for m, n in zip(masks, names, strict=True)
        )
    )


def check_candidate(env: Environment, division: Division) -> Environment:
    """``env`` with ``division``, if the loader's checks accept it; else raise.

    The checks: `Environment` (disjoint zones covering the map), then
    `dicpp.world.validate.validate_map` (declared types against the columns; every free
    voxel reachable from the depot), then a free ground cell in every zone (a zone with
    nothing to cover has no tour).

    Raises
    ------
    MapError
        The subclass of the first check that fails (`ZoneTypeError`, ...).

    Examples
    --------
    >>> import numpy as np
    >>> env = Environment(np.zeros((2, 2, 2), bool), [0, 2])
    >>> half = np.array([[True, False], [True, False]])
    >>> check_candidate(env, make_division([half, ~half], ["w", "e"], env.occ)).division.shape
    (2, 2)
    """
    out = validate_map(env.replace(division=division), unreachable="error", any_fov=False)
    for z in division:
        if not (z.mask & out.free_ground).any():
            raise MapError(f"zones: zone {z.name!r} has no free ground cell to cover")
    return out


def partition_key(division: Division) -> bytes:
    """Bytes equal for two divisions with the same zones, whatever their order and names.

    Examples
    --------
    >>> a = np.array([[True, False]])
    >>> d1 = Division((Zone("x", 1, a), Zone("y", 1, ~a)))
    >>> d2 = Division((Zone("q", 1, ~a), Zone("p", 2, a)))
    >>> partition_key(d1) == partition_key(d2)
    True
    """
    lab = division.labels().ravel()
    # Renumber the zones in order of their first cell, so the key ignores zone order.
    _, first = np.unique(lab, return_index=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    return rank[lab].astype(np.int16).tobytes()


def _accepted(env: Environment, made: Iterable[Candidate], seen: set[bytes]) -> list[Candidate]:
    """The candidates ``check_candidate`` accepts, each partition once (``seen`` updated)."""
    out = []
    for cand in made:
        key = partition_key(cand.division)
        if key in seen:
            continue
        seen.add(key)
        try:
            check_candidate(env, cand.division)
        except MapError:
            continue
        out.append(cand)
    return out


def _split(mask: np.ndarray, axis: int, at: int) -> tuple[np.ndarray, np.ndarray]:
    """``mask`` split into the cells before row (axis 0) or column (axis 1) ``at`` and after."""
    idx = np.arange(mask.shape[axis])
    before = (idx < at)[:, None] if axis == 0 else (idx < at)[None, :]
    return mask & before, mask & ~before


def axis_cuts(env: Environment) -> list[Candidate]:
    """Rule ``cut``: every row cut (north / south), then every column cut (west / east).

    Examples
    --------
    >>> env = Environment(np.zeros((2, 3, 4), bool), [0, 2])
    >>> [c.name for c in axis_cuts(env)]
    ['cut row 1', 'cut row 2', 'cut col 1', 'cut col 2', 'cut col 3']
    """
    r, c = env.shape
    full = np.ones(env.shape, dtype=bool)
    made = []
    ways = ((0, r, "row", ("north", "south")), (1, c, "col", ("west", "east")))
    for axis, n, what, names in ways:
        for at in range(1, n):
            masks = _split(full, axis, at)
            made.append(Candidate(f"cut {what} {at}", CandidateRule.cut,
                                  make_division(masks, names, env.occ)))  # fmt: skip
    return _accepted(env, made, set())


def refinements(
    env: Environment, cand: Candidate, *, stride: int = 5, seen: set[bytes] | None = None
) -> list[Candidate]:
    """Rule ``recursive``: ``cand`` with one zone split by a row or column cut (one zone more).

    The cuts run through the zone's bounding box at every ``stride``-th row and column
    (counted from the box's first, so cuts at the box's edges are never tried); the two
    parts are named ``<zone>.n`` / ``<zone>.s`` (a row cut) or ``<zone>.w`` / ``<zone>.e``.
    ``seen`` (partition keys) is shared between calls to keep each partition once.

    Examples
    --------
    >>> env = Environment(np.zeros((2, 4, 4), bool), [0, 2])
    >>> two = axis_cuts(env)[1]                        # cut row 2
    >>> [c.name for c in refinements(env, two, stride=2)]
    ['cut row 2; north at col 2', 'cut row 2; south at col 2']
    """
    if isinstance(stride, bool) or not isinstance(stride, int | np.integer) or stride < 1:
        raise MapError(f"stride: must be a positive integer, got {stride!r}")
    seen = set() if seen is None else seen
    seen.add(partition_key(cand.division))
    zones = cand.division.zones
    made = []
    for n, z in enumerate(zones):
        rows, cols = np.nonzero(z.mask.any(axis=1))[0], np.nonzero(z.mask.any(axis=0))[0]
        for axis, span, what, tags in ((0, rows, "row", "ns"), (1, cols, "col", "we")):
            for at in range(int(span[0]) + stride, int(span[-1]) + 1, stride):
                a, b = _split(z.mask, axis, at)
                if not (a.any() and b.any()):
                    continue
                masks = [m.mask for m in zones[:n]] + [a, b] + [m.mask for m in zones[n + 1:]]
                parts = [f"{z.name}.{tags[0]}", f"{z.name}.{tags[1]}"]
                names = [m.name for m in zones[:n]] + parts + [m.name for m in zones[n + 1:]]
                made.append(Candidate(f"{cand.name}; {z.name} at {what} {at}",
                                      CandidateRule.recursive,
                                      make_division(masks, names, env.occ)))  # fmt: skip
    return _accepted(env, made, seen)


def _boxes(labels: np.ndarray, n: int, margin: int) -> list[tuple[int, int, int, int]]:
    """Boxes (i0, i1, j0, j1) around labels 1..n grown by ``margin``, overlapping ones merged."""
    r, c = labels.shape
    boxes = []
    for sl in ndimage.find_objects(labels, max_label=n):
        boxes.append((max(sl[0].start - margin, 0), min(sl[0].stop + margin, r),
                      max(sl[1].start - margin, 0), min(sl[1].stop + margin, c)))  # fmt: skip
    merged = True
    while merged:  # until no two boxes overlap (each merge removes one box)
        merged = False
        for a in range(len(boxes)):
            for b in range(a + 1, len(boxes)):
                p, q = boxes[a], boxes[b]
                if p[0] < q[1] and q[0] < p[1] and p[2] < q[3] and q[2] < p[3]:
                    boxes[a] = (min(p[0], q[0]), max(p[1], q[1]), min(p[2], q[2]), max(p[3], q[3]))
                    del boxes[b]
                    merged = True
                    break
            if merged:
                break
    return sorted(boxes)


def roof_regions(env: Environment, margins: Sequence[int] = ROOF_MARGINS) -> list[Candidate]:
    """Rule ``roofs``: the bounding boxes of the roofed regions, grown by each margin.

    Examples
    --------
    >>> occ = np.zeros((3, 6, 6), bool); occ[2, 2:4, 2:4] = True   # one roof
    >>> cands = roof_regions(Environment(occ, [0, 2, 4]), margins=(0, 1))
    >>> for c in cands:
    ...     print(c.name, [(z.name, z.type, z.n_cells) for z in c.division])
    roofs +0 [('roofs', 2, 4), ('open', 1, 32)]
    roofs +1 [('roofs', 2, 16), ('open', 1, 20)]
    """
    labels, n = ndimage.label(overhang_columns(env.occ), structure=_EIGHT)
    if n == 0:
        return []
    made = []
    for m in margins:
        boxes = _boxes(labels, n, int(m))
        masks = []
        for i0, i1, j0, j1 in boxes:
            mk = np.zeros(env.shape, dtype=bool)
            mk[i0:i1, j0:j1] = True
            masks.append(mk)
        roofs = np.logical_or.reduce(masks)
        if not roofs.all():
            made.append(Candidate(f"roofs +{m}", CandidateRule.roofs,
                                  make_division([roofs, ~roofs], ["roofs", "open"], env.occ)))
        if 2 <= len(boxes) <= 3 and not roofs.all():
            names = [f"roofs{b + 1}" for b in range(len(boxes))] + ["open"]
            made.append(Candidate(f"roofs +{m} apart", CandidateRule.roofs,
                                  make_division([*masks, ~roofs], names, env.occ)))  # fmt: skip
    return _accepted(env, made, set())


def corridor_regions(
    env: Environment, groups: Sequence[int] = (2, 3, 4), *, seed: int = 0
) -> list[Candidate]:
    """Rule ``corridors``: cells grouped by their nearest building, buildings by k-means.

    Examples
    --------
    >>> occ = np.zeros((3, 5, 9), bool); occ[:, 1:4, 1:3] = True; occ[:, 1:4, 6:8] = True
    >>> cands = corridor_regions(Environment(occ, [0, 2, 4]), groups=(2,))
    >>> [z.mask[0].tolist() for z in cands[0].division][0]   # the border mid-corridor
    [True, True, True, True, True, False, False, False, False]
    """
    buildings, n = ndimage.label(env.occ[1:].any(axis=0), structure=_EIGHT)
    if n < 2:
        return []
    centres = np.asarray(ndimage.center_of_mass(buildings > 0, buildings, range(1, n + 1)))
    # index of the nearest building cell of every cell (itself on a building)
    _, (ii, jj) = ndimage.distance_transform_edt(buildings == 0, return_indices=True)
    nearest = buildings[ii, jj] - 1
    made = []
    for g in groups:
        if not 2 <= g <= n:
            continue
        _, group = kmeans2(centres, int(g), minit="++", seed=np.random.default_rng([seed, g]))
        of_cell = group[nearest]
        ids = [int(v) for v in np.unique(of_cell)]
        if len(ids) < 2:
            continue  # k-means left groups empty: fewer zones than asked, made by a smaller g
        masks = [of_cell == v for v in ids]
        # Name the zones in order of their first cell, so equal partitions get equal names.
        masks.sort(key=lambda mk: int(np.flatnonzero(mk.ravel())[0]))
        names = [f"area{m + 1}" for m in range(len(masks))]
        made.append(Candidate(f"corridors {len(masks)}", CandidateRule.corridors,
                              make_division(masks, names, env.occ)))  # fmt: skip
    return _accepted(env, made, set())


def candidate_divisions(env: Environment, *, seed: int = 0) -> list[Candidate]:
    """Every grid-only candidate: `axis_cuts`, `roof_regions`, `corridor_regions`, in that order.

    Each partition appears once (the first rule that makes it keeps it); the recursive
    refinements are left to the search, which chooses the divisions to refine.

    Examples
    --------
    >>> occ = np.zeros((3, 4, 6), bool); occ[2, 1:3, 4:6] = True
    >>> sorted({c.rule.value for c in candidate_divisions(Environment(occ, [0, 2, 4]))})
    ['cut', 'roofs']
    """
    seen: set[bytes] = set()
    out = []
    for made in (axis_cuts(env), roof_regions(env), corridor_regions(env, seed=seed)):
        for cand in made:
            key = partition_key(cand.division)
            if key not in seen:
                seen.add(key)
                out.append(cand)
    return out
