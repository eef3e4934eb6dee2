"""Command line for maps: draw one, regenerate the built-in ones, import a real one.

``dicpp show|import ...`` and ``python -m dicpp.world show|build|import ...`` (an alias
of this module). Usage::

    python -m dicpp.world show A [--out A.png] [--dpi 100]   # a built-in map
    python -m dicpp.world show path/to/map_folder             # any map folder or .npz
    python -m dicpp.world show A --division auto [--alpha 60] [--merge merge2]
    python -m dicpp.world build [--check] [A B C]             # data/X/ from data/X.yaml
    python -m dicpp.world family [--out docs/generated/family.md] [--check]  # F00..F29
    python -m dicpp.world import geotiff|footprints|ros ... --out DIR   # a real map in

``show`` prints the path of the figure it wrote (PNG, PDF or SVG by the suffix of
``--out``; default ``<name>.png`` in the current folder). ``--division auto`` (the
default for a map whose map.yaml says ``zones: auto``) searches the division first
(`dicpp.planning.division.search_division` at ``--alpha``, merged by ``--merge``),
prints its runner-up table, logs its progress on stderr, and draws the division it
found; ``--division none`` draws the map undivided. ``build --check`` writes
nothing and exits 1 if a shipped folder differs from its description. Bad input
(an unknown map, a damaged folder) is one line on stderr and exit status 2.
``family`` prints the parameters table of the evidence family
(`dicpp.world.family.family_markdown`), or writes it to ``--out``; with ``--check`` it
writes nothing and exits 1 if ``--out`` differs from it.
``import`` (`dicpp.cli.importing`) writes a map folder from a GeoTIFF surface
model, GeoJSON building footprints or ROS occupancy maps, and prints its origin.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dicpp.cli._help import plain_help
from dicpp.cli.importing import add_import_parser, run_import
from dicpp.errors import DicppError, refusing

_FORMATS = (".png", ".pdf", ".svg")


def _parser(prog: str = "python -m dicpp.world") -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    _add_show_build(sub)
    add_import_parser(sub)
    return plain_help(p)


def _add_show_build(sub) -> None:
    s = sub.add_parser("show", help="draw the levels of a map with its division")
    s.add_argument("map", help="a built-in map name (A, B, C) or a map folder / .npz file")
    s.add_argument("--out", type=Path, help="output file (.png, .pdf, .svg); default <name>.png")
    s.add_argument("--dpi", type=float, default=100.0, help="resolution (default 100)")
    s.add_argument("--division", choices=("manual", "auto", "none"),
                   help="the map's own division (default), one searched for (default for "
                        "zones: auto), or none")  # fmt: skip
    s.add_argument("--alpha", type=float, default=60.0,
                   help="--division auto: half apex angle of the camera, degrees (default 60)")
    s.add_argument("--merge", default="merge2",
                   help="--division auto: merge method of the zone tours (default merge2)")
    s.add_argument("--n-full", type=int, default=3,
                   help="--division auto: candidates planned in full (default 3)")
    s.add_argument("--max-zones", type=int, default=4,
                   help="--division auto: most zones of a candidate, 2-4 (default 4)")
    b = sub.add_parser("build", help="regenerate the built-in map folders from their descriptions")
    b.add_argument("names", nargs="*", help="maps to build (default: all built-in maps)")
    b.add_argument("--check", action="store_true", help="only compare; exit 1 if out of date")
    f = sub.add_parser("family", help="the parameters table of the evidence family F00..F29")
    f.add_argument("--out", type=Path, help="write the table (Markdown) here, not to stdout")
    f.add_argument("--check", action="store_true",
                   help="with --out: only compare; exit 1 if the file is out of date")


def _load(spec: str):
    from dicpp.world import mapfolder
    from dicpp.world.builtin import BUILTIN_NAMES
    from dicpp.world.family import NAMED_MAPS, load_named

    if spec in NAMED_MAPS:
        return load_named(spec)
    p = Path(spec)
    if p.exists():
        return mapfolder.load(p)
    raise DicppError(
        f"{spec}: not a built-in map ({', '.join(BUILTIN_NAMES)}, F00..{NAMED_MAPS[-1]}) "
        "nor an existing map folder or .npz file"
    )


def _auto_division(env, args):
    """``env`` with the division `search_division` finds, and the figure's note."""
    import logging

    from dicpp.planning.division import search_division

    log = logging.getLogger("dicpp.planning.division")
    if not log.hasHandlers():  # ``dicpp show`` has one already (dicpp.cli._logs)
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
    found = search_division(env, args.alpha, args.merge, n_full=args.n_full,
                            max_zones=args.max_zones)  # fmt: skip
    print(found.markdown())
    best = found.best
    note = (f"division found: {best.scored.candidate.name} ({args.alpha:g} deg, "
            f"{found.merge} cost {found.cost:.2f})")  # fmt: skip
    return found.env, note


def _show(args) -> int:
    env = _load(args.map)
    out = args.out if args.out is not None else Path(f"{env.name}.png")
    if out.suffix.lower() not in _FORMATS:
        raise DicppError(f"--out {out}: unsupported format; use one of {', '.join(_FORMATS)}")
    if not args.dpi > 0:
        raise DicppError(f"--dpi: must be positive, got {args.dpi:g}")
    from dicpp.world.figure import save_levels_figure
    from dicpp.world.mapfolder import zones_auto

    division = args.division
    if division is None:
        asks = args.map not in _builtin_names() and zones_auto(args.map)
        division = "auto" if asks else "manual"
    note = ""
    if division == "auto":
        env, note = _auto_division(env, args)
    elif division == "none":
        env = env.replace(division=None)
    print(save_levels_figure(env, out, dpi=args.dpi, note=note))
    return 0


def _builtin_names() -> tuple[str, ...]:
    from dicpp.world.family import NAMED_MAPS

    return tuple(NAMED_MAPS)


def _build(args) -> int:
    from dicpp.world.builtin import BUILTIN_NAMES, check_builtin, write_builtin

    names = args.names or list(BUILTIN_NAMES)
    stale = 0
    for name in names:
        if name not in BUILTIN_NAMES:
            raise DicppError(f"build: unknown built-in map {name!r}; known: {BUILTIN_NAMES}")
        if args.check:
            diffs = check_builtin(name)
            stale += bool(diffs)
            print(f"{name}: {'out of date' if diffs else 'up to date'}")
            for d in diffs:
                print(f"  {d}")
        else:
            print(f"{name}: wrote {write_builtin(name)}")
    return 1 if stale else 0


def _family(args) -> int:
    from dicpp._atomic import write_text_atomic
    from dicpp.world.family import family_markdown

    text = family_markdown()
    if args.out is None:
        if args.check:
            raise DicppError("family --check: name the file to compare with --out")
        print(text, end="")
        return 0
    if args.check:
        try:
            same = args.out.read_text(encoding="utf-8") == text
        except OSError:
            same = False
        print(f"{args.out}: {'up to date' if same else 'out of date'}")
        return 0 if same else 1
    write_text_atomic(args.out, text)
    print(args.out)
    return 0


_COMMANDS = {"show": _show, "build": _build, "family": _family, "import": run_import}


@refusing
def main(argv: list[str] | None = None, prog: str = "python -m dicpp.world") -> int:
    """Run the command line (named ``prog`` in its help and errors); return the exit status."""
    args = _parser(prog).parse_args(argv)
    return _COMMANDS[args.command](args)
