"""Map folders: reading (`load`, which also reads ``.npz`` files) and writing (`save`).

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
    # ... or `zones: auto`: the division is to be found (dicpp.planning.division)

With ``zones: auto`` the map loads undivided (``Environment.division`` is None) and
`zones_auto` says that its division is to be searched for, by
`dicpp.planning.division.search_division`; the word ``auto`` is therefore never read
as the name of a label image.

Images may be 8-bit grey, grey+alpha, RGB, RGBA, palette or 1-bit PNGs. A pixel is
an obstacle when its luminance (ITU-R 601-2 luma, as Pillow's ``convert("L")``
computes it; alpha is ignored) is below 128, i.e. the threshold is at 50 %; a 16-bit
grey PNG's pixel when it is below 32768 (50 % of 65535). In a
label image the label of a pixel is its grey value, or its index for a palette
image (see `dicpp.world.images`). Zone rectangles and label images are given at the
resolution of the level images; downsampling (`dicpp.world.downsampling`) applies
to both. The fields are checked in `dicpp.world._fields`.

Every error on bad input is a `dicpp.errors.DicppError` subclass whose one-line
message starts with the file at fault. Hostile input is refused before it costs
memory: every file must lie inside the folder (no link or ``..`` out of it), the
image headers are read first and the map is sized from them
(`dicpp.world._loading.check_memory`) before any image is decoded.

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

import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from PIL import Image

from dicpp.errors import DepotError, LevelShapeError, MapFormatError
from dicpp.world._fields import Downsampling, parse_fields, parse_zones, read_map_yaml
from dicpp.world._loading import (
    ZoneLabels,
    assemble,
    check_inside,
    check_load_args,
    check_memory,
)
from dicpp.world.compare import environment_equal
from dicpp.world.downsampling import DEFAULT_MAX_SIZE, Rule, downsample
from dicpp.world.environment import Environment
from dicpp.world.georef import geo_yaml
from dicpp.world.images import image_size, read_level_image
from dicpp.world.npz import load_npz, save_npz

# save_npz, downsample and environment_equal lived here before the loader was split by
# concept; they stay importable from this module for its callers.
__all__ = [
    "AUTO_ZONES",
    "load",
    "save",
    "save_npz",
    "downsample",
    "environment_equal",
    "zones_auto",
]

#: The value of ``zones:`` in map.yaml that asks for an automatic division.
AUTO_ZONES = "auto"

_LEVEL_RE = re.compile(r"h(\d+)\.png")
_MAP_FILE_RE = re.compile(r"(map\.yaml|zones\.png|h\d+\.png)")


# --------------------------------------------------------------------------- loading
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
        The depot is scaled with the grid (row // factor, col // factor), and so is
        the cell: a map downsampled by ``factor`` has ``cell_m`` times ``factor``
        (each of its cells is a block of ``factor`` x ``factor`` image cells).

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
    check_load_args(downsample, unreachable)
    p = Path(path)
    overrides = dict(unreachable=unreachable, downsample=downsample, rule=rule, factor=factor)
    if p.suffix.lower() == ".npz":
        return load_npz(p, validate=validate, **overrides)
    folder = p.parent if p.name == "map.yaml" else p
    return _load_folder(folder, validate, max_size=max_size, **overrides)


def _load_folder(folder: Path, validate: bool, **overrides: Any) -> Environment:
    """Fields, levels, zones, depot, downsampling, then the model (see `load`)."""
    if not folder.is_dir():
        raise MapFormatError(f"{folder}: not a map folder (holding map.yaml) or an .npz file")
    yaml_path = folder / "map.yaml"
    if yaml_path.exists():
        check_inside(folder, yaml_path, "map.yaml")
    data = read_map_yaml(yaml_path)
    if data.get("zones") == AUTO_ZONES:  # undivided here; the division is searched above
        data = {k: v for k, v in data.items() if k != "zones"}
    fields = parse_fields(data, folder.name, yaml_path, **overrides)
    level_paths = _level_paths(folder, len(fields.heights_m))
    shape = _level_shape(level_paths)
    ds = fields.downsampling
    # sized from the headers, before any image is decoded or any grid allocated
    check_memory(yaml_path, len(level_paths), shape, ds.factor if ds.applies(shape) else None)
    occ = _read_levels(level_paths, shape)
    zones = parse_zones(data, folder, yaml_path, shape)
    depot = _depot_inside(fields.depot, shape, yaml_path)
    scaled = fields.downsampling.applies(shape)
    if scaled:
        occ, zones, depot = _downsampled(occ, zones, depot, fields.downsampling, yaml_path)
    env = assemble(
        yaml_path,
        occ,
        fields.heights_m,
        cell_m=fields.cell_m,
        depot=depot,
        name=fields.name,
        zones=zones,
        factor=ds.factor if scaled else None,
        validate=validate,
        unreachable=fields.unreachable,
    )
    # the origin is the map's top-left corner, which downsampling leaves in place
    return env if fields.geo is None else env.replace(geo=fields.geo)


def zones_auto(path: str | os.PathLike) -> bool:
    """Whether the map at ``path`` says ``zones: auto`` (its division is to be found).

    ``path`` is a map folder or its ``map.yaml`` (as for `load`); a ``.npz`` file holds
    its zones, if any, as arrays, so it never asks for one.

    Raises
    ------
    MapFormatError
        When map.yaml is missing or not YAML (the message names it).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp()) / "m"
    >>> save(Environment(np.zeros((2, 3, 3), bool), [0, 2]), folder)
    >>> zones_auto(folder)
    False
    >>> data = yaml.safe_load((folder / "map.yaml").read_text())
    >>> _ = (folder / "map.yaml").write_text(yaml.safe_dump({**data, "zones": "auto"}))
    >>> zones_auto(folder), load(folder).division is None
    (True, True)
    """
    p = Path(path)
    if p.suffix.lower() == ".npz":
        return False
    folder = p.parent if p.name == "map.yaml" else p
    yaml_path = folder / "map.yaml"
    if yaml_path.exists():
        check_inside(folder, yaml_path, "map.yaml")
    return read_map_yaml(yaml_path).get("zones") == AUTO_ZONES


def _level_paths(folder: Path, n_levels: int) -> list[Path]:
    """Exactly h0.png .. h{K-1}.png, each a file inside ``folder``."""
    level_paths = [folder / f"h{k}.png" for k in range(n_levels)]
    for lp in level_paths:
        if not lp.is_file():
            raise MapFormatError(
                f"{lp}: missing level image (heights_m lists {n_levels} levels, "
                f"so h0.png..h{n_levels - 1}.png are needed)"
            )
        check_inside(folder, lp, "level image")
    _refuse_extra_levels(folder, {lp.name for lp in level_paths})
    return level_paths


def _level_shape(level_paths: list[Path]) -> tuple[int, int]:
    """The (R, C) every level image's header declares; they must all agree."""
    shapes = [image_size(lp) for lp in level_paths]
    for lp, sh in zip(level_paths, shapes, strict=True):
        if sh != shapes[0]:
            raise LevelShapeError(
                f"{lp}: image is {sh[1]}x{sh[0]} pixels (width x height) but "
                f"h0.png is {shapes[0][1]}x{shapes[0][0]}"
            )
    return shapes[0]


