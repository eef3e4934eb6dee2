"""What the map-folder and ``.npz`` loaders share: argument checks, zone label grids,
error prefixes and the final build-and-validate step.

Both loaders end the same way: a label grid becomes a `Division`, the arrays become
an `Environment`, `dicpp.world.validate` checks it, and any error on the way is
re-raised with the file at fault in front of its message.

Examples
--------
>>> import numpy as np
>>> zones = ZoneLabels(np.array([[0, 1], [0, 1]]), [1, 1], ["west", "east"])
>>> env = assemble("m.npz", np.zeros((2, 2, 2), bool), [0, 2], cell_m=2.0, depot=(0, 0),
...                name="m", zones=zones, downsampled=False, validate=True)
>>> [(z.name, z.type) for z in env.zones()]
[('west', 1), ('east', 1)]
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from dicpp.errors import DicppError, InputError, MapFormatError
from dicpp.world.downsampling import downsample_labels
from dicpp.world.environment import Division, Environment, Zone
from dicpp.world.validate import validate as _validate

__all__ = ["ZoneLabels", "assemble", "check_load_args", "prefixed"]


def check_load_args(downsample: Any, unreachable: Any) -> None:
    """Refuse ``downsample`` or ``unreachable`` values that `dicpp.world.load` does not know."""
    if not (isinstance(downsample, bool) or (isinstance(downsample, str) and downsample == "auto")):
        raise InputError(f"downsample must be 'auto', True or False, got {downsample!r}")
    if unreachable not in (None, "error", "obstacle"):
        raise InputError(f"unreachable must be None, 'error' or 'obstacle', got {unreachable!r}")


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
    downsampled: bool,
    validate: bool,
    unreachable: str = "error",
) -> Environment:
    """Build the `Environment` (and validate it); errors name ``where`` first.

    Raises
    ------
    DicppError
        The subclass the model or `dicpp.world.validate` raised, prefixed with ``where``.
    """
    try:
        division = None if zones is None else zones.division(downsampled)
        env = Environment(occ, heights_m, cell_m=cell_m, depot=depot, name=name, division=division)
        if validate:
            env = _validate(env, unreachable=unreachable)
    except DicppError as e:
        raise prefixed(e, where) from None
    return env
