"""The thesis's environments A, B and C, shipped as map folders built from descriptions.

Each built-in map has a readable description ``data/<name>.yaml`` (boxes, courtyard
rings and sheds; see `dicpp.world.buildings`) and a generated map folder
``data/<name>/`` (``h0.png`` ... ``h5.png`` and ``map.yaml``, plus ``zones.png`` when
a zone is not a rectangle). `load_builtin` reads the folder; `build_builtin`
rebuilds the environment from the description; `check_builtin` says how the two
differ, which is how the tests prove the shipped folders are reproducible.

* A: 60 x 70, a village; west half type 1, east half (barns, carports, a market
  hall) type 2, split at column 35.
* B: 80 x 70, an institutional complex with courtyards; north half (rows 0..39,
  canopies, covered walkways, arcades) type 2, south half type 1.
* C: 63 x 71, a campus split by the diagonal from the depot corner, so both zones
  touch the depot (thesis section 5.3.3).

All three carry the same illustrative geodetic origin (``geo`` in their
descriptions): the top-left corner in the meadows of Parco Lambro, Milan, near the
Leonardo campus of Politecnico di Milano where the thesis was written, so their
tours can be exported as missions (`dicpp.io.missions`) out of the box.

Examples
--------
>>> env = load_builtin("A")
>>> env.shape, env.heights_m.tolist(), env.depot
((60, 70), [0.0, 2.0, 4.0, 6.0, 8.0, 10.0], (0, 0))
>>> [(z.name, z.type) for z in env.zones()]
[('west', 1), ('east', 2)]
>>> env.geo
GeoOrigin(lat=45.499, lon=9.2435, alt_amsl=120.0, yaw_deg=0.0)
"""

from __future__ import annotations

import tempfile
from functools import cache
from pathlib import Path

import yaml

from dicpp.errors import DicppError, MapFormatError
from dicpp.world import mapfolder
from dicpp.world.buildings import build_environment, description_geo, read_description
from dicpp.world.compare import environment_differences
from dicpp.world.environment import Environment

__all__ = [
    "BUILTIN_NAMES",
    "data_dir",
    "description_path",
    "map_folder",
    "load_builtin",
    "build_builtin",
    "write_builtin",
    "check_builtin",
    "environment_differences",
]

BUILTIN_NAMES: tuple[str, ...] = ("A", "B", "C")


def data_dir() -> Path:
    """The folder holding the descriptions and map folders of the built-in maps."""
    return Path(__file__).resolve().parent / "data"


def _checked(name: str) -> str:
    if name not in BUILTIN_NAMES:
        raise MapFormatError(
            f"unknown built-in map {name!r}; the built-in maps are {', '.join(BUILTIN_NAMES)}"
        )
    return name


def description_path(name: str) -> Path:
    """``data/<name>.yaml``, the description the map is generated from."""
    return data_dir() / f"{_checked(name)}.yaml"


def map_folder(name: str) -> Path:
    """``data/<name>/``, the shipped map folder."""
    return data_dir() / _checked(name)


@cache
def load_builtin(name: str) -> Environment:
    """Load a built-in environment from its shipped map folder (validated).

    The result is cached; an `Environment` is immutable, so sharing it is safe.

    Raises
    ------
    MapFormatError
        ``name`` is not one of `BUILTIN_NAMES`, or the shipped folder is damaged.
    """
    return mapfolder.load(map_folder(name))


def build_builtin(name: str) -> Environment:
    """Build a built-in environment from its description (validated), not from the folder."""
    path = description_path(name)
    return build_environment(read_description(path), geo=description_geo(path))


def write_builtin(name: str, folder: str | Path | None = None) -> Path:
    """Regenerate a built-in map folder from its description; return the folder written.

    ``folder`` defaults to the shipped ``data/<name>/`` (replaced atomically).
    """
    env = build_builtin(name)
    out = Path(folder) if folder is not None else map_folder(name)
    mapfolder.save(env, out)
    if folder is None:
        load_builtin.cache_clear()
    return out


def check_builtin(name: str) -> list[str]:
    """How the shipped ``data/<name>/`` differs from what its description generates.

    Compares the file names, the parsed ``map.yaml`` and the decoded grids and zones
    (not the PNG bytes, which depend on the Pillow version). Empty means up to date.
    """
    folder = map_folder(name)
    built = build_builtin(name)
    if not (folder / "map.yaml").is_file():
        return [f"{folder}: missing (run `python -m dicpp.world build`)"]
    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp) / name
        mapfolder.save(built, fresh)
        want = sorted(p.name for p in fresh.iterdir())
        fresh_yaml = yaml.safe_load((fresh / "map.yaml").read_text(encoding="utf-8"))
    have = sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
    out: list[str] = []
    if have != want:
        out.append(f"{folder}: files {have} but the description gives {want}")
    shipped_yaml = yaml.safe_load((folder / "map.yaml").read_text(encoding="utf-8"))
    if shipped_yaml != fresh_yaml:
        keys = sorted(
            k
            for k in set(shipped_yaml) | set(fresh_yaml)
            if shipped_yaml.get(k) != fresh_yaml.get(k)
        )
        out.append(f"{folder / 'map.yaml'}: fields {keys} differ from the description's")
    try:
        shipped = mapfolder.load(folder, validate=False)
    except DicppError as e:
        return [*out, str(e)]
    out.extend(f"{folder}: {d}" for d in environment_differences(shipped, built))
    return out
