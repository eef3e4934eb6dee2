"""One MCAP log per job, readable by Foxglove and back by dicpp.

`McapLog` writes, with JSON message encoding and Foxglove's JSON schemas:

==================  =====================  ===============================================
topic               schema                 content
==================  =====================  ===============================================
/map/level_<k>      foxglove.Grid          occupancy of level k (uint8 field
                                           ``occupancy``: 0 free, 100 obstacle), one cell
                                           per map cell, placed at z = heights_m[k]
/tours/<key>        foxglove.SceneUpdate   one entity per tour: its polyline as a
                                           LINE_STRIP coloured per point (by level or
                                           kind) and its covering points as spheres
/log                foxglove.Log           solver messages (name "dicpp")
/timings            dicpp.Timings          seconds of the stages, one message per call
==================  =====================  ===============================================

and the resolved config as the attachment ``config.yaml`` (``application/yaml``)
plus a metadata record ``dicpp.environment`` (name, cell_m, heights_m, size, depot).

Frame ``map``: Foxglove's frames are right-handed, so the log uses ENU about the
bottom-left outer corner of the map, in metres: x = x_m, y = rows * cell_m - y_m,
z = z_m, where x_m, y_m, z_m are the waypoint coordinates of
`dicpp.io.waypoints` (y south from the top-left corner). The map then looks in
Foxglove as in its images. Accordingly row r of a Grid's data is map row
rows - 1 - r (a Grid's rows run along +y from its pose).

Every tour entity carries in its ``metadata`` key/value list the exact voxel
polyline and kinds as JSON (and the row key, zone, levels, cost, length), so
`read_tours` returns the tours exactly, not only their float coordinates.

The file is written to a temporary name beside ``path`` and renamed when the
``with`` block ends cleanly; an exception inside it leaves nothing at ``path``
(and an earlier file there untouched).

Sources of the schemas below (transcribed, field for field, without Foxglove's
``$comment``): the JSON schemas of github.com/foxglove/schemas,
``schemas/jsonschema/Grid.json``, ``SceneUpdate.json`` (with ``SceneEntity``,
``LinePrimitive``, ``SpherePrimitive`` ...) and ``Log.json``, and the pages
docs.foxglove.dev/docs/visualization/message-schemas/{grid,scene-update,
scene-entity,log}; the writer calls follow the ``mcap`` Python package
(``mcap.writer.Writer``: start, register_schema, register_channel, add_message,
add_attachment, add_metadata, finish) and the reader ``mcap.reader.make_reader``.

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np
>>> from dicpp.world import Environment
>>> from dicpp.planning.tour import PointTable, tour_from_sequence
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
>>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
>>> path = pathlib.Path(tempfile.mkdtemp()) / "log.mcap"
>>> with McapLog(path) as log:
...     log.add_environment(env)
...     log.add_tour(env, tour, "tiny|60|merge1|1|1|0")
...     log.log("INFO", "solved")
>>> t = read_tours(path)["tiny|60|merge1|1|1|0"]
>>> t.xyz_m.tolist(), t.kinds.tolist()
([[1.0, 5.0, 0.0], [5.0, 1.0, 2.0], [1.0, 5.0, 0.0]], ['depot', 'cover', 'depot'])
>>> read_logs(path)
[('INFO', 'solved')]
"""

from __future__ import annotations

import base64
import json
import math
import os
import re
import struct
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import NamedTuple

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from dicpp import __version__
from dicpp._atomic import atomic_file
from dicpp.errors import McapLogError
from dicpp.io.waypoints import waypoint_rows
from dicpp.planning.tour import Tour
from dicpp.world.environment import Environment

__all__ = [
    "FRAME_ID",
    "LOG_LEVELS",
    "SCHEMAS",
    "McapLogError",
    "McapLog",
    "McapTour",
    "tour_topic",
    "read_tours",
    "read_grids",
    "read_logs",
    "read_timings",
    "read_config",
]

