"""The one-line errors of the command line, and the overrides users may type plainly.

Whatever the front end refuses is one ``error:`` line (README, "Troubleshooting");
`debugging` says when a full traceback is wanted instead. Hydra needs a few overrides
spelled its way (quoted numeric group options, bracketed lists): `quote_group_numbers`
and `bracket_lists` let users type them plainly. Hydra is imported only where its
exception types are needed, so the module imports without the front end.

Examples
--------
>>> quote_group_numbers(["fov=60,85", "merge=2", "env=B", "fov='60'"])
["fov='60','85'", "merge='2'", 'env=B', "fov='60'"]
>>> bracket_lists(["export=plan,kml", "export=[wpl]", "env=B"])
['export=[plan,kml]', 'export=[wpl]', 'env=B']
"""

from __future__ import annotations

import os
import re

from dicpp.errors import EXIT_REFUSED

__all__ = [
    "DEBUG_VARS",
    "EXIT_FAILED",
    "EXIT_REFUSED",
    "LIST_KEYS",
    "NUMERIC_GROUPS",
    "Refused",
    "bracket_lists",
    "config_error_line",
    "debugging",
    "hydra_error_line",
    "one_line",
    "quote_group_numbers",
]

#: Environment variables that ask for full tracebacks instead of one-line errors.
DEBUG_VARS = ("DICPP_DEBUG", "HYDRA_FULL_ERROR")
#: Exit status of a failed job or sweep (a refused one exits `dicpp.errors.EXIT_REFUSED`).
EXIT_FAILED = 1

#: Config groups whose option names are numbers (fov/60.yaml, merge/1.yaml).
NUMERIC_GROUPS = ("fov", "merge")
_NUMBER = re.compile(r"[0-9][0-9.]*")


def quote_group_numbers(overrides: list[str]) -> list[str]:
    """Quote numeric option names of `NUMERIC_GROUPS`: ``fov=60,85`` -> ``fov='60','85'``.

    Hydra parses an unquoted ``85`` as an int and refuses an int as a config group
    choice, so ``fov=85`` and ``merge=2`` only work quoted; this lets users type them
    plainly. Anything already quoted or using sweep functions is left alone.
    """
    out = []
    for arg in overrides:
        key, sep, value = arg.partition("=")
        if sep and key in NUMERIC_GROUPS and not set(value) & set("'\"()[]{} "):
            value = ",".join(f"'{v}'" if _NUMBER.fullmatch(v) else v for v in value.split(","))
            arg = f"{key}={value}"
        out.append(arg)
    return out


#: Keys whose value is a list, so that ``export=plan,kml`` means one list, not a sweep.
LIST_KEYS = ("export",)


def bracket_lists(overrides: list[str]) -> list[str]:
    """Write comma-separated values of `LIST_KEYS` as Hydra lists: ``export=[plan,kml]``.

    >>> bracket_lists(["export=plan,kml", "export=[wpl]", "env=A,B"])
    ['export=[plan,kml]', 'export=[wpl]', 'env=A,B']
    """
    out = []
    for arg in overrides:
        key, sep, value = arg.partition("=")
        if sep and key.lstrip("+") in LIST_KEYS and not set(value) & set("'\"()[]{} "):
            arg = f"{key}=[{value}]"
        out.append(arg)
    return out


def debugging() -> bool:
    """True when `DEBUG_VARS` ask for tracebacks (set to anything but empty or 0).

    ``DICPP_DEBUG``, when set, decides alone: `dicpp.cli.hydra_app.run` sets it to 0
    for its workers when it sets ``HYDRA_FULL_ERROR`` for its own use.
    """
    for var in DEBUG_VARS:
        value = os.environ.get(var, "").strip()
        if value:
            return value != "0"
    return False


class Refused(BaseException):
    """A configuration or job refused with one line (``line``); exit ``status``.

    A `BaseException`, like `SystemExit`: Hydra turns an `Exception` raised in a
    callback into a warning and goes on, while this must end the run.
    """

    def __init__(self, line: str, status: int = EXIT_REFUSED) -> None:
        super().__init__(line)
        self.line, self.status = line, status


def one_line(e: BaseException) -> str:
    """The message of ``e`` (and of its cause) on one line."""
    parts = []
    for err in (e, e.__cause__):
        if err is not None:
            lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
            text = lines[0] if lines else type(err).__name__
            if text not in parts:
                parts.append(text)
    return "; ".join(parts)


def hydra_error_line(e: BaseException) -> str:
    """One ``error:`` line for what Hydra or OmegaConf refused; an unknown option names the others.

    >>> from hydra.errors import MissingConfigException
    >>> hydra_error_line(MissingConfigException("no", "merge/7", ["1", "2", "whole_map"]))
    'error: merge=7: no such option; the options of merge are 1, 2, whole_map'
    """
    from hydra.errors import MissingConfigException, OverrideParseException
    from omegaconf.errors import OmegaConfBaseException

    if isinstance(e, MissingConfigException) and e.missing_cfg_file and e.options:
        group, _, choice = str(e.missing_cfg_file).rpartition("/")
        options = ", ".join(sorted(str(o) for o in e.options))
        return f"error: {group}={choice}: no such option; the options of {group} are {options}"
    if isinstance(e, OverrideParseException):
        return f"error: {e.override}: cannot parse it ({one_line(e)})"
    if isinstance(e, OmegaConfBaseException):
        return config_error_line(e)
    return f"error: {one_line(e)}"


def config_error_line(e: Exception) -> str:
    """One ``error:`` line for a configuration OmegaConf refused, naming the key when known.

    A missing mandatory value says only "Missing mandatory value: path"; the dotted
    ``full_key`` (``env.path``) tells the user which group it belongs to.
    """
    first = (str(e).splitlines() or [type(e).__name__])[0]
    key = getattr(e, "full_key", None)
    return f"error: {key}: {first}" if key else f"error: {first}"

