"""The tutorial's surface model, from a checkout: ``dicpp tutorial`` under its old name.

    python studies/tutorial_surface_model.py --out tutorial

The rasters and the command live in the package (`dicpp.cli.tutorial`), so an installed
``dicpp tutorial --out tutorial`` writes the same files; this script only keeps the old
command working. Needs rasterio (the geo extra).
"""

from __future__ import annotations

import sys

from dicpp.cli.tutorial import main

if __name__ == "__main__":
    sys.exit(main(prog="python studies/tutorial_surface_model.py"))
