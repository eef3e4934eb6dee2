"""Campaign results as Parquet: one row per configuration, and the waypoints of every tour.

The row schema is fixed (`ROW_SCHEMA`, column name to pandas dtype, in file
order): the row's key and configuration, the plan's numbers, the seconds of every
`dicpp.planning.options.Stage`, the TSP's outcome, provenance and a `RowStatus`
with its message. `write_rows` checks a list of row dicts against it before
anything is written. The waypoint table (`WAYPOINT_SCHEMA`) holds one row
per polyline vertex of every stored tour, keyed by the result row's ``row_key``;
it is built from `dicpp.io.waypoints.waypoint_rows`, so the CSV/JSON exports and
the Parquet table agree vertex for vertex. The value checks and the Parquet
reading are those of any schema-checked table (``dicpp.io._tables``).

Every writer is atomic (`dicpp._atomic`): a failed write leaves the earlier
file, if any, untouched.

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np
>>> from dicpp.world import Environment
>>> from dicpp.planning.tour import PointTable, tour_from_sequence
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
>>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
>>> wp = tour_waypoints_frame(env, tour, "tiny|60|merge1|1|1|0")
>>> wp[["seq", "kind", "level", "x_m", "z_m"]].values.tolist()
[[0, 'depot', 0, 1.0, 0.0], [1, 'cover', 1, 5.0, 2.0], [2, 'depot', 0, 1.0, 0.0]]
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_waypoints([wp], d / "waypoints.parquet")
>>> read_waypoints(d / "waypoints.parquet").equals(wp)
True
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from enum import StrEnum

import numpy as np
import pandas as pd

from dicpp.errors import ResultsFileError
from dicpp.io import _tables
from dicpp.io.waypoints import KIND_NAMES, waypoint_rows
from dicpp.planning.options import WORK_KEYS, Method, Stage
from dicpp.planning.tour import Tour
from dicpp.world.environment import Environment

__all__ = [
    "DONE_FILE",
    "MCAP_FILE",
    "ROWS_FILE",
    "WAYPOINTS_FILE",
    "ROW_SCHEMA",
    "ROW_COLUMNS",
    "WORK_COLUMNS",
    "WAYPOINT_SCHEMA",
    "WAYPOINT_COLUMNS",
    "JobStatus",
    "RowStatus",
    "rows_frame",
    "empty_rows",
    "write_rows",
    "read_rows",
    "tour_waypoints_frame",
    "empty_waypoints",
    "write_waypoints",
    "read_waypoints",
    "tour_from_waypoints",
]

#: The files of one job's folder (`dicpp.campaign.run_job` writes them, `dicpp.campaign.store`
#: and the report read them); ``done.json`` is written last.
ROWS_FILE = "rows.parquet"
WAYPOINTS_FILE = "waypoints.parquet"
MCAP_FILE = "log.mcap"
DONE_FILE = "done.json"

# Name -> pandas dtype, in column order. The timing columns are sec_<stage> for every
# planning stage, in pipeline order, then the job's total. ``flight_s`` is the tour's
# estimated flight time in seconds (`dicpp.planning.flight.tour_flight_time`: vertical
# takeoff and landing at the depot, the job's speeds and hold per photo; NaN without
# a tour). ``coverage`` is the share of the map's required ground cells the tour sees
# (1 for every tour that passed validation; below 1 only for the survey-grid baseline,
# which does not aim at full coverage; NaN without a tour). ``n_zones`` is the number of
# zones the tour was planned over (1 for the whole map and the survey grid, 2 for the
# thesis's divisions), ``zone_levels`` the level h of each zone in the division's zone
# order, comma-separated ("5,4,2"; a whole-map row's one level), and ``division`` names
# the division: "manual" (the map's own), "none" (undivided) or the name of the
# candidate an automatic search chose (`dicpp.world.division_candidates`). The
# ``work_<stage>_<what>`` columns are deterministic work counts beside the seconds
# (`dicpp.planning.options.WORK_KEYS`; <NA> where a planner does not count them, or in
# rows written before they existed).
ROW_SCHEMA: dict[str, str] = {
    "row_key": "str",
    "campaign": "str",
    "job": "str",
    "env": "str",
    "alpha_deg": "float64",
    "method": "str",
    "single_level": "int64",
    "two_level": "int64",
    "cost": "float64",
    "cost_m": "float64",
    "length": "float64",
    "flight_s": "float64",
    "coverage": "float64",
    "feasible": "bool",
    "n_points": "int64",
    "n_points_zone1": "int64",
    "n_points_zone2": "int64",
    "n_zones": "int64",
    "zone_levels": "str",
    "division": "str",
    **{f"sec_{stage}": "float64" for stage in Stage},
    "sec_total": "float64",
    **{f"work_{key}": "Int64" for key in WORK_KEYS},
    "cold_stages": "str",
    "tsp_solver": "str",
    "tsp_gap": "float64",
    "tsp_optimal": "bool",
    "seed": "int64",
    "config_hash": "str",
    "dicpp_version": "str",
    "git_rev": "str",
    "machine_cores": "int64",
    "machine_cpu": "str",
    "status": "str",
    "message": "str",
}
ROW_COLUMNS: tuple[str, ...] = tuple(ROW_SCHEMA)

#: The work-count columns (nullable Int64, after the seconds): files written before they
#: existed lack exactly these and are read with <NA> in them (`read_rows`).
WORK_COLUMNS: tuple[str, ...] = tuple(f"work_{key}" for key in WORK_KEYS)


class RowStatus(StrEnum):
    """The ``status`` of a result row."""

    ok = "ok"  # a tour that passed `dicpp.planning.tour.validate`
    infeasible = "infeasible"  # a zone cannot be covered from the level (message says where)
    error = "error"  # the tour failed validation and was not stored
    pruned = "pruned"  # a lower bound showed the pair cannot beat the best (message: both)


class JobStatus(StrEnum):
    """What became of one job (``done.json`` holds ``done``)."""

    done = "done"  # computed in this run
    skipped = "skipped"  # up to date on disk, read back


#: What a row's ``status`` and ``method`` may be: the enums' members, never copies.
STATUSES = tuple(RowStatus)
METHODS = tuple(Method)

WAYPOINT_SCHEMA: dict[str, str] = {
    "row_key": "str",
    "seq": "int64",
    "kind": "str",
    "level": "int64",
    "x": "float64",
    "y": "float64",
    "z": "float64",
    "x_m": "float64",
    "y_m": "float64",
    "z_m": "float64",
}
WAYPOINT_COLUMNS: tuple[str, ...] = tuple(WAYPOINT_SCHEMA)
_KIND_CODES = {name: code for code, name in KIND_NAMES.items()}


def _check_rows(df: pd.DataFrame, what: str) -> None:
    for column, allowed in (("status", STATUSES), ("method", METHODS)):
        n = _tables.first_true(~df[column].isin(allowed))
        if n is not None:
            listed = [str(v) for v in allowed]  # plain strings, not the enums' reprs
            raise ResultsFileError(
                f"{what} {n}: {column} {df[column].iloc[n]!r} is not one of {listed}"
            )
    n = _tables.first_true(df["row_key"].duplicated())
    if n is not None:
        raise ResultsFileError(f"{what} {n}: duplicate row_key {df['row_key'].iloc[n]!r}")


def rows_frame(rows: Iterable[Mapping]) -> pd.DataFrame:
    """Result rows as a DataFrame with exactly the columns and dtypes of `ROW_SCHEMA`.

    Strings are pandas' default ``str`` dtype, numbers ``int64``/``float64``, flags
    ``bool``. Integral floats are accepted for integer columns; ``None`` is
    rejected everywhere (an infeasible row carries ``cost=float("nan")``).

    Raises
    ------
    ResultsFileError
        Naming the row and the first missing, unknown or mistyped column, an
        unknown status or method, or a duplicate ``row_key``.

    Examples
    --------
    >>> plain = {"str": "", "float64": 0.5, "int64": 1, "bool": True, "Int64": 3}
    >>> row = {c: plain[dt] for c, dt in ROW_SCHEMA.items()} | {"method": "merge1", "status": "ok"}
    >>> rows_frame([row])[["method", "cost", "seed", "feasible"]].values.tolist()
    [['merge1', 0.5, 1, True]]
    >>> rows_frame([row, row | {"status": "done"}])
    Traceback (most recent call last):
    ...
    dicpp.errors.ResultsFileError: result row 1: status 'done' is not one of ['ok', ...]
    """
    df = _tables.frame(rows, ROW_SCHEMA, "result row")
    _check_rows(df, "result row")
    return df


def empty_rows() -> pd.DataFrame:
    """A result table with no rows and the columns and dtypes of `ROW_SCHEMA`.

    Examples
    --------
    >>> df = empty_rows()
    >>> len(df), tuple(df.columns) == ROW_COLUMNS, str(df["n_points"].dtype)
    (0, True, 'int64')
    """
    return _tables.frame([], ROW_SCHEMA, "result row")


def write_rows(rows: Iterable[Mapping] | pd.DataFrame, path: str | os.PathLike) -> None:
    """Check ``rows`` against `ROW_SCHEMA` (see `rows_frame`) and write them as Parquet.

    A DataFrame is checked row by row like a list of dicts. Nothing is written
    when a row is bad; the file is replaced atomically.

    Raises
    ------
    ResultsFileError
        As `rows_frame`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> plain = {"str": "", "float64": 0.5, "int64": 1, "bool": True, "Int64": 3}
    >>> row = {c: plain[dt] for c, dt in ROW_SCHEMA.items()} | {"method": "merge1", "status": "ok"}
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rows.parquet"
    >>> write_rows([row], path)
    >>> read_rows(path).to_dict("records") == [row]
    True
    """
    if isinstance(rows, pd.DataFrame):
        rows = rows.to_dict("records")
    _tables.write_parquet(rows_frame(rows), path)


def read_rows(path: str | os.PathLike) -> pd.DataFrame:
    """The result rows of a Parquet file written by `write_rows`, with the schema's dtypes.

    Raises
    ------
    ResultsFileError
        When the file is missing, not Parquet, or its columns are not `ROW_COLUMNS`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rows.parquet"
    >>> write_rows([], path)
    >>> df = read_rows(path)
    >>> len(df), str(df["cost"].dtype), str(df["feasible"].dtype)
    (0, 'float64', 'bool')
    """
    return _tables.read_parquet(path, ROW_SCHEMA, "result rows", later=WORK_COLUMNS)


# -- waypoints --------------------------------------------------------------------------


def tour_waypoints_frame(env: Environment, tour: Tour, row_key: str) -> pd.DataFrame:
    """The waypoints of ``tour`` as rows of `WAYPOINT_SCHEMA`, all keyed ``row_key``.

    ``seq`` is the vertex index along the polyline (depot to depot), the other
    columns are those of `dicpp.io.waypoints.waypoint_rows` (cells and metres,
    y pointing south from the top-left map corner).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> wp = tour_waypoints_frame(env, tour, "k")
    >>> wp[["row_key", "seq", "kind", "x", "y_m"]].values.tolist()
    [['k', 0, 'depot', 0.5, 1.0], ['k', 1, 'cover', 2.5, 5.0], ['k', 2, 'depot', 0.5, 1.0]]
    """
    rows = [
        {
            "row_key": row_key,
            "seq": r["index"],
            "kind": r["kind"],
            "level": r["level"],
            **{c: r[c] for c in ("x", "y", "z", "x_m", "y_m", "z_m")},
        }
        for r in waypoint_rows(env, tour)
    ]
    return _tables.frame(rows, WAYPOINT_SCHEMA, f"waypoint of {row_key!r}")


def empty_waypoints() -> pd.DataFrame:
    """A waypoint table with no rows and the columns and dtypes of `WAYPOINT_SCHEMA`.

    Examples
    --------
    >>> df = empty_waypoints()
    >>> len(df), tuple(df.columns) == WAYPOINT_COLUMNS, str(df["seq"].dtype)
    (0, True, 'int64')
    """
    return _tables.frame([], WAYPOINT_SCHEMA, "waypoint")


def _check_waypoints(df: pd.DataFrame, what: str) -> pd.DataFrame:
    detail = _tables.column_mismatch(df.columns, WAYPOINT_COLUMNS)
    if detail:
        raise ResultsFileError(f"{what}: not a waypoint table ({detail})")
    n = _tables.first_true(~df["kind"].isin(tuple(_KIND_CODES)))
    if n is not None:
        raise ResultsFileError(f"{what}: row {n} has unknown kind {df['kind'].iloc[n]!r}")
    n = _tables.first_true(df.duplicated(["row_key", "seq"]))
    if n is not None:
        raise ResultsFileError(
            f"{what}: row {n} repeats seq {int(df['seq'].iloc[n])} of {df['row_key'].iloc[n]!r}"
        )
    return df


def write_waypoints(frames: Iterable[pd.DataFrame], path: str | os.PathLike) -> None:
    """Concatenate waypoint frames (from `tour_waypoints_frame`) and write them as Parquet.

    An empty ``frames`` writes an empty table with the schema's columns.

    Raises
    ------
    ResultsFileError
        When a frame is not a waypoint table, has an unknown kind or repeats a
        ``(row_key, seq)``; nothing is written then.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "waypoints.parquet"
    >>> write_waypoints([tour_waypoints_frame(env, tour, k) for k in ("a", "b")], path)
    >>> read_waypoints(path).groupby("row_key").size().to_dict()
    {'a': 3, 'b': 3}
    """
    frames = [f for f in frames if len(f)]
    df = pd.concat(frames, ignore_index=True) if frames else empty_waypoints()
    df = _check_waypoints(df, str(path))
    df = _tables.frame(df.to_dict("records"), WAYPOINT_SCHEMA, "waypoint")
    _tables.write_parquet(df, path)


def read_waypoints(path: str | os.PathLike) -> pd.DataFrame:
    """The waypoint table of a Parquet file written by `write_waypoints`.

    Raises
    ------
    ResultsFileError
        When the file is missing, not Parquet or not a waypoint table.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "waypoints.parquet"
    >>> write_waypoints([], path)
    >>> tuple(read_waypoints(path).columns) == WAYPOINT_COLUMNS
    True
    """
    df = _tables.read_parquet(path, WAYPOINT_SCHEMA, "waypoint")
    return _check_waypoints(df, str(path))


def tour_from_waypoints(frame: pd.DataFrame, row_key: str) -> tuple[np.ndarray, np.ndarray]:
    """The voxel polyline and kinds of one tour of a waypoint table.

    Returns
    -------
    polyline : ndarray of int64, shape (p, 3)
        Voxels (level, row, col) in flight order, as `Tour.polyline`
        (row = y - 0.5, col = x - 0.5, both exact in binary floating point).
    kinds : ndarray of uint8, shape (p,)
        `KIND_DEPOT`, `KIND_COVER` or `KIND_VIA`, as `Tour.kinds`.

    Raises
    ------
    KeyError
        When the table has no waypoint for ``row_key``.
    ResultsFileError
        When its ``seq`` values are not 0..p-1 or a position is not a cell centre.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny")
    >>> tour = tour_from_sequence(PointTable.build(env, [[1, 2, 2]]), [1], zone="all")
    >>> poly, kinds = tour_from_waypoints(tour_waypoints_frame(env, tour, "k"), "k")
    >>> poly.tolist(), kinds.tolist()
    ([[0, 0, 0], [1, 2, 2], [0, 0, 0]], [0, 1, 0])
    """
    sub = frame[frame["row_key"] == row_key].sort_values("seq", kind="stable")
    if sub.empty:
        raise KeyError(f"no waypoints for row_key {row_key!r}")
    seq = sub["seq"].to_numpy(dtype=np.int64)
    if not np.array_equal(seq, np.arange(len(seq))):
        raise ResultsFileError(f"waypoints of {row_key!r}: seq is not 0..{len(seq) - 1}")
    col = sub["x"].to_numpy(dtype=np.float64) - 0.5
    row = sub["y"].to_numpy(dtype=np.float64) - 0.5
    if not (np.array_equal(col, np.round(col)) and np.array_equal(row, np.round(row))):
        raise ResultsFileError(f"waypoints of {row_key!r}: x, y are not cell centres")
    poly = np.stack(
        [sub["level"].to_numpy(dtype=np.int64), row.astype(np.int64), col.astype(np.int64)],
        axis=1,
    )
    kinds = np.array([_KIND_CODES[k] for k in sub["kind"].tolist()], dtype=np.uint8)
    return poly, kinds