def _read_levels(level_paths: list[Path], shape: tuple[int, int]) -> np.ndarray:
    """(K, R, C) occupancy of the level images, filled one level at a time."""
    occ = np.empty((len(level_paths), *shape), dtype=bool)
    for k, lp in enumerate(level_paths):
        a = read_level_image(lp)
        if a.shape != shape:  # a header that lies about the size
            raise LevelShapeError(f"{lp}: decoded {a.shape} pixels, its header said {shape}")
        occ[k] = a
    return occ


def _refuse_extra_levels(folder: Path, expected: set[str]) -> None:
    """Any hN.png beyond the levels heights_m lists is a mistake worth stopping for."""
    extra = sorted(
        (f for f in os.listdir(folder) if _LEVEL_RE.fullmatch(f) and f not in expected),
        key=lambda f: (len(f), f),
    )
    if extra:
        n_levels = len(expected)
        raise MapFormatError(
            f"{folder / extra[0]}: extra level image; heights_m lists {n_levels} levels "
            f"(h0.png..h{n_levels - 1}.png)"
        )


def _depot_inside(depot: tuple[int, int], shape: tuple[int, int], path: Path) -> tuple[int, int]:
    # Checked at image resolution, so the message speaks of the coordinates in the file.
    if not (0 <= depot[0] < shape[0] and 0 <= depot[1] < shape[1]):
        raise DepotError(
            f"{path}: depot: ({depot[0]}, {depot[1]}) is outside the {shape[0]}x{shape[1]} map"
        )
    return depot


