"""``python -m dicpp.report``: the report command of `dicpp.cli.report`."""

from dicpp.cli.report import main

if __name__ == "__main__":
    raise SystemExit(main(prog="python -m dicpp.report"))