FRAME_ID = "map"
LOG_NAME = "dicpp"
CONFIG_NAME = "config.yaml"
CONFIG_MEDIA_TYPE = "application/yaml"
LOG_LEVELS = {"UNKNOWN": 0, "DEBUG": 1, "INFO": 2, "WARNING": 3, "ERROR": 4, "FATAL": 5}
_LEVEL_NAMES = {v: k for k, v in LOG_LEVELS.items()}
LINE_STRIP = 0
UINT8 = 1
OCCUPIED = 100

# Tableau-10: distinguishable colours for levels 0..9 (then repeating).
_PALETTE = (
    (0x1F, 0x77, 0xB4), (0xFF, 0x7F, 0x0E), (0x2C, 0xA0, 0x2C), (0xD6, 0x27, 0x28),
    (0x94, 0x67, 0xBD), (0x8C, 0x56, 0x4B), (0xE3, 0x77, 0xC2), (0x7F, 0x7F, 0x7F),
    (0xBC, 0xBD, 0x22), (0x17, 0xBE, 0xCF),
)  # fmt: skip
_KIND_COLOURS = {"depot": (0, 0, 0), "cover": (0xD6, 0x27, 0x28), "via": (0x1F, 0x77, 0xB4)}


# -- Foxglove JSON schemas ----------------------------------------------------------------


def _num(desc: str) -> dict:
    return {"type": "number", "description": desc}


def _time(desc: str) -> dict:
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
        "description": desc,
    }


def _duration(desc: str) -> dict:
    return {
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": {"type": "integer"},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
        "description": desc,
    }


def _obj(title: str, desc: str, props: dict) -> dict:
    return {"title": title, "description": desc, "type": "object", "properties": props}


def _vector3(desc: str) -> dict:
    return _obj(
        "foxglove.Vector3",
        desc,
        {a: _num(f"{a} coordinate length") for a in "xyz"},
    )


def _point3(desc: str = "A point representing a position in 3D space") -> dict:
    return _obj("foxglove.Point3", desc, {a: _num(f"{a} coordinate position") for a in "xyz"})


def _pose(desc: str) -> dict:
    quat = _obj(
        "foxglove.Quaternion",
        "Quaternion denoting orientation in 3D space",
        {a: _num(f"{a} value") for a in "xyzw"},
    )
    return _obj(
        "foxglove.Pose",
        desc,
        {"position": _vector3("Point denoting position in 3D space"), "orientation": quat},
    )


def _color(desc: str) -> dict:
    names = {"r": "Red", "g": "Green", "b": "Blue", "a": "Alpha"}
    return _obj(
        "foxglove.Color", desc, {c: _num(f"{n} value between 0 and 1") for c, n in names.items()}
    )


def _array(items: dict, desc: str) -> dict:
    return {"type": "array", "items": items, "description": desc}


def _enum(title: str, desc: str, values: list[tuple[str, int, str | None]]) -> dict:
    one = []
    for name, v, d in values:
        e = {"title": name, "const": v}
        if d:
            e["description"] = d
        one.append(e)
    return {"title": title, "description": desc, "oneOf": one}


def _indices() -> dict:
    return _array(
        {"type": "integer", "minimum": 0},
        "Indices into the `points` and `colors` attribute arrays, which can be used to avoid "
        "duplicating attribute data.\n\nIf omitted or empty, indexing will not be used. This "
        "default behavior is equivalent to specifying [0, 1, ..., N-1] for the indices (where N "
        "is the number of `points` provided).",
    )


