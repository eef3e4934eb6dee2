"""The tour figures (Appendix B style): panels, stretch markers, background."""

from __future__ import annotations

import numpy as np
import pandas as pd

from dicpp.campaign import store as results
from dicpp.report.tours import background, stretches, tour_figure, tour_pixels
from tests.maps import tiny_env
from tests.report.report_helpers import TOUR_DPI, nonblank


def test_tour_figures_have_one_panel_per_level_with_covering_points(stored):
    wp = results.load_waypoints(stored["results"])
    summary = stored["report"].summary
    for r in summary.itertuples(index=False):
        sub = wp[(wp["row_key"] == r.row_key) & (wp["kind"] == "cover")]
        n_panels = sub["level"].nunique()
        assert n_panels >= 1
        path = stored["out"] / "tours" / f"tiny_fov{r.alpha_deg:g}_{r.method}.png"
        im = nonblank(path)
        assert im.size == tour_pixels(n_panels, TOUR_DPI, stored["env"].shape), path


def test_tour_figure_panels_and_stretch_markers():
    wp = pd.DataFrame({
        "seq": range(7), "kind": ["depot", "cover", "via", "cover", "cover", "cover", "depot"],
        "level": [0, 1, 1, 3, 3, 1, 0], "x": [0.5, 2.5, 3.5, 4.5, 5.5, 2.5, 0.5],
        "y": [0.5, 1.5, 1.5, 2.5, 2.5, 3.5, 0.5], "z": [0, 1, 1, 3, 3, 1, 0.0]})
    assert [(s.level, s.start, s.stop) for s in stretches(wp)] == [
        (0, 0, 1), (1, 1, 3), (3, 3, 5), (1, 5, 6), (0, 6, 7)]
    fig = tour_figure(wp, None, title="t")
    axes = [a for a in fig.axes if a.get_visible()]
    assert [a.get_title() for a in axes] == ["Tour at h1", "Tour at h3"]
    h3 = axes[1]
    diamonds = [ln for ln in h3.lines if ln.get_marker() == "D"]
    circles = [ln for ln in h3.lines if ln.get_marker() == "o" and ln.get_markerfacecolor()
               != "none"]
    # One stretch at h3: starts at cover point 2 (4.5, 2.5), ends at cover point 3.
    assert [tuple(ln.get_xydata()[0]) for ln in circles] == [(4.5, 2.5)]
    assert [tuple(ln.get_xydata()[0]) for ln in diamonds] == [(5.5, 2.5)]
    labels = sorted(t.get_text() for t in h3.texts)
    assert labels == ["2", "3"]
    assert "map not available" in fig.texts[0].get_text()


def test_background_grey_by_obstacle_top_and_black_at_the_level():
    env = tiny_env()
    for k in range(env.n_levels):
        g = background(env, k)
        assert np.array_equal(g == 0.0, env.occ[k])
        assert np.array_equal(g == 1.0, ~env.occ.any(axis=0))
    g = background(env, 3)
    # West building top at level 2 (lighter) vs the lower one, top at level 1 (darker).
    assert 0.0 < g[7, 4] < g[2, 2] < 1.0
