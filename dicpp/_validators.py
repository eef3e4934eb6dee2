"""Shared argument checks: one wording for the same mistake wherever it is made.

Each check returns the value in its canonical type or raises an `InputError`
subclass (chosen by the caller, so a configuration field raises `ConfigError` and a
planner argument `PlanInputError`) whose message starts with the field's name.

Examples
--------
>>> check_alpha(60)
60.0
>>> check_level(6, 6)
Traceback (most recent call last):
...
dicpp.errors.InputError: level: must be a flight level 1..5, got 6
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from dicpp.errors import InputError


def check_alpha(alpha_deg, field: str = "alpha_deg", error: type[InputError] = InputError) -> float:
    """``alpha_deg`` as a float in the open interval (0, 90) degrees."""
    try:
        a = float(alpha_deg)
    except (TypeError, ValueError):
        raise error(f"{field}: expected a half apex angle in degrees, got {alpha_deg!r}") from None
    if not (math.isfinite(a) and 0.0 < a < 90.0):
        raise error(f"{field}: half apex angle must be in (0, 90) degrees, got {alpha_deg}")
    return a


def check_level(
    level, n_levels: int, field: str = "level", error: type[InputError] = InputError
) -> int:
    """``level`` as an int flight level 1 .. ``n_levels`` - 1 (level 0 is the ground)."""
    if isinstance(level, bool) or not isinstance(level, int | np.integer):
        if not (isinstance(level, float) and level.is_integer()):
            raise error(f"{field}: expected a level number, got {level!r}")
    k = int(level)
    if not 1 <= k < n_levels:
        raise error(f"{field}: must be a flight level 1..{n_levels - 1}, got {level!r}")
    return k


def check_choice(value, choices: Iterable, field: str, error: type[InputError] = InputError):
    """``value`` if it is one of ``choices``, else an error listing them."""
    options = tuple(choices)
    if value not in options:
        listed = ", ".join(repr(c) for c in options)
        raise error(f"{field}: expected one of {listed}, got {value!r}")
    return value


def check_voxel(voxel, shape: tuple[int, int, int], field: str) -> tuple[int, int, int]:
    """``voxel`` as an int (k, i, j) inside a grid of ``shape`` (in-bounds only)."""
    try:
        k, i, j = (int(v) for v in np.asarray(voxel).reshape(-1))
    except (TypeError, ValueError):
        raise InputError(f"{field}: expected a voxel (k, i, j), got {voxel!r}") from None
    nk, nr, nc = shape
    if not (0 <= k < nk and 0 <= i < nr and 0 <= j < nc):
        raise InputError(f"{field}: voxel ({k}, {i}, {j}) is outside the {nk}x{nr}x{nc} grid")
    return k, i, j


__all__ = ["check_alpha", "check_choice", "check_level", "check_voxel"]
