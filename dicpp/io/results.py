"""Campaign results as Parquet: one row per configuration, and the waypoints of every tour.

The row schema is fixed by the issue-5 design note (`ROW_SCHEMA`, column name to
pandas dtype, in file order); `write_rows` checks a list of row dicts against it
before anything is written. The waypoint table (`WAYPOINT_SCHEMA`) holds one row
per polyline vertex of every stored tour, keyed by the result row's ``row_key``;
it is built from `dicpp.io.waypoints.waypoint_rows`, so the CSV/JSON exports and
the Parquet table agree vertex for vertex.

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

import math
import os
from collections.abc import Iterable, Mapping
from enum import StrEnum
from pathlib import Path

import numpy as np
import pandas as pd

from dicpp._atomic import atomic_file
from dicpp.errors import ResultsFileError
from dicpp.io.waypoints import waypoint_rows
from dicpp.planning.options import Method
from dicpp.planning.tour import KIND_COVER, KIND_DEPOT, KIND_VIA, Tour
from dicpp.world.environment import Environment

__all__ = [
    "DONE_FILE",
    "MCAP_FILE",
    "ROWS_FILE",
    "WAYPOINTS_FILE",
    "ROW_SCHEMA",
    "ROW_COLUMNS",
    "WAYPOINT_SCHEMA",
    "WAYPOINT_COLUMNS",
    "JobStatus",
    "ResultsFileError",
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

# Name -> pandas dtype, in column order (ISSUE5_DESIGN.md, "Result row schema").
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
    "feasible": "bool",
    "n_points": "int64",
    "n_points_zone1": "int64",
    "n_points_zone2": "int64",
    "sec_sensing": "float64",
    "sec_art_gallery": "float64",
    "sec_theta_star": "float64",
    "sec_tsp": "float64",
    "sec_merge": "float64",
    "sec_total": "float64",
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


class RowStatus(StrEnum):
    """The ``status`` of a result row."""

    ok = "ok"  # a tour that passed `dicpp.planning.tour.validate`
    infeasible = "infeasible"  # a zone cannot be covered from the level (message says where)
    error = "error"  # the tour failed validation and was not stored


class JobStatus(StrEnum):
    """What became of one job (``done.json`` holds ``done``)."""

    done = "done"  # computed in this run
    skipped = "skipped"  # up to date on disk, read back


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
_KIND_CODES = {"depot": KIND_DEPOT, "cover": KIND_COVER, "via": KIND_VIA}


# -- coercion ---------------------------------------------------------------------------


def _coerce_column(values: list, name: str, dtype: str, what: str) -> pd.Series:
    # Per-value checks, so the error names the row and the value rather than pandas' own.
    out: list = []
    for n, v in enumerate(values):
        try:
            out.append(_coerce_value(v, dtype))
        except (TypeError, ValueError):
            raise ResultsFileError(
                f"{what} {n}: column {name!r} expects {dtype}, got {v!r}"
            ) from None
    if dtype == "str":
        return pd.Series(out, dtype="str", name=name)
    return pd.Series(np.array(out, dtype=dtype), name=name)


def _coerce_value(v, dtype: str):
    if dtype == "str":
        if not isinstance(v, str):
            raise TypeError
        return v
    if dtype == "bool":
        if isinstance(v, bool | np.bool_):
            return bool(v)
        raise TypeError
    if dtype == "int64":
        if isinstance(v, bool | np.bool_) or not isinstance(v, int | np.integer):
            # A float 3.0 is accepted only when it is integral (a NaN never is).
            if isinstance(v, float | np.floating) and math.isfinite(v) and float(v).is_integer():
                return int(v)
            raise TypeError
        return int(v)
    if dtype == "float64":
        if isinstance(v, bool | np.bool_) or v is None:
            raise TypeError
        return float(v)
    raise AssertionError(dtype)


def _frame(rows: Iterable[Mapping], schema: dict[str, str], what: str) -> pd.DataFrame:
    rows = list(rows)
    for n, r in enumerate(rows):
        if not isinstance(r, Mapping):
            raise ResultsFileError(f"{what} {n}: expected a mapping, got {type(r).__name__}")
        missing = [c for c in schema if c not in r]
        if missing:
            raise ResultsFileError(f"{what} {n}: missing column {missing[0]!r}")
        extra = [c for c in r if c not in schema]
        if extra:
            raise ResultsFileError(
                f"{what} {n}: unknown column {extra[0]!r} (not in the results schema)"
            )
    cols = {c: _coerce_column([r[c] for r in rows], c, dt, what) for c, dt in schema.items()}
    return pd.DataFrame(cols, columns=list(schema))


def _check_rows(df: pd.DataFrame, what: str) -> None:
    bad = ~df["status"].isin(STATUSES)
    if bad.any():
        n = int(np.argmax(bad.to_numpy()))
        raise ResultsFileError(
            f"{what} {n}: status {df['status'].iloc[n]!r} is not one of {list(STATUSES)}"
        )
    bad = ~df["method"].isin(METHODS)
    if bad.any():
        n = int(np.argmax(bad.to_numpy()))
        raise ResultsFileError(
            f"{what} {n}: method {df['method'].iloc[n]!r} is not one of {list(METHODS)}"
        )
    dup = df["row_key"].duplicated()
    if dup.any():
        n = int(np.argmax(dup.to_numpy()))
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
    """
    df = _frame(rows, ROW_SCHEMA, "result row")
    _check_rows(df, "result row")
    return df


