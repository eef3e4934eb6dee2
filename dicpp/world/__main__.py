"""``python -m dicpp.world``: the map commands (show, build, import) of `dicpp.cli.world`."""

from dicpp.cli.world import main

if __name__ == "__main__":
    raise SystemExit(main(prog="python -m dicpp.world"))
