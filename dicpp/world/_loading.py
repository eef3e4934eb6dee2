"""What the map-folder and ``.npz`` loaders share: argument checks, zone label grids,
error prefixes, the memory estimate and the final build-and-validate step.

`check_memory` sizes a map from its image headers before any array is allocated:
the full-resolution occupancy stack the loader builds, and the grid planning will
work on, at `PLAN_BYTES_PER_VOXEL` per voxel (peak memory of planning Merge 2 over
all pairs was 1.9 KiB per voxel for map B at 85 deg and 5.7 KiB for map A at 60 deg;
the constant leaves room above both). A map over the memory available
(`available_memory`: ``$DICPP_MAX_MEMORY_GB``, else the cgroup limit or the
system's available memory) is refused with the downsampling factor that would fit.

Both loaders end the same way: a label grid becomes a `Division`, the arrays become
an `Environment`, `dicpp.world.validate` checks it, and any error on the way is
re-raised with the file at fault in front of its message.

Examples
--------
>>> import numpy as np
>>> zones = ZoneLabels(np.array([[0, 1], [0, 1]]), [1, 1], ["west", "east"])
>>> env = assemble("m.npz", np.zeros((2, 2, 2), bool), [0, 2], cell_m=2.0, depot=(0, 0),
...                name="m", zones=zones, factor=None, validate=True)
>>> [(z.name, z.type) for z in env.zones()]
[('west', 1), ('east', 1)]
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dicpp.errors import DicppError, InputError, MapFormatError, MapTooLargeError
from dicpp.world.downsampling import downsample_labels
from dicpp.world.environment import Division, Environment, Zone
from dicpp.world.validate import validate_map

__all__ = [
    "PLAN_BYTES_PER_VOXEL",
    "ZoneLabels",
    "assemble",
    "available_memory",
    "check_load_args",
    "check_inside",
    "check_memory",
    "prefixed",
]

#: Bytes of planning memory per voxel of the planned grid (module docstring).
PLAN_BYTES_PER_VOXEL = 8192


def _gib(n: float) -> str:
    return f"{n / 2**30:,.1f} GiB" if n >= 2**30 else f"{n / 2**20:,.0f} MiB"


def available_memory() -> int | None:
    """Bytes a map may use: ``$DICPP_MAX_MEMORY_GB``, else min(cgroup limit, available).

    None when the system does not say (then no map is refused for its size).
    """
    env = os.environ.get("DICPP_MAX_MEMORY_GB", "").strip()
    if env:
        try:
            gb = float(env)
        except ValueError:
            raise InputError(f"DICPP_MAX_MEMORY_GB: expected a number, got {env!r}") from None
        if not (math.isfinite(gb) and gb > 0):
            raise InputError(f"DICPP_MAX_MEMORY_GB: expected a number > 0, got {env!r}")
        return int(gb * 2**30)
    found = [v for v in (_cgroup_limit(), _meminfo_available()) if v]
    return min(found) if found else None


def _cgroup_limit() -> int | None:
    # a SLURM task or container sees its own limit here, not the node's free memory
    # (cgroup v2, then v1; "max" and v1's huge "unlimited" value mean no limit)
    for name in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(name).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 2**60:
            return int(text)
    return None


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _planned_voxels(k: int, shape: tuple[int, int], factor: int | None) -> int:
    r, c = shape
    if factor:
        r, c = -(-r // factor), -(-c // factor)
    return k * r * c


def check_memory(
    where: os.PathLike | str, n_levels: int, shape: tuple[int, int], factor: int | None
) -> None:
    """Refuse a map of ``n_levels`` x ``shape`` cells that would not fit in memory.

    ``factor`` is the downsampling that will be applied (None: none). Loading holds
    the full-resolution stack (one byte per cell and level, plus one decoded image);
    planning `PLAN_BYTES_PER_VOXEL` per voxel of the downsampled grid.

    Raises
    ------
    MapTooLargeError
        Naming the sizes, the memory and the ``downsample`` factor that would fit.

    >>> check_memory("m/map.yaml", 6, (80, 70), None)   # map B: fits anywhere
    """
    avail = available_memory()
    if avail is None:
        return
    r, c = shape
    load_bytes = n_levels * r * c + 8 * r * c
    plan_bytes = _planned_voxels(n_levels, shape, factor) * PLAN_BYTES_PER_VOXEL
    if max(load_bytes, plan_bytes) <= avail:
        return
    size = f"{n_levels} levels of {r}x{c} cells"
    if load_bytes > avail:
        raise MapTooLargeError(
            f"{where}: {size} need about {_gib(load_bytes)} to load, more than the "
            f"{_gib(avail)} available; export the level images with a coarser cell "
            "(fewer pixels), or set DICPP_MAX_MEMORY_GB if more is available"
        )
    f = max(factor or 1, 2)
    while _planned_voxels(n_levels, shape, f) * PLAN_BYTES_PER_VOXEL > avail and f < max(r, c):
        f += 1
    now = f"downsampled by {factor}" if factor else "not downsampled"
    raise MapTooLargeError(
        f"{where}: {size} ({now}) need about {_gib(plan_bytes)} to plan, more than the "
        f"{_gib(avail)} available; downsample it (map.yaml downsample: {{factor: {f}}}, "
        "or a coarser cell_m in the exported images)"
    )


def check_load_args(downsample: Any, unreachable: Any) -> None:
    """Refuse ``downsample`` or ``unreachable`` values that `dicpp.world.load` does not know."""
    if not (isinstance(downsample, bool) or (isinstance(downsample, str) and downsample == "auto")):
        raise InputError(f"downsample must be 'auto', True or False, got {downsample!r}")
    if unreachable not in (None, "error", "obstacle"):
        raise InputError(f"unreachable must be None, 'error' or 'obstacle', got {unreachable!r}")


def check_inside(folder: Path, path: Path, what: str) -> Path:
    """``path`` if it resolves to a file inside ``folder``; a link or ``..`` leading out is refused.

    A map folder is copied, archived and shared as a unit, so every file it names must
    be in it; this also keeps a map's ``zones:`` field from reading arbitrary files.

    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> check_inside(d, d / ".." / "x.png", "zone label image")
    Traceback (most recent call last):
    ...
    dicpp.errors.MapFormatError: ... outside the map folder ...
    """
    real = path.resolve()
    if not real.is_relative_to(folder.resolve()):
        how = "is a link to" if path.is_symlink() else "points to"
        raise MapFormatError(
            f"{path}: the {what} {how} {real}, outside the map folder {folder}; "
            "copy the file into the folder"
        )
    return path


def prefixed(err: DicppError, where: os.PathLike | str) -> DicppError:
    """The same kind of error with the file in front, unless it already starts with it."""
    msg = str(err)
    if msg.startswith(str(where)):
        return err
    return type(err)(f"{where}: {msg}")


@dataclass(frozen=True)
class ZoneLabels:
    """Zones as a label grid: cell (i, j) belongs to zone ``labels[i, j]``.

    ``labels`` is (R, C) int, each value an index into ``types`` and ``names``.
    """

    labels: np.ndarray
    types: list[int]
    names: list[str]

    def downsampled(self, factor: int) -> ZoneLabels:
        """The same zones on the grid downsampled by ``factor`` (most frequent label)."""
        return ZoneLabels(downsample_labels(self.labels, factor), self.types, self.names)

    def division(self, downsampled: bool) -> Division:
        """The `Division`; a zone left without cells is an error (said to be downsampling's)."""
        zones = []
        for n, (t, nm) in enumerate(zip(self.types, self.names, strict=True)):
            mask = self.labels == n
            if not mask.any():
                why = " after downsampling" if downsampled else ""
                raise MapFormatError(f"zones: zone {nm!r} has no cells{why}")
            zones.append(Zone(nm, t, mask))
        return Division(tuple(zones))


def assemble(
    where: os.PathLike | str,
    occ: np.ndarray,
    heights_m: Any,
    *,
    cell_m: Any,
    depot: tuple[int, int],
    name: str,
    zones: ZoneLabels | None,
    factor: int | None,
    validate: bool,
    unreachable: str = "error",
) -> Environment:
    """Build the `Environment` (and validate it); errors name ``where`` first.

    ``factor`` is the downsampling factor the arrays went through (None: not
    downsampled). ``cell_m`` is the source's cell; the built map's cell is ``cell_m``
    times ``factor``, since a block of ``factor`` x ``factor`` source cells became one
    cell: every length in metres (heights in cell units, footprint radii, costs,
    exported coordinates) follows from it.

    Raises
    ------
    DicppError
        The subclass the model or `dicpp.world.validate` raised, prefixed with ``where``.
    """
    try:
        division = None if zones is None else zones.division(factor is not None)
        cell = cell_m if factor is None else cell_m * factor
        env = Environment(occ, heights_m, cell_m=cell, depot=depot, name=name, division=division)
        if validate:
            env = validate_map(env, unreachable=unreachable)
    except DicppError as e:
        raise prefixed(e, where) from None
    return env
