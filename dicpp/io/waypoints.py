"""Waypoints of a tour as CSV and JSON, readable by any tool without dicpp.

One row per polyline vertex, depot to depot, in flight order. Columns (CSV header,
JSON waypoint keys), in this order:

========  =====  ==============================================================
column    type   meaning
========  =====  ==============================================================
index     int    0-based position along the polyline
kind      str    ``depot`` (first and last row), ``cover`` (a covering point,
                 where the camera takes its picture) or ``via`` (a Theta* bend)
level     int    level k of the voxel (0 = ground)
row       int    grid row i of the voxel (0 = top row of the map images)
col       int    grid column j of the voxel
x, y, z   float  position in cells: x = col + 0.5, y = row + 0.5, z = z_k
x_m, y_m  float  the same in metres: x_m = x * cell_m, y_m = y * cell_m,
z_m       float  z_m = heights_m[level]
cover     int    1-based order of the covering point along the tour; empty (CSV)
                 or null (JSON) on depot and via rows
========  =====  ==============================================================

Frame: a local frame whose origin is the top-left corner of the map (the outer
corner of cell (0, 0) at the ground): x east along the columns, y south along the
rows, z up, in metres ("ENU-like"). y points south, so the frame is left-handed:
true ENU coordinates are (x_m, -y_m, z_m) about the same corner, or
(x_m, rows * cell_m - y_m, z_m) about the bottom-left corner.

Floats are written with Python's shortest round-trip representation, so reading a
file back gives the very same numbers. CSV holds only the rows; JSON is an object
``{"format": "dicpp.waypoints", "version": 1, "metadata": {...}, "waypoints": [...]}``
whose metadata records the environment name, cell_m, heights_m, map size, depot,
frame, zone, levels, cost and length (cells; length also in metres), perception
cost, number of covering points and waypoints, TSP solver, gap and optimality.
Non-finite metadata numbers are written as null so the file is strict JSON.

Examples
--------
>>> import csv, json, tempfile, pathlib
>>> import numpy as np
>>> from dicpp.world import Environment
>>> from dicpp.planning.tour import PointTable, tour_from_sequence
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
>>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
>>> [(w["kind"], w["x_m"], w["y_m"], w["z_m"], w["cover"]) for w in waypoint_rows(env, tour)]
[('depot', 1.0, 1.0, 0.0, None), ('cover', 5.0, 5.0, 2.0, 1), ('depot', 1.0, 1.0, 0.0, None)]
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_waypoints_csv(env, tour, d / "t.csv")
>>> next(csv.DictReader((d / "t.csv").read_text().splitlines()))["kind"]
'depot'
>>> write_waypoints_json(env, tour, d / "t.json")
>>> json.loads((d / "t.json").read_text())["metadata"]["n_points"]
1
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

import numpy as np

from dicpp._atomic import write_text_atomic
from dicpp.errors import TourValidationError, WaypointFileError
from dicpp.planning.tour import KIND_COVER, KIND_DEPOT, KIND_VIA, Tour
from dicpp.world.environment import Environment

__all__ = [
    "COLUMNS",
    "FRAME",
    "KIND_NAMES",
    "waypoint_rows",
    "write_waypoints_csv",
    "write_waypoints_json",
    "read_waypoints_csv",
    "read_waypoints_json",
]

COLUMNS = ("index", "kind", "level", "row", "col", "x", "y", "z", "x_m", "y_m", "z_m", "cover")
FRAME = (
    "local ENU-like frame: x east along columns, y south along rows from the top-left "
    "map corner, z up; metres"
)
FORMAT = "dicpp.waypoints"
VERSION = 1
#: The name of each `dicpp.planning.tour` kind code in the files (column ``kind``).
KIND_NAMES = {KIND_DEPOT: "depot", KIND_COVER: "cover", KIND_VIA: "via"}
_INT = ("index", "level", "row", "col")
_FLOAT = ("x", "y", "z", "x_m", "y_m", "z_m")


def waypoint_rows(env: Environment, tour: Tour) -> list[dict]:
    """One dict per polyline vertex with the keys of `COLUMNS` (see the module doc).

    Parameters
    ----------
    env : Environment
        The map the tour flies in (cell size and level heights).
    tour : Tour
        Its ``polyline`` and ``kinds`` give the rows, depot to depot.

    Returns
    -------
    list of dict
        In flight order; ``cover`` counts the covering points from 1.

    Raises
    ------
    TourValidationError
        When a vertex lies outside ``env``'s grid or has an unknown kind.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> [(w["index"], w["kind"], w["row"], w["col"], w["z"]) for w in waypoint_rows(env, tour)]
    [(0, 'depot', 0, 0, 0.0), (1, 'cover', 2, 2, 1.0), (2, 'depot', 0, 0, 0.0)]
    """
    poly = np.asarray(tour.polyline, dtype=np.int64).reshape(-1, 3)
    kinds = np.asarray(tour.kinds).reshape(-1)
    k_n, r_n, c_n = env.occ.shape
    if len(kinds) != len(poly):
        raise TourValidationError(
            f"tour {tour.zone}: {len(kinds)} kinds for {len(poly)} polyline vertices"
        )
    out = []
    cover = 0
    for v, ((k, i, j), kind) in enumerate(zip(poly.tolist(), kinds.tolist(), strict=True)):
        if not (0 <= k < k_n and 0 <= i < r_n and 0 <= j < c_n):
            raise TourValidationError(
                f"tour {tour.zone}: polyline vertex {v} ({k}, {i}, {j}) is outside the "
                f"{k_n}x{r_n}x{c_n} grid of {env.name!r}"
            )
        if kind not in KIND_NAMES:
            raise TourValidationError(f"tour {tour.zone}: vertex {v} has unknown kind {kind}")
        if kind == KIND_COVER:
            cover += 1
        x, y, z = j + 0.5, i + 0.5, float(env.z[k])
        out.append(
            {
                "index": v,
                "kind": KIND_NAMES[kind],
                "level": k,
                "row": i,
                "col": j,
                "x": x,
                "y": y,
                "z": z,
                "x_m": x * env.cell_m,
                "y_m": y * env.cell_m,
                "z_m": float(env.heights_m[k]),
                "cover": cover if kind == KIND_COVER else None,
            }
        )
    return out


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _metadata(env: Environment, tour: Tour, n_waypoints: int) -> dict:
    return {
        "environment": env.name,
        "cell_m": float(env.cell_m),
        "heights_m": [float(h) for h in env.heights_m],
        "rows": int(env.shape[0]),
        "cols": int(env.shape[1]),
        "depot": [int(env.depot[0]), int(env.depot[1])],
        "frame": FRAME,
        "zone": tour.zone,
        "levels": [int(k) for k in tour.levels],
        "cost": _num(tour.cost),
        "length": _num(tour.length),
        "length_m": _num(tour.length * env.cell_m),
        "units": "cost and length in cells (length_m in metres)",
        "perception": _num(tour.perception),
        "n_points": tour.n_points,
        "n_waypoints": n_waypoints,
        "tsp_solver": tour.tsp_solver,
        "tsp_gap": _num(tour.tsp_gap),
        "tsp_optimal": bool(tour.tsp_optimal),
    }


def _csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        # str() of a float is its shortest round-trip repr, so nothing is lost.
        w.writerow(["" if r[c] is None else r[c] for c in COLUMNS])
    return buf.getvalue()


def write_waypoints_csv(env: Environment, tour: Tour, path: str | os.PathLike) -> None:
    """Write `waypoint_rows` as CSV with the header `COLUMNS`, atomically.

    Empty cells stand for ``None`` (the ``cover`` of depot and via rows).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tour.csv"
    >>> write_waypoints_csv(env, tour, path)
    >>> path.read_text().splitlines()[1]
    '0,depot,0,0,0,0.5,0.5,0.0,1.0,1.0,0.0,'
    """
    write_text_atomic(Path(path), _csv_text(waypoint_rows(env, tour)))


def write_waypoints_json(env: Environment, tour: Tour, path: str | os.PathLike) -> None:
    """Write metadata and `waypoint_rows` as one JSON object, atomically.

    Non-finite metadata numbers (an infeasible tour's cost) are written as null.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tour.json"
    >>> write_waypoints_json(env, tour, path)
    >>> doc = json.loads(path.read_text())
    >>> doc["format"], doc["metadata"]["n_waypoints"], doc["waypoints"][1]["cover"]
    ('dicpp.waypoints', 3, 1)
    """
    rows = waypoint_rows(env, tour)
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "metadata": _metadata(env, tour, len(rows)),
        "waypoints": rows,
    }
    write_text_atomic(Path(path), json.dumps(doc, indent=1, allow_nan=False) + "\n")


def _typed_row(path: Path, n: int, raw: dict) -> dict:
    try:
        row = {c: int(raw[c]) for c in _INT}
        row["kind"] = str(raw["kind"])
        row.update({c: float(raw[c]) for c in _FLOAT})
        cover = raw["cover"]
        row["cover"] = None if cover in ("", None) else int(cover)
    except KeyError as e:
        raise WaypointFileError(f"{path}: waypoint {n} has no field {e.args[0]!r}") from None
    except (TypeError, ValueError) as e:
        raise WaypointFileError(f"{path}: waypoint {n}: {e}") from None
    if row["kind"] not in KIND_NAMES.values():
        raise WaypointFileError(f"{path}: waypoint {n}: unknown kind {row['kind']!r}")
    return {c: row[c] for c in COLUMNS}


def read_waypoints_csv(path: str | os.PathLike) -> list[dict]:
    """Rows of a waypoint CSV, typed as `waypoint_rows` returns them.

    Raises
    ------
    WaypointFileError
        When the file cannot be read, is not UTF-8 text or not a waypoint CSV.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tour.csv"
    >>> write_waypoints_csv(env, tour, path)
    >>> read_waypoints_csv(path) == waypoint_rows(env, tour)
    True
    """
    path = Path(path)
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            reader = csv.DictReader(fh)
            if tuple(reader.fieldnames or ()) != COLUMNS:
                raise WaypointFileError(
                    f"{path}: header {reader.fieldnames} is not {list(COLUMNS)}"
                )
            return [_typed_row(path, n, raw) for n, raw in enumerate(reader)]
    except OSError as e:
        raise WaypointFileError(f"{path}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise WaypointFileError(f"{path}: not UTF-8 text (byte {e.start}): not a CSV") from None
    except csv.Error as e:
        raise WaypointFileError(f"{path}: not a waypoint CSV: {e}") from None


def read_waypoints_json(path: str | os.PathLike) -> tuple[dict, list[dict]]:
    """``(metadata, waypoints)`` of a waypoint JSON file.

    Raises
    ------
    WaypointFileError
        When the file cannot be read, is not UTF-8 JSON or not a waypoint file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tour.json"
    >>> write_waypoints_json(env, tour, path)
    >>> meta, rows = read_waypoints_json(path)
    >>> meta["environment"], rows == waypoint_rows(env, tour)
    ('tiny', True)
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise WaypointFileError(f"{path}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise WaypointFileError(f"{path}: not UTF-8 text (byte {e.start}): not JSON") from None
    except json.JSONDecodeError as e:
        raise WaypointFileError(f"{path}: not JSON: {e}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise WaypointFileError(f"{path}: format is not {FORMAT!r}")
    if doc.get("version") != VERSION:
        raise WaypointFileError(f"{path}: version {doc.get('version')!r} is not {VERSION}")
    meta, rows = doc.get("metadata"), doc.get("waypoints")
    if not isinstance(meta, dict) or not isinstance(rows, list):
        raise WaypointFileError(f"{path}: needs a 'metadata' object and a 'waypoints' list")
    out = [_typed_row(path, n, r if isinstance(r, dict) else {}) for n, r in enumerate(rows)]
    if meta.get("n_waypoints") not in (None, len(out)):
        raise WaypointFileError(
            f"{path}: metadata.n_waypoints is {meta['n_waypoints']} but {len(out)} waypoints"
        )
    return meta, out