def _grid_schema() -> dict:
    numeric = _enum(
        "foxglove.NumericType",
        "Type of data in the field. Integers are stored using little-endian byte order.",
        [(n, v, None) for v, n in enumerate(
            ["UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32",
             "FLOAT64"]
        )],
    )  # fmt: skip
    field = _obj(
        "foxglove.PackedElementField",
        "A field present within each element in a byte array of packed elements.",
        {
            "name": {"type": "string", "description": "Name of the field"},
            "offset": {
                "type": "integer",
                "minimum": 0,
                "description": "Byte offset from start of data buffer",
            },
            "type": numeric,
        },
    )
    cell_size = _obj(
        "foxglove.Vector2",
        "Size of single grid cell along x and y axes, relative to `pose`",
        {a: _num(f"{a} coordinate length") for a in "xy"},
    )
    return _obj(
        "foxglove.Grid",
        "A 2D grid of data",
        {
            "timestamp": _time("Timestamp of grid"),
            "frame_id": {"type": "string", "description": "Frame of reference"},
            "pose": _pose(
                "Origin of grid's corner relative to frame of reference; grid is positioned in "
                "the x-y plane relative to this origin"
            ),
            "column_count": {
                "type": "integer",
                "minimum": 0,
                "description": "Number of grid columns",
            },
            "cell_size": cell_size,
            "row_stride": {
                "type": "integer",
                "minimum": 0,
                "description": "Number of bytes between rows in `data`",
            },
            "cell_stride": {
                "type": "integer",
                "minimum": 0,
                "description": "Number of bytes between cells within a row in `data`",
            },
            "fields": _array(field, "Fields in `data`"),
            "data": {
                "type": "string",
                "contentEncoding": "base64",
                "description": "Grid cell data, interpreted using `fields`, in row-major "
                "(y-major) order",
            },
        },
    )


def _primitives() -> dict:
    arrow = _obj(
        "foxglove.ArrowPrimitive",
        "A primitive representing an arrow",
        {
            "pose": _pose(
                "Position of the arrow's tail and orientation of the arrow. Identity orientation "
                "means the arrow points in the +x direction."
            ),
            "shaft_length": _num("Length of the arrow shaft"),
            "shaft_diameter": _num("Diameter of the arrow shaft"),
            "head_length": _num("Length of the arrow head"),
            "head_diameter": _num("Diameter of the arrow head"),
            "color": _color("Color of the arrow"),
        },
    )
    cube = _obj(
        "foxglove.CubePrimitive",
        "A primitive representing a cube or rectangular prism",
        {
            "pose": _pose("Position of the center of the cube and orientation of the cube"),
            "size": _vector3("Size of the cube along each axis"),
            "color": _color("Color of the cube"),
        },
    )
    sphere = _obj(
        "foxglove.SpherePrimitive",
        "A primitive representing a sphere or ellipsoid",
        {
            "pose": _pose("Position of the center of the sphere and orientation of the sphere"),
            "size": _vector3("Size (diameter) of the sphere along each axis"),
            "color": _color("Color of the sphere"),
        },
    )
    cylinder = _obj(
        "foxglove.CylinderPrimitive",
        "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        {
            "pose": _pose(
                "Position of the center of the cylinder and orientation of the cylinder. The "
                "flat face(s) are perpendicular to the z-axis."
            ),
            "size": _vector3("Size of the cylinder's bounding box"),
            "bottom_scale": _num(
                "0-1, ratio of the diameter of the cylinder's bottom face (min z) to the bottom "
                "of the bounding box"
            ),
            "top_scale": _num(
                "0-1, ratio of the diameter of the cylinder's top face (max z) to the top of the "
                "bounding box"
            ),
            "color": _color("Color of the cylinder"),
        },
    )
    line_type = _enum(
        "foxglove.LineType",
        "Drawing primitive to use for lines",
        [
            ("LINE_STRIP", 0, "Connected line segments: 0-1, 1-2, ..., (n-1)-n"),
            ("LINE_LOOP", 1, "Closed polygon: 0-1, 1-2, ..., (n-1)-n, n-0"),
            ("LINE_LIST", 2, "Individual line segments: 0-1, 2-3, 4-5, ..."),
        ],
    )
    line = _obj(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        {
            "type": line_type,
            "pose": _pose("Origin of lines relative to reference frame"),
            "thickness": _num("Line thickness"),
            "scale_invariant": {
                "type": "boolean",
                "description": "Indicates whether `thickness` is a fixed size in screen pixels "
                "(true), or specified in world coordinates and scales with distance from the "
                "camera (false)",
            },
            "points": _array(_point3(), "Points along the line"),
            "color": _color(
                "Solid color to use for the whole line. One of `color` or `colors` must be "
                "provided."
            ),
            "colors": _array(
                _color("A color in RGBA format"),
                "Per-point colors (if specified, must have the same length as `points`). One of "
                "`color` or `colors` must be provided.",
            ),
            "indices": _indices(),
        },
    )
    triangles = _obj(
        "foxglove.TriangleListPrimitive",
        "A primitive representing a set of triangles or a surface tiled by triangles",
        {
            "pose": _pose("Origin of triangles relative to reference frame"),
            "points": _array(
                _point3(),
                "Vertices to use for triangles, interpreted as a list of triples "
                "(0-1-2, 3-4-5, ...)",
            ),
            "color": _color(
                "Solid color to use for the whole shape. One of `color` or `colors` must be "
                "provided."
            ),
            "colors": _array(
                _color("A color in RGBA format"),
                "Per-vertex colors (if specified, must have the same length as `points`). One of "
                "`color` or `colors` must be provided.",
            ),
            "indices": _indices(),
        },
    )
    text = _obj(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        {
            "pose": _pose(
                "Position of the center of the text box and orientation of the text. Identity "
                "orientation means the text is oriented in the xy-plane and flows from -x to +x."
            ),
            "billboard": {
                "type": "boolean",
                "description": "Whether the text should respect `pose.orientation` (false) or "
                "always face the camera (true)",
            },
            "font_size": _num("Font size (height of one line of text)"),
            "scale_invariant": {
                "type": "boolean",
                "description": "Indicates whether `font_size` is a fixed size in screen pixels "
                "(true), or specified in world coordinates and scales with distance from the "
                "camera (false)",
            },
            "color": _color("Color of the text"),
            "text": {"type": "string", "description": "Text"},
        },
    )
    model = _obj(
        "foxglove.ModelPrimitive",
        "A primitive representing a 3D model file loaded from an external URL or embedded data",
        {
            "pose": _pose("Origin of model relative to reference frame"),
            "scale": _vector3("Scale factor to apply to the model along each axis"),
            "color": _color("Solid color to use for the whole model if `override_color` is true."),
            "override_color": {
                "type": "boolean",
                "description": "Whether to use the color specified in `color` instead of any "
                "materials embedded in the original model.",
            },
            "url": {
                "type": "string",
                "description": "URL pointing to model file. One of `url` or `data` should be "
                "provided.",
            },
            "media_type": {
                "type": "string",
                "description": "[Media type](https://developer.mozilla.org/en-US/docs/Web/HTTP/"
                "Basics_of_HTTP/MIME_types) of embedded model (e.g. `model/gltf-binary`). "
                "Required if `data` is provided instead of `url`. Overrides the inferred media "
                "type if `url` is provided.",
            },
            "data": {
                "type": "string",
                "contentEncoding": "base64",
                "description": "Embedded model. One of `url` or `data` should be provided. If "
                "`data` is provided, `media_type` must be set to indicate the type of the data.",
            },
        },
    )
    return {
        "arrows": _array(arrow, "Arrow primitives"),
        "cubes": _array(cube, "Cube primitives"),
        "spheres": _array(sphere, "Sphere primitives"),
        "cylinders": _array(cylinder, "Cylinder primitives"),
        "lines": _array(line, "Line primitives"),
        "triangles": _array(triangles, "Triangle list primitives"),
        "texts": _array(text, "Text primitives"),
        "models": _array(model, "Model primitives"),
    }


