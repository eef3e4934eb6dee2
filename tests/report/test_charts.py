"""The computational-time charts: size, content, file names."""

from __future__ import annotations

import pandas as pd

from dicpp.report.charts import chart_pixels, save_time_charts
from dicpp.report.data import config_tag, safe_name
from tests.report.report_helpers import DPI, nonblank


def test_charts_have_the_expected_size(stored):
    d = stored["out"] / "charts"
    assert nonblank(d / "time_tiny.png").size == chart_pixels(DPI)
    assert (d / "time_tiny.pdf").read_bytes()[:5] == b"%PDF-"


def test_chart_file_names_use_the_shared_name_cleaning(tmp_path):
    env = "x y/z"
    s = pd.DataFrame({"env": [env], "alpha_deg": [60.0], "method": ["merge1"],
                      "seconds": [1.0]})
    paths = save_time_charts(s, tmp_path, dpi=20)
    assert [p.name for p in paths] == ["time_x-y-z.png", "time_x-y-z.pdf"]
    assert config_tag(env, 60.0) == f"{safe_name(env)}_fov60" == "x-y-z_fov60"
