"""The ``dicpp`` command (installed by ``pip install dicpp-uav``): plan, campaign, show,
import, report, publish, export, tutorial.

Usage::

    dicpp [-q | -v] SUBCOMMAND ...                    quieter (warnings only) or debug logs
    dicpp --version                                   the version (dicpp plan --version too)
    dicpp plan env=B fov=85 merge=2                   one configuration (like run.py)
    dicpp plan env=custom env.path=DIR merge=whole_map
    dicpp campaign env=A,B fov=60,85 merge=1,2        a sweep (like run.py -m)
    dicpp campaign campaign=thesis                    the thesis campaign (24 jobs)
    dicpp show A [--out A.png]                        draw a map (built-in or a folder)
    dicpp import geotiff|footprints|ros ... --out DIR real maps in (dicpp.world.importers)
    dicpp report RESULTS_DIR [--out DIR]              the report from stored results
    dicpp report --raw results/raw --out DIR          the report from the raw rows
    dicpp publish RUNS_DIR RAW_DIR [CAMPAIGN ...]     finished jobs' records to the raw rows
    dicpp export JOB_DIR [--formats plan,wpl,kml,kmz,geojson] [--row LABEL] [--out DIR]
    dicpp tutorial [--out DIR]                        the tutorial's surface model (needs [geo])

``plan`` and ``campaign`` take Hydra overrides of the configuration shipped inside the
package (``dicpp/conf``, the repository's ``conf/``), so they work from any folder and
write below ``./results`` unless ``paths.results_dir=...`` says otherwise; ``dicpp plan
--help`` lists every config group and key. Every command lives in this package:
``show`` and ``import`` in `dicpp.cli.world` (also ``python -m dicpp.world``), ``report``
in `dicpp.cli.report` (also ``python -m dicpp.report``), ``publish`` in
`dicpp.cli.publish`, ``tutorial`` in
`dicpp.cli.tutorial` (also ``python -m dicpp.tutorial``), ``export`` in
`dicpp.cli.export` (also ``python -m dicpp.campaign.export``). Each names
itself in its help as it was invoked (``dicpp report`` here), prints its help as plain
text (`dicpp.cli._help`), and refuses bad input with one ``error:`` line and exit
status 2 (`dicpp.errors.refusing`).

Results (tables, the paths written) go to stdout, log lines to stderr, at the level
``-q`` / ``-v`` set on the ``dicpp`` logger (`dicpp.cli._logs`); Hydra's own switches
(``hydra/job_logging=disabled``, ``hydra.verbose=true``) work on ``plan`` and
``campaign`` as on ``run.py``.

The Hydra app (`dicpp.cli.hydra_app`) is the one ``run.py`` runs on the repository's
conf/: the same job, the same one-line errors. This package imports Hydra (and the
campaign) only inside the functions that use them, so it imports without the front
end, like the library, and ``dicpp show`` does not load the campaign.

Examples
--------
>>> main(["--help"])  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
SystemExit: 0
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dicpp import __version__, install_hint
from dicpp.cli._help import plain_help
from dicpp.cli._logs import console_logging, hydra_overrides, level_of
from dicpp.errors import FileFormatError, MissingDependencyError, refusing

__all__ = ["CONF_DIR", "VERSION", "main"]

#: The Hydra configuration shipped with the package (dicpp/conf: the repository's conf/).
CONF_DIR = Path(__file__).resolve().parents[1] / "conf"
_HYDRA = {"plan": "one configuration (Hydra overrides, like run.py)",
          "campaign": "a sweep over comma-separated values (like run.py -m)"}
#: The subcommands that run in this process (their own argparse command lines).
_OTHERS = ("show", "import", "report", "publish", "export", "tutorial")
#: What ``--version`` prints (``dicpp plan --version`` too, not Hydra's version).
VERSION = f"dicpp {__version__}"


def _run_hydra(command: str, overrides: list[str], level: str | None = None) -> int:
    """``dicpp plan|campaign OVERRIDES``: the shipped configuration through Hydra."""
    if "--version" in overrides:   # Hydra's app would print Hydra's version
        print(VERSION)
        return 0
    try:
        import hydra  # noqa: F401
    except ImportError as e:
        raise MissingDependencyError(
            f"dicpp {command}: cannot import Hydra ({e}); {install_hint('campaign')}") from None
    if not (CONF_DIR / "config.yaml").is_file():
        raise FileFormatError(f"{CONF_DIR}: the packaged configuration is missing")
    from dicpp.cli.hydra_app import run

    if any(a in ("-h", "--help") for a in overrides):
        print(f"usage: dicpp {command} [GROUP=OPTION | KEY=VALUE ...]\n\n{_HYDRA[command]}.\n"
              "Every config group and key follows, with its default (Hydra's help).\n")
        overrides = ["--help", "hydra.help.app_name=dicpp"]
    sweep = ["-m"] if command == "campaign" else []
    return run(sweep + overrides + hydra_overrides(level), CONF_DIR, prog=f"dicpp {command}")


def _export(argv: list[str]) -> int:
    """``dicpp export``: `dicpp.cli.export`, the command line of `dicpp.campaign.export`."""
    from dicpp.cli.export import main as export_main

    return export_main(argv, prog="dicpp export")


def _options() -> argparse.ArgumentParser:
    """The options of ``dicpp`` itself, given before the subcommand."""
    p = argparse.ArgumentParser(prog="dicpp", add_help=False)
    p.add_argument("--version", action="version", version=VERSION,
                   help="print the version of dicpp and exit")
    loud = p.add_mutually_exclusive_group()
    loud.add_argument("-q", "--quiet", action="store_true",
                      help="log warnings and errors only (on stderr)")
    loud.add_argument("-v", "--verbose", action="store_true",
                      help="log debugging lines too (on stderr)")
    return p


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="dicpp", parents=[_options()], description=__doc__.split("\n\n")[0],
        epilog="dicpp SUBCOMMAND --help lists the options of each. Results go to stdout, "
               "log lines to stderr.")
    sub = p.add_subparsers(dest="command", metavar="SUBCOMMAND", required=True)
    for name, text in _HYDRA.items():
        s = sub.add_parser(name, help=text, add_help=False)
        s.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. env=B fov=85 merge=2")
    sub.add_parser("show", help="draw a map's levels and zones (built-in name or folder)",
                   add_help=False)
    sub.add_parser("import", help="write a dicpp map folder from a GeoTIFF surface model, "
                                  "GeoJSON footprints or ROS maps", add_help=False)
    sub.add_parser("report", help="tables, charts and tour figures from stored results",
                   add_help=False)
    sub.add_parser("publish", help="the finished jobs' records (rows, waypoints, done.json, "
                                   "config) into the raw rows", add_help=False)
    sub.add_parser("export", help="mission files (.plan, WPL, KML, GeoJSON) of a stored job",
                   add_help=False)
    sub.add_parser("tutorial", help="write the tutorial's surface model (GeoTIFFs) into a "
                                    "folder and print the next steps", add_help=False)
    return plain_help(p)


def _split(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """(dicpp's own options, the subcommand and its arguments)."""
    i = 0
    while i < len(argv) and argv[i].startswith("-") and argv[i] not in ("-h", "--help"):
        i += 1
    return _options().parse_args(argv[:i]), argv[i:]


def _dispatch(command: str, rest: list[str]) -> int:
    if command in ("show", "import"):
        from dicpp.cli.world import main as world_main

        return world_main([command, *rest], prog="dicpp")
    if command == "report":
        from dicpp.cli.report import main as report_main

        return report_main(rest, prog="dicpp report")
    if command == "publish":
        from dicpp.cli.publish import main as publish_main

        return publish_main(rest, prog="dicpp publish")
    if command == "tutorial":
        from dicpp.cli.tutorial import main as tutorial_main

        return tutorial_main(rest, prog="dicpp tutorial")
    return _export(rest)


@refusing
def main(argv: list[str] | None = None) -> int:
    """Run ``dicpp``; return the exit status."""
    opts, argv = _split(list(sys.argv[1:] if argv is None else argv))
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in (*_HYDRA, *_OTHERS):
        _parser().parse_args(argv)          # prints the help or the usage error and exits
        return 2
    level = level_of(opts.quiet, opts.verbose)
    command, rest = argv[0], argv[1:]
    if command in _HYDRA:
        return _run_hydra(command, rest, level)   # Hydra's job logging: conf/hydra
    with console_logging(level):
        return _dispatch(command, rest)


if __name__ == "__main__":
    sys.exit(main())