def _scene_update_schema() -> dict:
    deletion = _obj(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        {
            "timestamp": _time(
                "Timestamp of the deletion. Only matching entities earlier than this timestamp "
                "will be deleted."
            ),
            "type": _enum(
                "foxglove.SceneEntityDeletionType",
                "Type of deletion action to perform",
                [
                    (
                        "MATCHING_ID",
                        0,
                        "Delete the existing entity on the same topic that has the provided `id`",
                    ),
                    ("ALL", 1, "Delete all existing entities on the same topic"),
                ],
            ),  # fmt: skip
            "id": {
                "type": "string",
                "description": "Identifier which must match if `type` is `MATCHING_ID`.",
            },
        },
    )
    kv = _obj(
        "foxglove.KeyValuePair",
        "A key with its associated value",
        {
            "key": {"type": "string", "description": "Key"},
            "value": {"type": "string", "description": "Value"},
        },
    )
    entity = _obj(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which "
        "all share the same frame of reference.",
        {
            "timestamp": _time("Timestamp of the entity"),
            "frame_id": {"type": "string", "description": "Frame of reference"},
            "id": {
                "type": "string",
                "description": "Identifier for the entity. A entity will replace any prior "
                "entity on the same topic with the same `id`.",
            },
            "lifetime": _duration(
                "Length of time (relative to `timestamp`) after which the entity should be "
                "automatically removed. Zero value indicates the entity should remain visible "
                "until it is replaced or deleted."
            ),
            "frame_locked": {
                "type": "boolean",
                "description": "Whether the entity should keep its location in the fixed frame "
                "(false) or follow the frame specified in `frame_id` as it moves relative to the "
                "fixed frame (true)",
            },
            "metadata": _array(
                kv,
                "Additional user-provided metadata associated with the entity. Keys must be "
                "unique.",
            ),
            **_primitives(),
        },
    )
    return _obj(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        {
            "deletions": _array(deletion, "Scene entities to delete"),
            "entities": _array(entity, "Scene entities to add or replace"),
        },
    )