def _downsampled(
    occ: np.ndarray,
    zones: ZoneLabels | None,
    depot: tuple[int, int],
    ds: Downsampling,
    path: Path,
) -> tuple[np.ndarray, ZoneLabels | None, tuple[int, int]]:
    """(occ, zones, depot) downsampled; the depot's block must be free at the ground."""
    occ = downsample(occ, ds.factor, ds.rule)
    if zones is not None:
        zones = zones.downsampled(ds.factor)
    block = (depot[0] // ds.factor, depot[1] // ds.factor)
    if occ[0, block[0], block[1]]:
        raise DepotError(
            f"{path}: depot: ({depot[0]}, {depot[1]}) falls in block "
            f"{block} of the map downsampled by {ds.factor} ({ds.rule} rule), which is "
            "an obstacle; move the depot or change `downsample`"
        )
    return occ, zones, block


# --------------------------------------------------------------------------- saving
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
    _check_replaceable(folder)
    zones_png = _needs_label_image(env, folder)
    parent = folder.parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=parent, prefix=f".{folder.name}.", suffix=".tmp"))
    try:
        _write_map_files(env, tmp, zones_png)
        _swap_into_place(tmp, folder)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _check_replaceable(folder: Path) -> None:
    """Refuse to replace a file, or a folder holding anything that is not part of a map."""
    if not folder.exists():
        return
    if not folder.is_dir():
        raise MapFormatError(f"{folder}: exists and is not a folder; refusing to replace it")
    foreign = sorted(f for f in os.listdir(folder) if not _MAP_FILE_RE.fullmatch(f))
    if foreign:
        raise MapFormatError(
            f"{folder}: holds {foreign[0]!r}, which is not part of a map folder; "
            "refusing to replace it"
        )


def _needs_label_image(env: Environment, folder: Path) -> bool:
    """True when some zone is not a rectangle, so the zones go to ``zones.png``."""
    rects = env.division is not None and all(
        _is_rectangle(z.mask) is not None for z in env.division
    )
    zones_png = env.division is not None and not rects
    if zones_png and len(env.division) > 256:
        raise MapFormatError(
            f"{folder}: {len(env.division)} non-rectangular zones do not fit an 8-bit "
            "label image (at most 256)"
        )
    return zones_png


def _write_map_files(env: Environment, out: Path, zones_png: bool) -> None:
    for k in range(env.n_levels):
        img = np.where(env.occ[k], 0, 255).astype(np.uint8)
        Image.fromarray(img).save(out / f"h{k}.png")
    if zones_png:
        lab = env.division.labels().astype(np.uint8)
        Image.fromarray(lab).save(out / "zones.png")
    text = yaml.safe_dump(_map_yaml(env, zones_png), sort_keys=False, default_flow_style=None)
    (out / "map.yaml").write_text(text, encoding="utf-8")


def _swap_into_place(tmp: Path, folder: Path) -> None:
    """Rename ``tmp`` to ``folder``; an old ``folder`` is set aside, and put back on failure."""
    if not folder.exists():
        os.replace(tmp, folder)
        return
    old = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}.", suffix=".old"))
    try:
        os.replace(folder, old / "map")
        try:
            os.replace(tmp, folder)
        except BaseException:
            os.replace(old / "map", folder)
            raise
    finally:
        shutil.rmtree(old, ignore_errors=True)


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
    if max(env.shape) > DEFAULT_MAX_SIZE:
        data["downsample"] = False
    if env.geo is not None:
        data["geo"] = geo_yaml(env.geo)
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
