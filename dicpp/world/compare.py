"""Comparing environments: a yes/no equality and a readable list of differences.

`environment_equal` is what the save/load round trips assert; `environment_differences`
is what ``python -m dicpp.world build --check`` prints when a shipped map folder no
longer matches its description.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> e = Environment(np.zeros((2, 2, 3), bool), [0, 2])
>>> environment_equal(e, e), environment_differences(e, e.replace(cell_m=1.0))
(True, ['cell_m: 2.0 vs 1.0'])
"""

from __future__ import annotations

import numpy as np

from dicpp.world.environment import Environment

__all__ = ["environment_differences", "environment_equal"]


def environment_equal(a: Environment, b: Environment) -> bool:
    """True when two environments have the same grid, heights, cell size, depot, name, zones.

    Zones compare in order, by name, type and mask.

    Examples
    --------
    >>> e = Environment(np.zeros((2, 2, 2), bool), [0, 2])
    >>> environment_equal(e, e.replace(name="other"))
    False
    """
    if not (
        a.occ.shape == b.occ.shape
        and np.array_equal(a.occ, b.occ)
        and np.array_equal(a.heights_m, b.heights_m)
        and a.cell_m == b.cell_m
        and a.depot == b.depot
        and a.name == b.name
    ):
        return False
    if a.division is None or b.division is None:
        return a.division is None and b.division is None
    if len(a.division) != len(b.division):
        return False
    return all(
        za.name == zb.name and za.type == zb.type and np.array_equal(za.mask, zb.mask)
        for za, zb in zip(a.division, b.division, strict=True)
    )


def environment_differences(a: Environment, b: Environment) -> list[str]:
    """What differs between two environments, one short line per difference (empty if equal).

    Examples
    --------
    >>> e = Environment(np.zeros((2, 2, 3), bool), [0, 2])
    >>> environment_differences(e, e.replace(name="x"))
    ["name: 'custom' vs 'x'"]
    """
    out: list[str] = []
    for field in ("name", "cell_m", "depot"):
        va, vb = getattr(a, field), getattr(b, field)
        if va != vb:
            out.append(f"{field}: {va!r} vs {vb!r}")
    if not np.array_equal(a.heights_m, b.heights_m):
        out.append(f"heights_m: {a.heights_m.tolist()} vs {b.heights_m.tolist()}")
    if a.occ.shape != b.occ.shape:
        out.append(f"grid shape: {a.occ.shape} vs {b.occ.shape}")
    else:
        for k in range(a.n_levels):
            diff = np.argwhere(a.occ[k] != b.occ[k])
            if diff.size:
                i, j = (int(v) for v in diff[0])
                out.append(f"level {k}: {len(diff)} cells differ, e.g. row {i} col {j}")
    za = [] if a.division is None else list(a.division)
    zb = [] if b.division is None else list(b.division)
    if [(z.name, z.type) for z in za] != [(z.name, z.type) for z in zb]:
        out.append(f"zones: {[(z.name, z.type) for z in za]} vs {[(z.name, z.type) for z in zb]}")
    elif a.shape == b.shape:
        for x, y in zip(za, zb, strict=True):
            n = int((x.mask != y.mask).sum())
            if n:
                out.append(f"zone {x.name!r}: footprints differ at {n} cells")
    return out