def _log_schema() -> dict:
    level = _enum(
        "foxglove.LogLevel",
        "Log level",
        [(n, v, f"{n.capitalize()} log level") for n, v in LOG_LEVELS.items()],
    )
    return _obj(
        "foxglove.Log",
        "A log message",
        {
            "timestamp": _time("Timestamp of log message"),
            "level": level,
            "message": {"type": "string", "description": "Log message"},
            "name": {"type": "string", "description": "Process or node name"},
            "file": {"type": "string", "description": "Filename"},
            "line": {"type": "integer", "minimum": 0, "description": "Line number in the file"},
        },
    )


def _timings_schema() -> dict:
    return _obj(
        "dicpp.Timings",
        "Seconds of the planning stages of one result row (or of the whole job when key is '')",
        {
            "timestamp": _time("Time the stages finished"),
            "key": {"type": "string", "description": "row_key of the result row, or ''"},
            "seconds": {
                "type": "object",
                "additionalProperties": {"type": "number"},
                "description": "Seconds per stage name (sensing, art_gallery, theta_star, ...)",
            },
        },
    )


SCHEMAS: dict[str, dict] = {
    "foxglove.Grid": _grid_schema(),
    "foxglove.SceneUpdate": _scene_update_schema(),
    "foxglove.Log": _log_schema(),
    "dicpp.Timings": _timings_schema(),
}

# -- writer -----------------------------------------------------------------------------


