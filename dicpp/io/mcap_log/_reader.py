"""Reading an MCAP log written by `McapLog` back into dicpp's terms.

Each reader opens the file with ``mcap.reader.make_reader``, picks the messages of
one schema and decodes the JSON; whatever the ``mcap`` package raises on a missing,
short or foreign file becomes a `McapLogError` naming the file.
"""

from __future__ import annotations

import base64
import json
import os
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import NamedTuple

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader

from dicpp.errors import McapLogError
from dicpp.io.mcap_log._messages import CONFIG_NAME, LEVEL_NAMES, LINE_STRIP, OCCUPIED

__all__ = ["McapTour", "read_config", "read_grids", "read_logs", "read_timings", "read_tours"]


class McapTour(NamedTuple):
    """A tour read back from an MCAP log.

    Attributes
    ----------
    xyz_m : ndarray of float64, shape (p, 3)
        Polyline vertices in metres, in the log's ENU frame (`dicpp.io.mcap_log`).
    kinds : ndarray of str, shape (p,)
        "depot", "cover" or "via".
    levels : ndarray of int64, shape (p,)
        Level of every vertex.
    voxels : ndarray of int64, shape (p, 3)
        The exact ``Tour.polyline`` (level, row, col).
    metadata : dict of str to str
        The entity's metadata (row_key, zone, levels, n_points, length, cost, ...).
    """

    xyz_m: np.ndarray
    kinds: np.ndarray
    levels: np.ndarray
    voxels: np.ndarray
    metadata: dict[str, str]


# What the mcap reader raises on a file that is not MCAP (a short file: struct.error).
_READ_ERRORS = (OSError, ValueError, EOFError, struct.error, McapError)


def _iter(path: str | os.PathLike, schema_name: str) -> Iterator[tuple[object, dict]]:
    # (channel, decoded message) of every message whose schema is ``schema_name``.
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            reader = make_reader(fh)
            for schema, channel, message in reader.iter_messages():
                if schema is not None and schema.name == schema_name:
                    yield channel, json.loads(message.data)
    except FileNotFoundError:
        raise McapLogError(f"{path}: no such file") from None
    except _READ_ERRORS as e:
        raise McapLogError(f"{path}: not a readable MCAP log: {e}") from None


def _tour_of_entity(path: Path, ent: dict, meta: dict[str, str]) -> tuple[str, McapTour]:
    key = meta.get("row_key", ent.get("id", ""))
    voxels = np.array(json.loads(meta["voxels"]), dtype=np.int64).reshape(-1, 3)
    kinds = np.array(json.loads(meta["kinds"]), dtype=str)
    lines = [ln for ln in ent.get("lines", []) if ln.get("type") == LINE_STRIP]
    if len(lines) != 1:
        raise McapLogError(f"{path}: tour {key!r} has {len(lines)} line strips, not 1")
    points = lines[0]["points"]
    xyz = np.array([[p["x"], p["y"], p["z"]] for p in points], dtype=np.float64).reshape(-1, 3)
    if not len(xyz) == len(voxels) == len(kinds):
        raise McapLogError(
            f"{path}: tour {key!r} has {len(xyz)} points, {len(voxels)} voxels and "
            f"{len(kinds)} kinds"
        )
    return key, McapTour(xyz, kinds, voxels[:, 0].copy(), voxels, meta)


def read_tours(path: str | os.PathLike) -> dict[str, McapTour]:
    """Every tour of an MCAP log written by `McapLog`, by row key (the last one if repeated).

    Parameters
    ----------
    path : path-like
        The log.

    Returns
    -------
    dict of str to McapTour
        In the order the tours were added. Entities without dicpp's ``voxels``
        metadata (not dicpp tours) are skipped.

    Raises
    ------
    McapLogError
        When the file is missing or not MCAP, or a tour's line strip and voxels disagree.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.io.mcap_log import McapLog
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 0, 0]]), [1], zone="all")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.mcap"
    >>> with McapLog(path) as log:
    ...     log.add_tour(env, tour, "k")
    >>> read_tours(path)["k"].voxels.tolist()
    [[0, 0, 0], [1, 0, 0], [0, 0, 0]]
    """
    out: dict[str, McapTour] = {}
    for _channel, msg in _iter(path, "foxglove.SceneUpdate"):
        for ent in msg.get("entities", []):
            meta = {kv["key"]: kv["value"] for kv in ent.get("metadata", [])}
            if "voxels" not in meta:
                continue  # not a dicpp tour
            key, tour = _tour_of_entity(Path(path), ent, meta)
            out[key] = tour
    return out


