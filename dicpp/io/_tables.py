"""Schema-checked tables: plain row values coerced to a fixed schema, and their Parquet files.

A schema maps each column name to one of the pandas dtypes ``str``, ``int64``,
``float64``, ``bool`` and the nullable ``Int64`` (an integer or <NA>), in column
order. `frame` checks every row and value in Python before pandas sees them, so an
error names the row and the value rather than a pandas message; `read_parquet` checks
a file's columns and restores the dtypes. `dicpp.io.results` defines the two tables
(result rows and waypoints) on top.

Examples
--------
>>> frame([{"a": 1, "b": "x"}], {"a": "float64", "b": "str"}, "row").dtypes.astype(str).tolist()
['float64', 'str']
>>> frame([{"a": None}], {"a": "float64"}, "row")
Traceback (most recent call last):
...
dicpp.errors.ResultsFileError: row 0: column 'a' expects float64, got None
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from dicpp._atomic import atomic_file
from dicpp.errors import ResultsFileError

__all__ = ["column_mismatch", "first_true", "frame", "read_parquet", "write_parquet"]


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
    if dtype == "Int64":
        return pd.Series(pd.array(out, dtype="Int64"), name=name)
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
    if dtype == "Int64":
        if v is None or v is pd.NA:
            return pd.NA  # a count not known
        return _coerce_value(v, "int64")
    raise AssertionError(dtype)


def frame(rows: Iterable[Mapping], schema: dict[str, str], what: str) -> pd.DataFrame:
    """``rows`` (mappings with exactly the schema's columns) as a DataFrame of its dtypes.

    Raises
    ------
    ResultsFileError
        ``"<what> <n>: ..."`` for the first row that is not a mapping, lacks or adds
        a column, or holds a value of the wrong type (a float for an int64 column
        only when integral; None never).
    """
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


def first_true(mask: pd.Series) -> int | None:
    """Position of the first True of a row mask, or None."""
    return int(np.argmax(mask.to_numpy())) if mask.any() else None


def write_parquet(df: pd.DataFrame, path: str | os.PathLike) -> None:
    """Write ``df`` as Parquet (pyarrow, no index), atomically."""
    with atomic_file(path, "wb") as fh:
        df.to_parquet(fh, engine="pyarrow", index=False)


def column_mismatch(columns: Iterable[str], expected: tuple[str, ...]) -> str:
    """What is wrong with a table's columns: '' when they are ``expected``, in order."""
    columns = tuple(columns)
    if columns == expected:
        return ""
    missing = [c for c in expected if c not in columns]
    extra = [c for c in columns if c not in expected]
    if missing:
        return f"missing column {missing[0]!r}"
    return f"unknown column {extra[0]!r}" if extra else "columns out of order"


def _dtype(dt: str):
    if dt == "str":
        return pd.Series([], dtype="str").dtype
    return pd.Int64Dtype() if dt == "Int64" else np.dtype(dt)


def read_parquet(
    path: str | os.PathLike, schema: dict[str, str], what: str, later: tuple[str, ...] = ()
) -> pd.DataFrame:
    """A Parquet table with exactly the columns of ``schema``, cast to its dtypes.

    ``later`` names ``Int64`` columns added to the schema after files were written: a
    file that lacks exactly those (every one of them, and nothing else) is read with
    them filled with <NA>, in their schema places.

    Raises
    ------
    ResultsFileError
        When the file is missing or unreadable, its columns differ from the schema's
        (``what`` names the table in the message) or a column cannot take its dtype.
    """
    path = Path(path)
    try:
        df = pd.read_parquet(path, engine="pyarrow")
    except FileNotFoundError:
        raise ResultsFileError(f"{path}: no such file") from None
    except (OSError, ValueError) as e:
        raise ResultsFileError(f"{path}: cannot read {what} Parquet: {e}") from None
    older = tuple(c for c in schema if c not in later)
    if later and tuple(df.columns) == older:  # written before the ``later`` columns
        for c in later:
            df[c] = pd.array([pd.NA] * len(df), dtype="Int64")
        df = df[list(schema)]
    detail = column_mismatch(df.columns, tuple(schema))
    if detail:
        raise ResultsFileError(f"{path}: not a {what} table ({detail})")
    for c, dt in schema.items():
        want = _dtype(dt)
        if df[c].dtype != want:
            try:
                df[c] = df[c].astype(want)
            except (TypeError, ValueError):
                raise ResultsFileError(
                    f"{path}: column {c!r} has dtype {df[c].dtype}, expected {dt}"
                ) from None
    return df
