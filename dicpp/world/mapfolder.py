"""Reading and writing environments: map folders, ``.npz`` voxel arrays, block downsampling.

A *map folder* holds one image per level, ``h0.png`` ... ``hN.png`` (row 0 = top row
of the image; black = obstacle), and a ``map.yaml``::

    name: A                 # optional, default: the folder's name
    heights_m: [0, 2, 4, 6, 8, 10]
    cell_m: 2
    depot: [0, 0]           # [row, col] of a free ground cell
    unreachable: error      # optional: error (default) | obstacle
    downsample:             # optional; or `false` to never downsample this map
      rule: majority        # majority (thesis 5.1) | any
      factor: 10
      max_size: 100         # downsample when either side is larger than this
    zones:                  # optional: a list of rectangles (0-based, half-open) ...
      - {name: left, type: 1, rows: [0, 60], cols: [0, 35]}
      - {name: right, type: 2, rows: [0, 60], cols: [35, 70]}
    # ... or a label image: zones: zones.png, types: {0: 1, 1: 2}, names: {0: left}
    # (zones ordered by label value; a label without a name is called zone<label>)

Images may be 8-bit grey, grey+alpha, RGB, RGBA, palette or 1-bit PNGs. A pixel is
an obstacle when its luminance (ITU-R 601-2 luma, as Pillow's ``convert("L")``
computes it; alpha is ignored) is below 128, i.e. the threshold is at 50 %. In a
label image the label of a pixel is its grey value, or its index for a palette
image. Zone rectangles and label images are given at the resolution of the level
images; downsampling applies to both.

Every error on bad input is a `dicpp.errors.DicppError` subclass whose one-line
message starts with the file at fault.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 3, 4), bool), [0, 2], name="tiny")
>>> folder = pathlib.Path(tempfile.mkdtemp()) / "tiny"
>>> save(env, folder)
>>> environment_equal(load(folder), env)
True
"""

from __future__ import annotations

import math
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from PIL import Image, UnidentifiedImageError

from dicpp._atomic import atomic_file
from dicpp.errors import (
    DepotError,
    DicppError,
    InputError,
    LevelShapeError,
    MapFormatError,
    ZoneCoverageError,
    ZoneOverlapError,
)
from dicpp.world.environment import Division, Environment, Zone
from dicpp.world.validate import validate as _validate

__all__ = ["load", "save", "save_npz", "downsample", "environment_equal"]

Rule = Literal["majority", "any"]
_RULES = ("majority", "any")
_LEVEL_RE = re.compile(r"h(\d+)\.png")
_YAML_KEYS = {
    "name",
    "description",
    "heights_m",
    "cell_m",
    "depot",
    "unreachable",
    "downsample",
    "zones",
    "types",
    "names",
}
_DEFAULT_MAX_SIZE = 100
_DEFAULT_FACTOR = 10
# Image modes read as 8-bit luminance; 16-bit and float images are refused rather
# than guessed at, since their "50 %" depends on a range the file does not state.
_LEVEL_MODES = ("1", "L", "LA", "P", "PA", "RGB", "RGBA")
_LABEL_MODES = ("1", "L", "P")


