"""dicpp: divide-et-impera coverage path planning for a UAV with a conic camera.

The library is pure: no configuration framework, no printing. The manual (docs/,
``make docs``) describes the command-line entry points.

The package imports as ``dicpp`` and installs as the distribution `DISTRIBUTION`
(``dicpp`` on the package index is an unrelated project); `install_hint` is the pip
command an error message gives for a missing extra.

Examples
--------
>>> DISTRIBUTION
'dicpp-uav'
>>> install_hint("geo")
"pip install 'dicpp-uav[geo]'"
>>> __version__ != ""
True
"""

from importlib import metadata as _metadata
from pathlib import Path as _Path

from dicpp.errors import DicppError

#: The distribution's name on the package index (``[project] name`` in pyproject.toml).
DISTRIBUTION = "dicpp-uav"


def install_hint(extra: str | None = None) -> str:
    """The pip command that installs the distribution, with ``extra`` when given.

    Quoted, because zsh reads unquoted brackets as a pattern.

    Parameters
    ----------
    extra : str, optional
        An extra of pyproject.toml: ``campaign``, ``geo`` or ``all``.

    Examples
    --------
    >>> install_hint()
    'pip install dicpp-uav'
    >>> install_hint("campaign")
    "pip install 'dicpp-uav[campaign]'"
    """
    return f"pip install '{DISTRIBUTION}[{extra}]'" if extra else f"pip install {DISTRIBUTION}"


def _version() -> str:
    """The installed distribution's version, else the checkout's pyproject.toml, else unknown.

    A checkout run without installing it (``PYTHONPATH``), or from an environment whose
    editable install predates a rename, still records its real version in the results
    (``dicpp_version``, compared when a campaign resumes).
    """
    try:
        return _metadata.version(DISTRIBUTION)
    except _metadata.PackageNotFoundError:
        pass
    import tomllib

    pyproject = _Path(__file__).resolve().parent.parent / "pyproject.toml"
    try:
        project = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]
    except (OSError, ValueError, KeyError, TypeError):
        return "unknown"
    if project.get("name") != DISTRIBUTION:  # some other project's file next to the package
        return "unknown"
    return str(project.get("version", "unknown"))


__version__ = _version()

__all__ = ["DISTRIBUTION", "DicppError", "__version__", "install_hint"]
