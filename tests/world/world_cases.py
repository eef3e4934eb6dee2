"""Maps and helpers shared by the loader tests of tests/world (not a test module).

Imported by path: ``from tests.world.world_cases import free``.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from dicpp.world import Division, Environment, Zone


def one_line(err: pytest.ExceptionInfo) -> str:
    msg = str(err.value)
    assert "\n" not in msg, msg
    return msg


def opened(path) -> Image.Image:
    """The image at ``path``, read fully and closed."""
    with Image.open(path) as im:
        im.load()
        return im.copy()


def free(k=3, r=4, c=5):
    return np.zeros((k, r, c), bool)


def rect(name, t, rows, cols):
    return {"name": name, "type": t, "rows": rows, "cols": cols}


def shed_occ():
    """4x6 map; a roof at level 2 over free ground in the right half, on one support."""
    occ = free(3, 4, 6)
    occ[2, 1:3, 4:6] = True
    occ[:, 1, 5] = True  # support
    return occ


def walled_yard(levels_walled):
    """6x6 map, 3 levels; a 4x4 ring of wall around a 2x2 yard, on the given levels."""
    occ = free(3, 6, 6)
    for k in levels_walled:
        occ[k, 1:5, 1:5] = True
        occ[k, 2:4, 2:4] = False  # a 2x2 yard inside the ring
    return occ


def big_occ(r=25, c=32):
    """Two levels; a 1-cell wall (x) and a 6x6 building: the wall survives only `any`."""
    occ = np.zeros((3, r, c), bool)
    occ[:, 0:8, 14] = True  # thin wall inside block column 1 (factor 10)
    occ[:2, 10:16, 20:26] = True  # 36 of block (1, 2)'s 100 cells
    occ[:2, 20:25, 20:30] = True  # 50 of the ragged block (2, 2)'s 50 cells
    return occ


def divided(occ, masks_types, name="rt", **kw):
    zones = tuple(Zone(n, t, m) for n, (t, m) in masks_types.items())
    return Environment(
        occ,
        kw.pop("heights_m", [2 * k for k in range(occ.shape[0])]),
        name=name,
        division=Division(zones),
        **kw,
    )


def round_trip_cases():
    rng = np.random.default_rng(11)
    cases = []
    # 1) single cell, two levels, undivided
    cases.append(Environment(np.zeros((2, 1, 1), bool), [0, 3], name="dot"))
    # 2) random open-field buildings, odd heights and cell size, undivided
    h = rng.integers(0, 4, size=(7, 9))
    occ = np.arange(4)[:, None, None] < h[None]
    occ[:, 0, 0] = False
    cases.append(
        Environment(occ, [0, 1.5, 3.25, 7.0], cell_m=0.75, depot=(0, 0), name="city-1 (v2)")
    )
    # 3) rectangles
    occ = shed_occ()
    left = np.zeros((4, 6), bool)
    left[:, :3] = True
    cases.append(divided(occ, {"left": (1, left), "right": (2, ~left)}, depot=(3, 0)))
    # 4) non-rectangular division (an L-shape and its complement) with numeric-looking names
    ell = np.zeros((4, 6), bool)
    ell[:, :2] = True
    ell[3, :] = True
    cases.append(divided(occ, {"1": (1, ell), "yes": (2, ~ell)}, name="007"))
    # 5) three zones, one not rectangular, tall and thin
    occ = np.zeros((6, 15, 3), bool)
    occ[1:4, 5, 1] = True  # overhang in the middle zone
    m0 = np.zeros((15, 3), bool)
    m0[:5] = True
    m1 = np.zeros((15, 3), bool)
    m1[5:10] = True
    m1[10, 0] = True
    cases.append(divided(occ, {"a": (1, m0), "b": (2, m1), "c": (1, ~(m0 | m1))}, depot=(14, 2)))
    # 6) more than 100 cells a side: must not be downsampled on reload
    occ = np.zeros((2, 3, 130), bool)
    occ[:, 1, 7] = True
    cases.append(Environment(occ, [0, 2], name="wide"))
    return cases


def ell_mask():
    ell = np.zeros((4, 6), bool)
    ell[:, :2] = True
    ell[3, :] = True
    return ell