# --------------------------------------------------------------------------- downsampling
def _block_sums(a: np.ndarray, factor: int) -> np.ndarray:
    """Sum of ``a`` over factor x factor blocks of its last two axes (ragged edges padded)."""
    r, c = a.shape[-2:]
    rb, cb = -(-r // factor), -(-c // factor)
    pad = [(0, 0)] * (a.ndim - 2) + [(0, rb * factor - r), (0, cb * factor - c)]
    p = np.pad(a.astype(np.int64), pad)
    p = p.reshape(*a.shape[:-2], rb, factor, cb, factor)
    return p.sum(axis=(-3, -1))


def _check_factor(factor: Any) -> int:
    if isinstance(factor, bool) or not isinstance(factor, int | np.integer) or factor < 1:
        raise InputError(f"factor must be a positive integer, got {factor!r}")
    return int(factor)


def downsample(occ: np.ndarray, factor: int = 10, rule: Rule = "majority") -> np.ndarray:
    """Reduce occupancy grids by ``factor`` x ``factor`` blocks.

    Parameters
    ----------
    occ : ndarray of bool, shape (K, R, C) or (R, C)
        True = obstacle.
    factor : int
        Block side in cells (the thesis's scale 0.1 is ``factor=10``).
    rule : {"majority", "any"}
        ``"majority"`` (thesis section 5.1): a block is an obstacle when it has more
        obstacle cells than free cells (a tie is free). ``"any"``: a block with any
        obstacle cell is an obstacle, which keeps the thin walls of floor plans that
        majority voting erases.

    Returns
    -------
    ndarray of bool, shape (K, ceil(R / factor), ceil(C / factor)) or the 2-D analogue.
    Blocks cut by the right or bottom edge vote over the cells they contain.

    Examples
    --------
    >>> a = np.zeros((10, 10), bool); a[:, 4] = True      # a 1-cell wall
    >>> downsample(a, 10, "majority").tolist(), downsample(a, 10, "any").tolist()
    ([[False]], [[True]])
    """
    factor = _check_factor(factor)
    if rule not in _RULES:
        raise InputError(f"rule must be 'majority' or 'any', got {rule!r}")
    occ = np.asarray(occ, dtype=bool)
    if occ.ndim not in (2, 3):
        raise InputError(f"occ must be (K, R, C) or (R, C), got shape {occ.shape}")
    obst = _block_sums(occ, factor)
    if rule == "any":
        return obst > 0
    cells = _block_sums(np.ones(occ.shape[-2:], dtype=bool), factor)
    return 2 * obst > cells


_downsample = downsample  # `load` has a parameter of the same name


def downsample_labels(labels: np.ndarray, factor: int = 10) -> np.ndarray:
    """Reduce a (R, C) integer label image by the most frequent label of every block.

    Ties go to the smallest label, so the result does not depend on the order of
    the cells; blocks cut by the edges vote over the cells they contain.

    Examples
    --------
    >>> lab = np.array([[0, 0, 1], [1, 1, 1]])
    >>> downsample_labels(lab, 2).tolist()
    [[0, 1]]
    """
    factor = _check_factor(factor)
    labels = np.asarray(labels)
    if labels.ndim != 2:
        raise InputError(f"labels must be 2-D, got shape {labels.shape}")
    values = np.unique(labels)
    counts = np.stack([_block_sums(labels == v, factor) for v in values])
    return values[np.argmax(counts, axis=0)]


# --------------------------------------------------------------------------- comparison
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


# --------------------------------------------------------------------------- loading
def _prefixed(err: DicppError, where: Path | str) -> DicppError:
    """The same kind of error with the file in front, unless it already starts with it."""
    msg = str(err)
    if msg.startswith(str(where)):
        return err
    return type(err)(f"{where}: {msg}")


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _read_image(path: Path, modes: tuple[str, ...], what: str) -> Image.Image:
    try:
        with Image.open(path) as im:
            im.load()
    except FileNotFoundError:
        raise MapFormatError(f"{path}: {what} image not found") from None
    except (UnidentifiedImageError, OSError, ValueError) as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise MapFormatError(f"{path}: cannot read the {what} image ({first})") from None
    if im.mode not in modes:
        raise MapFormatError(
            f"{path}: unsupported image mode {im.mode!r} for a {what} image "
            f"(expected one of {', '.join(modes)})"
        )
    return im


def read_level_image(path: Path | str) -> np.ndarray:
    """(R, C) bool occupancy of one level image: luminance < 128 is an obstacle.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "h0.png"
    >>> Image.fromarray(np.array([[0, 127, 128, 255]], np.uint8)).save(p)
    >>> read_level_image(p).tolist()
    [[True, True, False, False]]
    """
    path = Path(path)
    im = _read_image(path, _LEVEL_MODES, "level")
    return np.asarray(im.convert("L")) < 128


def read_label_image(path: Path | str) -> np.ndarray:
    """(R, C) int labels of a zone label image: grey value, or palette index.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "zones.png"
    >>> Image.fromarray(np.array([[0, 7]], np.uint8)).save(p)
    >>> read_label_image(p).tolist()
    [[0, 7]]
    """
    path = Path(path)
    im = _read_image(path, _LABEL_MODES, "zone label")
    if im.mode == "1":
        im = im.convert("L")
    return np.asarray(im).astype(np.int64)


def _read_yaml(path: Path) -> dict:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MapFormatError(f"{path}: map.yaml not found (a map folder needs one)") from None
    except (OSError, UnicodeDecodeError) as e:
        raise MapFormatError(f"{path}: cannot read the file ({e})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1} column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise MapFormatError(f"{path}: invalid YAML{where}: {problem}") from None
    if not isinstance(data, dict):
        raise MapFormatError(
            f"{path}: expected a mapping of fields (heights_m, cell_m, depot, ...), "
            f"got {type(data).__name__}"
        )
    unknown = sorted(str(k) for k in data if k not in _YAML_KEYS)
    if unknown:
        raise MapFormatError(
            f"{path}: unknown field {unknown[0]!r}; known fields are {sorted(_YAML_KEYS)}"
        )
    return data


def _require(data: dict, key: str, path: Path) -> Any:
    if key not in data or data[key] is None:
        raise MapFormatError(f"{path}: missing field {key!r}")
    return data[key]


def _parse_heights(v: Any, path: Path) -> list[float]:
    if not isinstance(v, list) or not v:
        raise MapFormatError(f"{path}: heights_m: expected a list of heights in metres, got {v!r}")
    for n, h in enumerate(v):
        if not _is_number(h) or not math.isfinite(h):
            raise MapFormatError(f"{path}: heights_m[{n}]: expected a number, got {h!r}")
    return [float(h) for h in v]


def _parse_depot(v: Any, path: Path) -> tuple[int, int]:
    if not (isinstance(v, list) and len(v) == 2 and all(_is_int(x) for x in v)):
        raise MapFormatError(f"{path}: depot: expected [row, col] as two integers, got {v!r}")
    return int(v[0]), int(v[1])


def _parse_range(v: Any, n: int, field: str, path: Path) -> tuple[int, int]:
    if not (isinstance(v, list) and len(v) == 2 and all(_is_int(x) for x in v)):
        raise MapFormatError(f"{path}: {field}: expected [start, stop] as two integers, got {v!r}")
    a, b = int(v[0]), int(v[1])
    if not 0 <= a < b <= n:
        raise MapFormatError(
            f"{path}: {field}: [{a}, {b}] is not a non-empty half-open range inside 0..{n}"
        )
    return a, b


def _parse_zone_type(v: Any, field: str, path: Path) -> int:
    if not _is_int(v) or v not in (1, 2):
        raise MapFormatError(f"{path}: {field}: zone type must be 1 or 2, got {v!r}")
    return int(v)


def _rect_zones(spec: list, shape: tuple[int, int], path: Path):
    """(labels, types, names) from a list of rectangles; overlaps and gaps checked here."""
    r, c = shape
    labels = np.full(shape, -1, dtype=np.int64)
    types, names = [], []
    for n, z in enumerate(spec):
        f = f"zones[{n}]"
        if not isinstance(z, dict):
            raise MapFormatError(f"{path}: {f}: expected {{name, type, rows, cols}}, got {z!r}")
        extra = sorted(str(k) for k in z if k not in ("name", "type", "rows", "cols"))
        if extra:
            raise MapFormatError(f"{path}: {f}: unknown field {extra[0]!r}")
        for key in ("name", "type", "rows", "cols"):
            if key not in z:
                raise MapFormatError(f"{path}: {f}: missing field {key!r}")
        name = z["name"]
        if not isinstance(name, str | int) or isinstance(name, bool) or str(name) == "":
            raise MapFormatError(f"{path}: {f}.name: expected a non-empty name, got {name!r}")
        t = _parse_zone_type(z["type"], f"{f}.type", path)
        i0, i1 = _parse_range(z["rows"], r, f"{f}.rows", path)
        j0, j1 = _parse_range(z["cols"], c, f"{f}.cols", path)
        block = labels[i0:i1, j0:j1]
        if (block >= 0).any():
            bi, bj = (int(x) for x in np.argwhere(block >= 0)[0])
            other = names[block[bi, bj]]
            raise ZoneOverlapError(
                f"{path}: zones: {other!r} and {str(name)!r} overlap at cell "
                f"({i0 + bi}, {j0 + bj}) ({int((block >= 0).sum())} shared cells)"
            )
        block[...] = n
        types.append(t)
        names.append(str(name))
    return labels, types, names


def _label_key(k: Any, field: str, path: Path) -> int:
    if _is_int(k):
        return int(k)
    if isinstance(k, str) and k.strip().isdigit():
        return int(k)
    raise MapFormatError(f"{path}: {field}: label values must be integers, got {k!r}")


def _image_zones(data: dict, folder: Path, yaml_path: Path):
    """(labels, types, names) from a label image; labels renumbered 0..n-1 by value."""
    img_path = folder / data["zones"]
    lab = read_label_image(img_path)
    types_spec = _require(data, "types", yaml_path)
    if not isinstance(types_spec, dict) or not types_spec:
        raise MapFormatError(
            f"{yaml_path}: types: expected a mapping from label value to zone type, "
            f"got {types_spec!r}"
        )
    types = {
        _label_key(k, "types", yaml_path): _parse_zone_type(v, f"types[{k}]", yaml_path)
        for k, v in types_spec.items()
    }
    names_spec = data.get("names") or {}
    if not isinstance(names_spec, dict):
        raise MapFormatError(
            f"{yaml_path}: names: expected a mapping from label value to name, got {names_spec!r}"
        )
    names = {}
    for k, v in names_spec.items():
        key = _label_key(k, "names", yaml_path)
        if key not in types:
            raise MapFormatError(f"{yaml_path}: names: label {key} has no entry in types")
        if not isinstance(v, str | int) or isinstance(v, bool) or str(v) == "":
            raise MapFormatError(f"{yaml_path}: names[{key}]: expected a non-empty name, got {v!r}")
        names[key] = str(v)
    present = [int(v) for v in np.unique(lab)]
    missing = [v for v in present if v not in types]
    if missing:
        i, j = (int(x) for x in np.argwhere(lab == missing[0])[0])
        raise MapFormatError(
            f"{yaml_path}: types: label {missing[0]} of {img_path.name} (e.g. at pixel "
            f"({i}, {j})) has no zone type; add it to types"
        )
    absent = sorted(set(types) - set(present))
    if absent:
        raise MapFormatError(
            f"{yaml_path}: types: label {absent[0]} does not occur in {img_path.name}"
        )
    order = sorted(types)
    dense = np.searchsorted(np.array(order), lab)
    return (
        dense,
        [types[v] for v in order],
        [names.get(v, f"zone{v}") for v in order],
        img_path,
    )


def _parse_zones(data: dict, folder: Path, yaml_path: Path, shape: tuple[int, int]):
    """(labels, types, names) of the zones at image resolution, or (None, [], [])."""
    zones = data.get("zones")
    if zones is None or isinstance(zones, list):
        for key in ("types", "names"):
            if key in data:
                raise MapFormatError(f"{yaml_path}: {key}: only allowed with a zones label image")
    if zones is None:
        return None, [], []
    if isinstance(zones, list):
        labels, types, names = _rect_zones(zones, shape, yaml_path)
        gap = np.argwhere(labels < 0)
        if gap.size:
            i, j = (int(v) for v in gap[0])
            raise ZoneCoverageError(
                f"{yaml_path}: zones: cell ({i}, {j}) belongs to no zone ({len(gap)} cells "
                "uncovered); the zones must cover the whole map"
            )
        return labels, types, names
    if isinstance(zones, str) and zones:
        labels, types, names, img_path = _image_zones(data, folder, yaml_path)
        if labels.shape != shape:
            raise LevelShapeError(
                f"{img_path}: label image is {labels.shape[1]}x{labels.shape[0]} pixels "
                f"but h0.png is {shape[1]}x{shape[0]}"
            )
        return labels, types, names
    raise MapFormatError(
        f"{yaml_path}: zones: expected a list of rectangles or a label image file name, "
        f"got {zones!r}"
    )


def _downsample_settings(data: dict, path: Path, mode, rule, max_size, factor):
    """(enabled-or-auto, rule, max_size, factor): arguments win over map.yaml over defaults."""
    spec = data.get("downsample")
    file_mode: bool | str = "auto"
    file_opts: dict = {}
    if spec is False or spec is True:
        file_mode = spec
    elif isinstance(spec, dict):
        file_opts = spec
        extra = sorted(str(k) for k in spec if k not in ("rule", "factor", "max_size"))
        if extra:
            raise MapFormatError(f"{path}: downsample: unknown field {extra[0]!r}")
    elif spec is not None:
        raise MapFormatError(
            f"{path}: downsample: expected false or {{rule, factor, max_size}}, got {spec!r}"
        )
    r = rule if rule is not None else file_opts.get("rule", "majority")
    if r not in _RULES:
        raise MapFormatError(f"{path}: downsample.rule: must be majority or any, got {r!r}")
    m = max_size if max_size is not None else file_opts.get("max_size", _DEFAULT_MAX_SIZE)
    f = factor if factor is not None else file_opts.get("factor", _DEFAULT_FACTOR)
    for key, val, low in (("max_size", m, 0), ("factor", f, 1)):
        if not _is_int(val) or val < low:
            raise MapFormatError(
                f"{path}: downsample.{key}: expected an integer >= {low}, got {val!r}"
            )
    return (file_mode if mode == "auto" else mode), r, m, f


def _check_args(downsample, unreachable) -> None:
    if not (isinstance(downsample, bool) or (isinstance(downsample, str) and downsample == "auto")):
        raise InputError(f"downsample must be 'auto', True or False, got {downsample!r}")
    if unreachable not in (None, "error", "obstacle"):
        raise InputError(f"unreachable must be None, 'error' or 'obstacle', got {unreachable!r}")


def load(
    path: str | os.PathLike,
    *,
    validate: bool = True,
    unreachable: Literal["error", "obstacle"] | None = None,
    downsample: bool | Literal["auto"] = "auto",
    rule: Rule | None = None,
    max_size: int | None = None,
    factor: int | None = None,
) -> Environment:
    """Load an environment from a map folder (with ``map.yaml``) or a ``.npz`` file.

    Parameters
    ----------
    path : path-like
        A map folder, its ``map.yaml``, or a ``.npz`` written by `save_npz`.
    validate : bool
        Run `dicpp.world.validate` (zone types, reachability, visibility).
    unreachable : {"error", "obstacle"}, optional
        Free voxels the UAV cannot reach from the depot: raise (``"error"``) or turn
        them into obstacles. None takes ``unreachable:`` of map.yaml, else "error".
    downsample : "auto", True or False
        "auto": downsample when either side exceeds ``max_size`` (unless map.yaml
        says ``downsample: false``); True/False: always / never. A ``.npz`` holds
        exact voxel arrays and is downsampled only when ``downsample=True``.
    rule : {"majority", "any"}, optional
        Block vote (see `downsample`); None takes map.yaml's, else "majority".
    max_size, factor : int, optional
        Size threshold and block side; None takes map.yaml's, else 100 and 10.

    Returns
    -------
    Environment
        The depot is scaled with the grid (row // factor, col // factor).

    Raises
    ------
    DicppError
        A subclass per kind of bad input; the message starts with the file at fault.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "m.npz"
    >>> save_npz(Environment(np.zeros((2, 4, 4), bool), [0, 2], name="m"), p)
    >>> load(p).shape
    (4, 4)
    """
    _check_args(downsample, unreachable)
    p = Path(path)
    if p.suffix.lower() == ".npz":
        return _load_npz(p, validate, unreachable, downsample, rule, max_size, factor)
    folder = p.parent if p.name == "map.yaml" else p
    yaml_path = folder / "map.yaml"
    if not folder.is_dir():
        raise MapFormatError(f"{folder}: not a map folder (holding map.yaml) or an .npz file")
    data = _read_yaml(yaml_path)

    heights = _parse_heights(_require(data, "heights_m", yaml_path), yaml_path)
    cell_m = _require(data, "cell_m", yaml_path)
    if not _is_number(cell_m):
        raise MapFormatError(f"{yaml_path}: cell_m: expected a number of metres, got {cell_m!r}")
    depot = _parse_depot(_require(data, "depot", yaml_path), yaml_path)
    name = data.get("name", folder.name)
    if not isinstance(name, str | int) or isinstance(name, bool) or str(name) == "":
        raise MapFormatError(f"{yaml_path}: name: expected a non-empty string, got {name!r}")
    name = str(name)
    if "description" in data and not isinstance(data["description"], str | None):
        raise MapFormatError(f"{yaml_path}: description: expected text")
    file_unreach = data.get("unreachable", "error")
    if file_unreach not in ("error", "obstacle"):
        raise MapFormatError(
            f"{yaml_path}: unreachable: must be error or obstacle, got {file_unreach!r}"
        )
    unreach = unreachable if unreachable is not None else file_unreach
    ds_mode, ds_rule, ds_max, ds_factor = _downsample_settings(
        data, yaml_path, downsample, rule, max_size, factor
    )

    # Levels: exactly h0..h{K-1}; any other hN.png is a mistake worth stopping for.
    n_levels = len(heights)
    level_paths = [folder / f"h{k}.png" for k in range(n_levels)]
    for lp in level_paths:
        if not lp.is_file():
            raise MapFormatError(
                f"{lp}: missing level image (heights_m lists {n_levels} levels, "
                f"so h0.png..h{n_levels - 1}.png are needed)"
            )
    expected = {lp.name for lp in level_paths}
    extra = sorted(
        (f for f in os.listdir(folder) if _LEVEL_RE.fullmatch(f) and f not in expected),
        key=lambda f: (len(f), f),
    )
    if extra:
        raise MapFormatError(
            f"{folder / extra[0]}: extra level image; heights_m lists {n_levels} levels "
            f"(h0.png..h{n_levels - 1}.png)"
        )
    levels = [read_level_image(lp) for lp in level_paths]
    for lp, a in zip(level_paths, levels, strict=True):
        if a.shape != levels[0].shape:
            raise LevelShapeError(
                f"{lp}: image is {a.shape[1]}x{a.shape[0]} pixels (width x height) but "
                f"h0.png is {levels[0].shape[1]}x{levels[0].shape[0]}"
            )
    occ = np.stack(levels)
    shape = occ.shape[1:]

    labels, ztypes, znames = _parse_zones(data, folder, yaml_path, shape)

    # Checked at image resolution, so the message speaks of the coordinates in the file.
    if not (0 <= depot[0] < shape[0] and 0 <= depot[1] < shape[1]):
        raise DepotError(
            f"{yaml_path}: depot: ({depot[0]}, {depot[1]}) is outside the {shape[0]}x{shape[1]} map"
        )
    do = ds_mode is True or (ds_mode == "auto" and max(shape) > ds_max)
    if do:
        occ = _downsample(occ, ds_factor, ds_rule)
        if labels is not None:
            labels = downsample_labels(labels, ds_factor)
        file_depot = depot
        depot = (depot[0] // ds_factor, depot[1] // ds_factor)
        if occ[0, depot[0], depot[1]]:
            raise DepotError(
                f"{yaml_path}: depot: ({file_depot[0]}, {file_depot[1]}) falls in block "
                f"{depot} of the map downsampled by {ds_factor} ({ds_rule} rule), which is "
                "an obstacle; move the depot or change `downsample`"
            )
    try:
        division = None
        if labels is not None:
            division = _division(labels, ztypes, znames, do)
        env = Environment(occ, heights, cell_m=cell_m, depot=depot, name=name, division=division)
    except DicppError as e:
        raise _prefixed(e, yaml_path) from None
    if validate:
        try:
            env = _validate(env, unreachable=unreach)
        except DicppError as e:
            raise _prefixed(e, yaml_path) from None
    return env


def _division(labels: np.ndarray, types: list[int], names: list[str], downsampled: bool):
    zones = []
    for n, (t, nm) in enumerate(zip(types, names, strict=True)):
        mask = labels == n
        if not mask.any():
            why = " after downsampling" if downsampled else ""
            raise MapFormatError(f"zones: zone {nm!r} has no cells{why}")
        zones.append(Zone(nm, t, mask))
    return Division(tuple(zones))


# --------------------------------------------------------------------------- npz
_NPZ_KEYS = ("occ", "heights_m", "cell_m", "depot", "name")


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
    >>> save_npz(env, p); environment_equal(load(p), env)
    True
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


def _load_npz(path, validate, unreachable, downsample_mode, rule, max_size, factor):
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
    zkeys = [k for k in ("zone_labels", "zone_types", "zone_names") if k in arrays]
    if zkeys and len(zkeys) != 3:
        raise MapFormatError(
            f"{path}: zone_labels, zone_types and zone_names must all be present, found {zkeys}"
        )
    try:
        occ = arrays["occ"]
        if occ.dtype != bool:
            raise MapFormatError(f"occ: expected a bool array, got dtype {occ.dtype}")
        depot = arrays["depot"]
        if depot.shape != (2,) or not np.issubdtype(depot.dtype, np.integer):
            raise MapFormatError(f"depot: expected two integers, got {depot.tolist()!r}")
        depot = (int(depot[0]), int(depot[1]))
        labels = None
        if zkeys:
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
        if downsample_mode is True:
            r = rule if rule is not None else "majority"
            f = factor if factor is not None else _DEFAULT_FACTOR
            shape = occ.shape[1:]
            occ = _downsample(occ, f, r)
            if labels is not None:
                labels = downsample_labels(labels, f)
            if not (0 <= depot[0] < shape[0] and 0 <= depot[1] < shape[1]):
                raise DepotError(
                    f"depot: ({depot[0]}, {depot[1]}) is outside the {shape[0]}x{shape[1]} map"
                )
            depot = (depot[0] // f, depot[1] // f)
        division = None
        if labels is not None:
            division = _division(labels, types, names, downsample_mode is True)
        env = Environment(
            occ,
            arrays["heights_m"],
            cell_m=float(arrays["cell_m"]),
            depot=depot,
            name=str(arrays["name"]),
            division=division,
        )
        if validate:
            env = _validate(env, unreachable=unreachable or "error")
    except DicppError as e:
        raise _prefixed(e, path) from None
    return env


# --------------------------------------------------------------------------- saving
def _is_rectangle(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    rows = np.nonzero(mask.any(axis=1))[0]
    cols = np.nonzero(mask.any(axis=0))[0]
    i0, i1, j0, j1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    if mask[i0:i1, j0:j1].all():
        return i0, i1, j0, j1
    return None


def _map_yaml(env: Environment, zones_png: bool) -> dict:
    data: dict[str, Any] = {
        "name": env.name,
        "heights_m": [_plain(h) for h in env.heights_m],
        "cell_m": _plain(env.cell_m),
        "depot": [int(env.depot[0]), int(env.depot[1])],
    }
    # A saved map is final: reading it back must not shrink it again.
    if max(env.shape) > _DEFAULT_MAX_SIZE:
        data["downsample"] = False
    if env.division is None:
        return data
    if zones_png:
        data["zones"] = "zones.png"
        data["types"] = {n: int(z.type) for n, z in enumerate(env.division)}
        data["names"] = {n: z.name for n, z in enumerate(env.division)}
    else:
        data["zones"] = []
        for z in env.division:
            i0, i1, j0, j1 = _is_rectangle(z.mask)
            data["zones"].append(
                {"name": z.name, "type": int(z.type), "rows": [i0, i1], "cols": [j0, j1]}
            )
    return data


def _plain(x: float) -> int | float:
    """An int when the value is integral, so map.yaml reads ``2`` rather than ``2.0``."""
    x = float(x)
    return int(x) if x.is_integer() and abs(x) < 2**53 else x


_MAP_FILE_RE = re.compile(r"(map\.yaml|zones\.png|h\d+\.png)")


def save(env: Environment, folder: str | os.PathLike) -> None:
    """Write ``env`` as a map folder (``h0.png`` ... and ``map.yaml``), atomically.

    Levels are 8-bit grey PNGs, black = obstacle, white = free. Zones are written as
    a list of rectangles when every zone is a rectangle, else as a ``zones.png``
    label image (grey value = zone index) with ``types`` and ``names``.

    The map is written into a temporary sibling folder which is then renamed into
    place; an existing map folder is swapped out and removed only after that, so a
    failed save leaves the old map (or nothing) but never a half-written one. An
    existing folder holding files that are not part of a map is left untouched and
    an error is raised, so a mistyped path cannot wipe unrelated files.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp()) / "m"
    >>> save(Environment(np.zeros((2, 3, 3), bool), [0, 2]), folder)
    >>> sorted(p.name for p in folder.iterdir())
    ['h0.png', 'h1.png', 'map.yaml']
    """
    folder = Path(folder)
    if folder.exists():
        if not folder.is_dir():
            raise MapFormatError(f"{folder}: exists and is not a folder; refusing to replace it")
        foreign = sorted(f for f in os.listdir(folder) if not _MAP_FILE_RE.fullmatch(f))
        if foreign:
            raise MapFormatError(
                f"{folder}: holds {foreign[0]!r}, which is not part of a map folder; "
                "refusing to replace it"
            )
    rects = env.division is not None and all(
        _is_rectangle(z.mask) is not None for z in env.division
    )
    zones_png = env.division is not None and not rects
    if zones_png and len(env.division) > 256:
        raise MapFormatError(
            f"{folder}: {len(env.division)} non-rectangular zones do not fit an 8-bit "
            "label image (at most 256)"
        )
    parent = folder.parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=parent, prefix=f".{folder.name}.", suffix=".tmp"))
    old: Path | None = None
    try:
        for k in range(env.n_levels):
            img = np.where(env.occ[k], 0, 255).astype(np.uint8)
            Image.fromarray(img).save(tmp / f"h{k}.png")
        if zones_png:
            lab = env.division.labels().astype(np.uint8)
            Image.fromarray(lab).save(tmp / "zones.png")
        text = yaml.safe_dump(_map_yaml(env, zones_png), sort_keys=False, default_flow_style=None)
        (tmp / "map.yaml").write_text(text, encoding="utf-8")
        if folder.exists():
            old = Path(tempfile.mkdtemp(dir=parent, prefix=f".{folder.name}.", suffix=".old"))
            os.replace(folder, old / "map")
            try:
                os.replace(tmp, folder)
            except BaseException:
                os.replace(old / "map", folder)
                raise
        else:
            os.replace(tmp, folder)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
