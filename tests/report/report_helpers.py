"""What the report tests share: the sweep they run, result-row and image helpers.

Imported by path (``from tests.report.report_helpers import ...``); the map they run,
``tiny_env``, is in tests/maps.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from dicpp.io.results import WORK_COLUMNS

ALPHAS = (60.0, 85.0)
METHODS = ("whole_map", "merge1", "merge2", "tsp_union")
DPI, TOUR_DPI = 40, 30  # small PNGs keep the test fast; sizes are checked exactly
# The thesis text sits in shared/ beside the repository's folder (here, and in CI).
THESIS_MD = Path(__file__).resolve().parents[2].parent / "shared" / "thesis.md"


def base_row(**kw) -> dict:
    r = dict(
        row_key="", campaign="c", job="j", env="A", alpha_deg=60.0, method="merge1",
        single_level=1, two_level=1, cost=10.0, cost_m=20.0, length=10.0, flight_s=40.0,
        coverage=1.0, feasible=True,
        n_points=5, n_points_zone1=2, n_points_zone2=3, n_zones=2, zone_levels="",
        division="manual", sec_sensing=0.1, sec_art_gallery=0.1,
        sec_theta_star=0.1, sec_tsp=0.1, sec_merge=0.1, sec_total=0.5, cold_stages="",
        tsp_solver="x", tsp_gap=0.0, tsp_optimal=True, seed=0, config_hash="h",
        dicpp_version="0", git_rev="g", machine_cores=2, machine_cpu="cpu", status="ok",
        message="",
    )
    r.update({c: 0 for c in WORK_COLUMNS})  # the work counts (their own tests check them)
    r.update(kw)
    if not r["zone_levels"]:  # a baseline row has one zone at its one level
        whole = r["method"] in ("whole_map", "lawnmower")
        r["zone_levels"] = f"{r['two_level']}" if whole else f"{r['single_level']},{r['two_level']}"
        if whole and "n_zones" not in kw:
            r["n_zones"], r["division"] = 1, "none"
    if not r["row_key"]:
        r["row_key"] = (f"{r['env']}|{r['alpha_deg']:g}|{r['method']}|{r['single_level']}|"
                        f"{r['two_level']}|{r['seed']}")
    return r


def nonblank(path: Path) -> Image.Image:
    im = Image.open(path)
    im.load()
    a = np.asarray(im.convert("L"))
    assert a.std() > 1.0, path  # something is drawn
    return im