def empty_rows() -> pd.DataFrame:
    """A result table with no rows and the columns and dtypes of `ROW_SCHEMA`."""
    return _frame([], ROW_SCHEMA, "result row")


def _write_parquet(df: pd.DataFrame, path: str | os.PathLike) -> None:
    with atomic_file(path, "wb") as fh:
        df.to_parquet(fh, engine="pyarrow", index=False)


def _read_parquet(path: str | os.PathLike, schema: dict[str, str], what: str) -> pd.DataFrame:
    path = Path(path)
    try:
        df = pd.read_parquet(path, engine="pyarrow")
    except FileNotFoundError:
        raise ResultsFileError(f"{path}: no such file") from None
    except (OSError, ValueError) as e:
        raise ResultsFileError(f"{path}: cannot read {what} Parquet: {e}") from None
    if tuple(df.columns) != tuple(schema):
        missing = [c for c in schema if c not in df.columns]
        extra = [c for c in df.columns if c not in schema]
        detail = (
            f"missing column {missing[0]!r}"
            if missing
            else (f"unknown column {extra[0]!r}" if extra else "columns out of order")
        )
        raise ResultsFileError(f"{path}: not a {what} table ({detail})")
    for c, dt in schema.items():
        want = pd.Series([], dtype="str").dtype if dt == "str" else np.dtype(dt)
        if df[c].dtype != want:
            try:
                df[c] = df[c].astype(want)
            except (TypeError, ValueError):
                raise ResultsFileError(
                    f"{path}: column {c!r} has dtype {df[c].dtype}, expected {dt}"
                ) from None
    return df


def write_rows(rows: Iterable[Mapping] | pd.DataFrame, path: str | os.PathLike) -> None:
    """Check ``rows`` against `ROW_SCHEMA` (see `rows_frame`) and write them as Parquet.

    A DataFrame is checked row by row like a list of dicts. Nothing is written
    when a row is bad; the file is replaced atomically.
    """
    if isinstance(rows, pd.DataFrame):
        rows = rows.to_dict("records")
    _write_parquet(rows_frame(rows), path)


def read_rows(path: str | os.PathLike) -> pd.DataFrame:
    """The result rows of a Parquet file written by `write_rows`, with the schema's dtypes."""
    return _read_parquet(path, ROW_SCHEMA, "result rows")


# -- waypoints --------------------------------------------------------------------------


def tour_waypoints_frame(env: Environment, tour: Tour, row_key: str) -> pd.DataFrame:
    """The waypoints of ``tour`` as rows of `WAYPOINT_SCHEMA`, all keyed ``row_key``.

    ``seq`` is the vertex index along the polyline (depot to depot), the other
    columns are those of `dicpp.io.waypoints.waypoint_rows` (cells and metres,
    y pointing south from the top-left map corner).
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
    return _frame(rows, WAYPOINT_SCHEMA, f"waypoint of {row_key!r}")


def empty_waypoints() -> pd.DataFrame:
    """A waypoint table with no rows and the columns and dtypes of `WAYPOINT_SCHEMA`."""
    return _frame([], WAYPOINT_SCHEMA, "waypoint")


def _check_waypoints(df: pd.DataFrame, what: str) -> pd.DataFrame:
    if tuple(df.columns) != WAYPOINT_COLUMNS:
        missing = [c for c in WAYPOINT_COLUMNS if c not in df.columns]
        extra = [c for c in df.columns if c not in WAYPOINT_COLUMNS]
        detail = f"missing column {missing[0]!r}" if missing else f"unknown column {extra[0]!r}"
        if not missing and not extra:
            detail = "columns out of order"
        raise ResultsFileError(f"{what}: not a waypoint table ({detail})")
    bad = ~df["kind"].isin(tuple(_KIND_CODES))
    if bad.any():
        n = int(np.argmax(bad.to_numpy()))
        raise ResultsFileError(f"{what}: row {n} has unknown kind {df['kind'].iloc[n]!r}")
    dup = df.duplicated(["row_key", "seq"])
    if dup.any():
        n = int(np.argmax(dup.to_numpy()))
        raise ResultsFileError(
            f"{what}: row {n} repeats seq {int(df['seq'].iloc[n])} of {df['row_key'].iloc[n]!r}"
        )
    return df


def write_waypoints(frames: Iterable[pd.DataFrame], path: str | os.PathLike) -> None:
    """Concatenate waypoint frames (from `tour_waypoints_frame`) and write them as Parquet.

    An empty ``frames`` writes an empty table with the schema's columns.
    """
    frames = [f for f in frames if len(f)]
    df = pd.concat(frames, ignore_index=True) if frames else empty_waypoints()
    df = _check_waypoints(df, str(path))
    df = _frame(df.to_dict("records"), WAYPOINT_SCHEMA, "waypoint")
    _write_parquet(df, path)


def read_waypoints(path: str | os.PathLike) -> pd.DataFrame:
    """The waypoint table of a Parquet file written by `write_waypoints`."""
    df = _read_parquet(path, WAYPOINT_SCHEMA, "waypoint")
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
