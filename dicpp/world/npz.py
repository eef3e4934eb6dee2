"""Environments as ``.npz`` files of exact voxel arrays.

Stored arrays: ``occ`` (K, R, C) bool, ``heights_m``, ``cell_m``, ``depot``, ``name``,
and for a divided map ``zone_labels`` (R, C) int (index into the zone list),
``zone_types`` and ``zone_names``. An ``.npz`` is read as it is; it is downsampled
only when asked to (``downsample=True``). `dicpp.world.load` reads these files too.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from dicpp.world import Environment, environment_equal
>>> p = pathlib.Path(tempfile.mkdtemp()) / "m.npz"
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2])
>>> save_npz(env, p); environment_equal(load_npz(p), env)
True
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

import numpy as np

from dicpp._atomic import atomic_file
from dicpp.errors import DepotError, DicppError, MapFormatError
from dicpp.world._loading import ZoneLabels, assemble, check_load_args, prefixed
from dicpp.world.downsampling import DEFAULT_FACTOR, Rule
from dicpp.world.downsampling import downsample as downsample_grid
from dicpp.world.environment import Environment

__all__ = ["load_npz", "save_npz"]

_NPZ_KEYS = ("occ", "heights_m", "cell_m", "depot", "name")
_ZONE_KEYS = ("zone_labels", "zone_types", "zone_names")


def save_npz(env: Environment, path: str | os.PathLike) -> None:
    """Write ``env`` as a ``.npz`` of voxel arrays (atomically).

    Stored arrays: ``occ`` (K, R, C) bool, ``heights_m``, ``cell_m``, ``depot``,
    ``name``, and for a divided map ``zone_labels`` (R, C) int (index into the
    zone list), ``zone_types`` and ``zone_names``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "m.npz"
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2])
    >>> save_npz(env, p); sorted(np.load(p).files)
    ['cell_m', 'depot', 'heights_m', 'name', 'occ']
    """
    path = Path(path)
    if path.suffix.lower() != ".npz":
        raise MapFormatError(f"{path}: an npz map file name must end in .npz")
    arrays = dict(
        occ=np.asarray(env.occ, dtype=bool),
        heights_m=np.asarray(env.heights_m, dtype=np.float64),
        cell_m=np.float64(env.cell_m),
        depot=np.asarray(env.depot, dtype=np.int64),
        name=np.str_(env.name),
    )
    if env.division is not None:
        arrays["zone_labels"] = env.division.labels()
        arrays["zone_types"] = np.array([z.type for z in env.division], dtype=np.int64)
        arrays["zone_names"] = np.array([z.name for z in env.division], dtype=np.str_)
    with atomic_file(path, "wb") as fh:
        np.savez_compressed(fh, **arrays)


def load_npz(
    path: str | os.PathLike,
    *,
    validate: bool = True,
    unreachable: Literal["error", "obstacle"] | None = None,
    downsample: bool | Literal["auto"] = False,
    rule: Rule | None = None,
    factor: int | None = None,
) -> Environment:
    """Load an environment written by `save_npz`.

    Parameters are those of `dicpp.world.load`, except that an ``.npz`` holds exact
    voxel arrays: it is downsampled only when ``downsample`` is True (``"auto"``
    means never), by ``factor`` (default 10) with ``rule`` (default "majority").

    Raises
    ------
    DicppError
        A subclass per kind of bad input; the message starts with the file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "m.npz"
    >>> save_npz(Environment(np.zeros((2, 20, 20), bool), [0, 2]), p)
    >>> load_npz(p, downsample=True).shape
    (2, 2)
    """
    check_load_args(downsample, unreachable)
    path = Path(path)
    arrays = _read_arrays(path)
    try:
        occ, depot, zones = _checked_arrays(arrays)
        f = (factor if factor is not None else DEFAULT_FACTOR) if downsample is True else None
        if f is not None:
            occ, zones, depot = _downsampled(occ, zones, depot, rule, f)
        return assemble(
            path,
            occ,
            arrays["heights_m"],
            cell_m=float(arrays["cell_m"]),
            depot=depot,
            name=str(arrays["name"]),
            zones=zones,
            factor=f,
            validate=validate,
            unreachable=unreachable or "error",
        )
    except DicppError as e:
        raise prefixed(e, path) from None


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of the file, with the required ones (and all or no zone arrays) present."""
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files}
    except FileNotFoundError:
        raise MapFormatError(f"{path}: no such file") from None
    except (OSError, ValueError, EOFError) as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise MapFormatError(f"{path}: cannot read the npz file ({first})") from None
    for key in _NPZ_KEYS:
        if key not in arrays:
            raise MapFormatError(f"{path}: missing array {key!r}")
    zkeys = [k for k in _ZONE_KEYS if k in arrays]
    if zkeys and len(zkeys) != 3:
        raise MapFormatError(
            f"{path}: zone_labels, zone_types and zone_names must all be present, found {zkeys}"
        )
    return arrays


def _checked_arrays(arrays: dict) -> tuple[np.ndarray, tuple[int, int], ZoneLabels | None]:
    """(occ, depot, zones) once their dtypes and shapes are right (errors without the file)."""
    occ = arrays["occ"]
    if occ.dtype != bool:
        raise MapFormatError(f"occ: expected a bool array, got dtype {occ.dtype}")
    depot = arrays["depot"]
    if depot.shape != (2,) or not np.issubdtype(depot.dtype, np.integer):
        raise MapFormatError(f"depot: expected two integers, got {depot.tolist()!r}")
    zones = _zone_labels(arrays) if "zone_labels" in arrays else None
    return occ, (int(depot[0]), int(depot[1])), zones


def _zone_labels(arrays: dict) -> ZoneLabels:
    labels = arrays["zone_labels"]
    types = arrays["zone_types"].reshape(-1).tolist()
    names = [str(s) for s in arrays["zone_names"].reshape(-1)]
    if len(types) != len(names):
        raise MapFormatError(f"zone_types: {len(types)} types for {len(names)} zone names")
    if not np.issubdtype(labels.dtype, np.integer) or labels.ndim != 2:
        raise MapFormatError("zone_labels: expected a 2-D integer array")
    bad = np.argwhere((labels < 0) | (labels >= len(names)))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise MapFormatError(
            f"zone_labels: cell ({i}, {j}) has label {int(labels[i, j])}, "
            f"not an index of the {len(names)} zones"
        )
    return ZoneLabels(labels, types, names)


def _downsampled(occ, zones: ZoneLabels | None, depot, rule, f: int):
    """(occ, zones, depot) downsampled by ``f``; the depot is checked at the file's resolution."""
    r = rule if rule is not None else "majority"
    shape = occ.shape[1:]
    occ = downsample_grid(occ, f, r)
    if zones is not None:
        zones = zones.downsampled(f)
    if not (0 <= depot[0] < shape[0] and 0 <= depot[1] < shape[1]):
        raise DepotError(
            f"depot: ({depot[0]}, {depot[1]}) is outside the {shape[0]}x{shape[1]} map"
        )
    return occ, zones, (depot[0] // f, depot[1] // f)
