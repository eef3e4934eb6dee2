"""The ``dicpp`` command (installed by ``pip install .``): plan, campaign, show, import, report,
publish, export.

Usage::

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

``plan`` and ``campaign`` take Hydra overrides of the configuration shipped inside the
package (``dicpp/conf``, the repository's ``conf/``), so they work from any folder and
write below ``./results`` unless ``paths.results_dir=...`` says otherwise; ``dicpp plan
--help`` lists every config group and key. Every command lives in this package:
``show`` and ``import`` in `dicpp.cli.world` (also ``python -m dicpp.world``), ``report``
in `dicpp.cli.report` (also ``python -m dicpp.report``), ``publish`` in
`dicpp.cli.publish`; ``export`` is the command line
of `dicpp.campaign.export` (also ``python -m dicpp.campaign.export``). Each names
itself in its help as it was invoked (``dicpp report`` here), and each refuses bad
input with one ``error:`` line and exit status 2 (`dicpp.errors.refusing`).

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

from dicpp.errors import FileFormatError, MissingDependencyError, refusing

__all__ = ["CONF_DIR", "main"]

#: The Hydra configuration shipped with the package (dicpp/conf: the repository's conf/).
CONF_DIR = Path(__file__).resolve().parents[1] / "conf"
_HYDRA = {"plan": "one configuration (Hydra overrides, like run.py)",
          "campaign": "a sweep over comma-separated values (like run.py -m)"}


def _run_hydra(command: str, overrides: list[str]) -> int:
    """``dicpp plan|campaign OVERRIDES``: the shipped configuration through Hydra."""
    try:
        import hydra  # noqa: F401
    except ImportError as e:
        raise MissingDependencyError(
            f"dicpp {command}: cannot import Hydra ({e}); install dicpp[campaign]") from None
    if not (CONF_DIR / "config.yaml").is_file():
        raise FileFormatError(f"{CONF_DIR}: the packaged configuration is missing")
    from dicpp.cli.hydra_app import run

    if any(a in ("-h", "--help") for a in overrides):
        print(f"usage: dicpp {command} [GROUP=OPTION | KEY=VALUE ...]\n\n{_HYDRA[command]}.\n"
              "Every config group and key follows, with its default (Hydra's help).\n")
        overrides = ["--help", "hydra.help.app_name=dicpp"]
    sweep = ["-m"] if command == "campaign" else []
    return run(sweep + overrides, CONF_DIR, prog=f"dicpp {command}")


def _export(argv: list[str]) -> int:
    """``dicpp export``: the command line of `dicpp.campaign.export` (every option is its)."""
    from dicpp.campaign.export import main as export_main

    return export_main(argv, prog="dicpp export")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="dicpp", description=__doc__.split("\n\n")[0].replace(
        "\n", " "), epilog="`dicpp SUBCOMMAND --help` lists the options of each.")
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
    return p


@refusing
def main(argv: list[str] | None = None) -> int:
    """Run ``dicpp``; return the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in (
            *_HYDRA, "show", "import", "report", "publish", "export"):
        _parser().parse_args(argv)          # prints the help or the usage error and exits
        return 2
    command, rest = argv[0], argv[1:]
    if command in _HYDRA:
        return _run_hydra(command, rest)
    if command in ("show", "import"):
        from dicpp.cli.world import main as world_main

        return world_main([command, *rest], prog="dicpp")
    if command == "report":
        from dicpp.cli.report import main as report_main

        return report_main(rest, prog="dicpp report")
    if command == "publish":
        from dicpp.cli.publish import main as publish_main

        return publish_main(rest, prog="dicpp publish")
    return _export(rest)


if __name__ == "__main__":
    sys.exit(main())