def _stamp(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _rgba(rgb: tuple[int, int, int], a: float = 1.0) -> dict:
    return {"r": rgb[0] / 255, "g": rgb[1] / 255, "b": rgb[2] / 255, "a": a}


def _identity_pose(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> dict:
    return {
        "position": {"x": x, "y": y, "z": z},
        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
    }


def tour_topic(key: str) -> str:
    """Topic of a tour: ``/tours/`` + the key with every run of other characters than
    letters, digits, ``.``, ``-`` and ``_`` replaced by ``_``.

    >>> tour_topic("B|85|merge2|5|4|0")
    '/tours/B_85_merge2_5_4_0'
    """
    return "/tours/" + (re.sub(r"[^A-Za-z0-9_.-]+", "_", key).strip("_") or "_")


def _metric_xyz(env: Environment, rows: list[dict]) -> list[tuple[float, float, float]]:
    top = env.shape[0] * env.cell_m  # y of the top map edge in the ENU frame
    return [(r["x_m"], top - r["y_m"], r["z_m"]) for r in rows]


class McapLog:
    """Context manager writing one job's MCAP log (see the module doc for its content).

    Parameters
    ----------
    path : path-like
        Target file; it appears only when the ``with`` block ends without an exception.
    clock : callable returning int nanoseconds, optional
        Message times (default ``time.time_ns``); made non-decreasing.
    compression : {"zstd", "lz4", "none"}
        Chunk compression.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        clock: Callable[[], int] = time.time_ns,
        compression: str = "zstd",
    ) -> None:
        comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}  # fmt: skip
        if compression not in comp:
            raise McapLogError(f"compression: expected one of {list(comp)}, got {compression!r}")
        self.path = Path(path)
        self._clock = clock
        self._compression = comp[compression]
        self._writer: Writer | None = None
        self._file_cm = None
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._tour_topics: dict[str, str] = {}
        self._last_ns = 0
        self._config_attached = False

    # -- lifecycle
    def __enter__(self) -> McapLog:
        if self._file_cm is not None:
            raise McapLogError(f"{self.path}: McapLog is already open")
        self._file_cm = atomic_file(self.path, "wb")
        fh = self._file_cm.__enter__()
        try:
            self._writer = Writer(fh, compression=self._compression)
            self._writer.start(profile="", library=f"dicpp {__version__}")
        except BaseException as e:
            self._abort(e)
            raise
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is None:
            try:
                self._writer.finish()
            except BaseException as e:
                self._abort(e)
                raise
            cm, self._file_cm, self._writer = self._file_cm, None, None
            cm.__exit__(None, None, None)
            return False
        self._abort(exc)
        return False

    def _abort(self, exc: BaseException) -> None:
        # Hands the exception to atomic_file, which removes the temp file and re-raises it.
        cm, self._file_cm, self._writer = self._file_cm, None, None
        if cm is None:
            return
        try:
            cm.__exit__(type(exc), exc, exc.__traceback__)
        except BaseException as e:
            if e is not exc:
                raise

    def _now(self) -> int:
        self._last_ns = max(self._last_ns, int(self._clock()))
        return self._last_ns

    def _w(self) -> Writer:
        if self._writer is None:
            raise McapLogError(f"{self.path}: use McapLog inside a 'with' block")
        return self._writer

    def _channel(self, topic: str, schema: str, metadata: dict[str, str] | None = None) -> int:
        w = self._w()
        if topic not in self._channels:
            if schema not in self._schemas:
                data = json.dumps(SCHEMAS[schema]).encode()
                self._schemas[schema] = w.register_schema(schema, "jsonschema", data)
            self._channels[topic] = w.register_channel(
                topic, "json", self._schemas[schema], metadata or {}
            )
        return self._channels[topic]

    def _publish(self, topic: str, schema: str, msg: dict, ns: int, meta=None) -> None:
        ch = self._channel(topic, schema, meta)
        data = json.dumps(msg, allow_nan=False, separators=(",", ":")).encode()
        self._w().add_message(ch, log_time=ns, data=data, publish_time=ns)

    # -- content
    def add_environment(self, env: Environment) -> None:
        """One ``foxglove.Grid`` per level on ``/map/level_<k>`` and a metadata record."""
        ns = self._now()
        rows, cols = env.shape
        for k in range(env.n_levels):
            # Foxglove's grid rows run along +y (north here), the map's rows run south.
            cells = np.where(env.occ[k, ::-1, :], OCCUPIED, 0).astype(np.uint8)
            msg = {
                "timestamp": _stamp(ns),
                "frame_id": FRAME_ID,
                "pose": _identity_pose(z=float(env.heights_m[k])),
                "column_count": cols,
                "cell_size": {"x": env.cell_m, "y": env.cell_m},
                "row_stride": cols,
                "cell_stride": 1,
                "fields": [{"name": "occupancy", "offset": 0, "type": UINT8}],
                "data": base64.b64encode(cells.tobytes()).decode("ascii"),
            }
            self._publish(f"/map/level_{k}", "foxglove.Grid", msg, ns, {"level": str(k)})
        self._w().add_metadata(
            "dicpp.environment",
            {
                "name": env.name,
                "cell_m": repr(env.cell_m),
                "heights_m": json.dumps([float(h) for h in env.heights_m]),
                "rows": str(rows),
                "cols": str(cols),
                "depot": json.dumps([int(v) for v in env.depot]),
                "frame": "ENU about the bottom-left map corner: x = x_m, "
                "y = rows * cell_m - y_m, z = z_m (metres)",
            },
        )

    def add_tour(self, env: Environment, tour: Tour, key: str, color_by: str = "level") -> None:
        """Publish ``tour`` as one ``foxglove.SceneUpdate`` entity (id ``key``) on `tour_topic`.

        Parameters
        ----------
        env : Environment
            The map the tour flies in (for the metric coordinates).
        tour : Tour
        key : str
            The result row's ``row_key``; unique within the log.
        color_by : {"level", "kind"}
            Colour of each polyline point and sphere: its level's colour, or one per kind
            (depot black, cover red, via blue).
        """
        if not isinstance(key, str) or not key:
            raise McapLogError(f"{self.path}: tour key must be a non-empty string, got {key!r}")
        if key in self._tour_topics:
            raise McapLogError(f"{self.path}: tour {key!r} was already added")
        if color_by not in ("level", "kind"):
            raise McapLogError(f"color_by: expected 'level' or 'kind', got {color_by!r}")
        rows = waypoint_rows(env, tour)
        xyz = _metric_xyz(env, rows)

        def colour(r: dict) -> dict:
            if color_by == "level":
                return _rgba(_PALETTE[r["level"] % len(_PALETTE)])
            return _rgba(_KIND_COLOURS[r["kind"]])

        points = [{"x": x, "y": y, "z": z} for x, y, z in xyz]
        colours = [colour(r) for r in rows]
        d = 0.6 * env.cell_m
        spheres = [
            {"pose": _identity_pose(*p), "size": {"x": d, "y": d, "z": d}, "color": colour(r)}
            for p, r in zip(xyz, rows, strict=True)
            if r["kind"] == "cover"
        ]
        voxels = [[r["level"], r["row"], r["col"]] for r in rows]
        meta = {
            "row_key": key,
            "voxels": json.dumps(voxels, separators=(",", ":")),
            "kinds": json.dumps([r["kind"] for r in rows], separators=(",", ":")),
            "zone": tour.zone,
            "levels": json.dumps([int(k) for k in tour.levels]),
            "n_points": str(tour.n_points),
            "length": repr(float(tour.length)),
            "cost": repr(float(tour.cost)),
            "perception": repr(float(tour.perception)),
            "tsp_solver": tour.tsp_solver,
        }
        ns = self._now()
        entity = {
            "timestamp": _stamp(ns),
            "frame_id": FRAME_ID,
            "id": key,
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": False,
            "metadata": [{"key": k, "value": v} for k, v in meta.items()],
            "arrows": [],
            "cubes": [],
            "spheres": spheres,
            "cylinders": [],
            "lines": [
                {
                    "type": LINE_STRIP,
                    "pose": _identity_pose(),
                    "thickness": 3.0,
                    "scale_invariant": True,
                    "points": points,
                    "color": colours[0],
                    "colors": colours,
                    "indices": [],
                }
            ],
            "triangles": [],
            "texts": [],
            "models": [],
        }
        topic = tour_topic(key)
        taken = set(self._tour_topics.values())
        base, n = topic, 2
        while topic in taken:  # two keys that sanitise alike get their own topics
            topic, n = f"{base}_{n}", n + 1
        self._tour_topics[key] = topic
        msg = {"deletions": [], "entities": [entity]}
        self._publish(topic, "foxglove.SceneUpdate", msg, ns, {"row_key": key})

    def log(self, level: str | int, text: str) -> None:
        """A ``foxglove.Log`` message on ``/log``; ``level``: a name of `LOG_LEVELS` or its code."""
        if isinstance(level, str) and level.upper() in LOG_LEVELS:
            code = LOG_LEVELS[level.upper()]
        elif isinstance(level, int) and not isinstance(level, bool) and level in _LEVEL_NAMES:
            code = level
        else:
            raise McapLogError(f"log level: expected one of {list(LOG_LEVELS)}, got {level!r}")
        ns = self._now()
        msg = {
            "timestamp": _stamp(ns),
            "level": code,
            "message": str(text),
            "name": LOG_NAME,
            "file": "",
            "line": 0,
        }
        self._publish("/log", "foxglove.Log", msg, ns)

    def timings(self, seconds: Mapping[str, float], key: str = "") -> None:
        """A ``dicpp.Timings`` message on ``/timings``: seconds per stage, finite numbers."""
        clean: dict[str, float] = {}
        for name, v in dict(seconds).items():
            if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
                raise McapLogError(f"timings: {name!r} is not a number: {v!r}")
            if not math.isfinite(float(v)):
                raise McapLogError(f"timings: {name!r} is not finite: {v!r}")
            clean[str(name)] = float(v)
        ns = self._now()
        self._publish(
            "/timings", "dicpp.Timings", {"timestamp": _stamp(ns), "key": key, "seconds": clean}, ns
        )

    def attach_config(self, yaml_text: str) -> None:
        """Attach the resolved config as ``config.yaml`` (``application/yaml``), once."""
        if self._config_attached:
            raise McapLogError(f"{self.path}: the config was already attached")
        ns = self._now()
        self._w().add_attachment(
            create_time=ns,
            log_time=ns,
            name=CONFIG_NAME,
            media_type=CONFIG_MEDIA_TYPE,
            data=str(yaml_text).encode("utf-8"),
        )
        self._config_attached = True


# -- readers ----------------------------------------------------------------------------


class McapTour(NamedTuple):
    """A tour read back from an MCAP log.

    Attributes
    ----------
    xyz_m : ndarray of float64, shape (p, 3)
        Polyline vertices in metres, in the log's ENU frame (module doc).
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


def _iter(path: str | os.PathLike, schema_name: str):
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


def read_tours(path: str | os.PathLike) -> dict[str, McapTour]:
    """Every tour of an MCAP log written by `McapLog`, by row key (the last one if repeated)."""
    out: dict[str, McapTour] = {}
    for _channel, msg in _iter(path, "foxglove.SceneUpdate"):
        for ent in msg.get("entities", []):
            meta = {kv["key"]: kv["value"] for kv in ent.get("metadata", [])}
            if "voxels" not in meta:
                continue  # not a dicpp tour
            key = meta.get("row_key", ent.get("id", ""))
            voxels = np.array(json.loads(meta["voxels"]), dtype=np.int64).reshape(-1, 3)
            kinds = np.array(json.loads(meta["kinds"]), dtype=str)
            lines = [ln for ln in ent.get("lines", []) if ln.get("type") == LINE_STRIP]
            if len(lines) != 1:
                raise McapLogError(f"{path}: tour {key!r} has {len(lines)} line strips, not 1")
            xyz = np.array(
                [[p["x"], p["y"], p["z"]] for p in lines[0]["points"]], dtype=np.float64
            ).reshape(-1, 3)
            if not len(xyz) == len(voxels) == len(kinds):
                raise McapLogError(
                    f"{path}: tour {key!r} has {len(xyz)} points, {len(voxels)} voxels and "
                    f"{len(kinds)} kinds"
                )
            out[key] = McapTour(xyz, kinds, voxels[:, 0].copy(), voxels, meta)
    return out


def read_grids(path: str | os.PathLike) -> dict[int, np.ndarray]:
    """Occupancy of every level logged by `McapLog.add_environment`: level -> (R, C) bool,
    rows in map order (row 0 = top row of the map images)."""
    out: dict[int, np.ndarray] = {}
    for channel, msg in _iter(path, "foxglove.Grid"):
        k = int(channel.metadata.get("level", channel.topic.rsplit("_", 1)[-1]))
        cols = int(msg["column_count"])
        data = np.frombuffer(base64.b64decode(msg["data"]), dtype=np.uint8)
        out[k] = (data.reshape(-1, cols)[::-1] == OCCUPIED).copy()
    return out


def read_logs(path: str | os.PathLike) -> list[tuple[str, str]]:
    """``(level name, message)`` of every ``foxglove.Log`` message, in time order."""
    return [
        (_LEVEL_NAMES.get(int(m["level"]), "UNKNOWN"), m["message"])
        for _, m in _iter(path, "foxglove.Log")
    ]


def read_timings(path: str | os.PathLike) -> list[tuple[str, dict[str, float]]]:
    """``(key, seconds per stage)`` of every ``/timings`` message, in time order."""
    return [(m["key"], dict(m["seconds"])) for _, m in _iter(path, "dicpp.Timings")]


def read_config(path: str | os.PathLike) -> str:
    """Text of the ``config.yaml`` attachment.

    Raises
    ------
    McapLogError
        When the file has no such attachment.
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