def read_grids(path: str | os.PathLike) -> dict[int, np.ndarray]:
    """Occupancy of every level logged by `McapLog.add_environment`.

    Returns
    -------
    dict of int to ndarray of bool, shape (R, C)
        Level -> occupancy, rows in map order (row 0 = top row of the map images).

    Raises
    ------
    McapLogError
        When the file is missing or not MCAP.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.io.mcap_log import McapLog
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 2, 3), bool)
    >>> occ[:, 0, 2] = True
    >>> env = Environment(occ, [0, 2], cell_m=1.0, depot=(1, 0), name="tiny")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.mcap"
    >>> with McapLog(path) as log:
    ...     log.add_environment(env)
    >>> read_grids(path)[1].astype(int).tolist()
    [[0, 0, 1], [0, 0, 0]]
    """
    out: dict[int, np.ndarray] = {}
    for channel, msg in _iter(path, "foxglove.Grid"):
        k = int(channel.metadata.get("level", channel.topic.rsplit("_", 1)[-1]))
        cols = int(msg["column_count"])
        data = np.frombuffer(base64.b64decode(msg["data"]), dtype=np.uint8)
        out[k] = (data.reshape(-1, cols)[::-1] == OCCUPIED).copy()
    return out


def read_logs(path: str | os.PathLike) -> list[tuple[str, str]]:
    """``(level name, message)`` of every ``foxglove.Log`` message, in time order.

    Raises
    ------
    McapLogError
        When the file is missing or not MCAP.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from dicpp.io.mcap_log import McapLog
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.mcap"
    >>> with McapLog(path) as log:
    ...     log.log("info", "started")
    ...     log.log(4, "zone 2 infeasible")
    >>> read_logs(path)
    [('INFO', 'started'), ('ERROR', 'zone 2 infeasible')]
    """
    return [
        (LEVEL_NAMES.get(int(m["level"]), "UNKNOWN"), m["message"])
        for _, m in _iter(path, "foxglove.Log")
    ]


def read_timings(path: str | os.PathLike) -> list[tuple[str, dict[str, float]]]:
    """``(key, seconds per stage)`` of every ``/timings`` message, in time order.

    Raises
    ------
    McapLogError
        When the file is missing or not MCAP.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from dicpp.io.mcap_log import McapLog
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.mcap"
    >>> with McapLog(path) as log:
    ...     log.timings({"tsp": 2}, key="A|60|merge1|1|2|0")
    >>> read_timings(path)
    [('A|60|merge1|1|2|0', {'tsp': 2.0})]
    """
    return [(m["key"], dict(m["seconds"])) for _, m in _iter(path, "dicpp.Timings")]


def read_config(path: str | os.PathLike) -> str:
    """Text of the ``config.yaml`` attachment.

    Raises
    ------
    McapLogError
        When the file is missing, not MCAP, or has no such attachment.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from dicpp.io.mcap_log import McapLog
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.mcap"
    >>> with McapLog(path) as log:
    ...     log.attach_config("seed: 3\\n")
    >>> read_config(path)
    'seed: 3\\n'
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            for att in make_reader(fh).iter_attachments():
                if att.name == CONFIG_NAME:
                    return bytes(att.data).decode("utf-8")
    except FileNotFoundError:
        raise McapLogError(f"{path}: no such file") from None
    except _READ_ERRORS as e:
        raise McapLogError(f"{path}: not a readable MCAP log: {e}") from None
    raise McapLogError(f"{path}: no {CONFIG_NAME} attachment")
