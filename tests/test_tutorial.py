"""``dicpp tutorial``: the tutorial's surface model from the installed package.

The rasters are read back with rasterio (a reader we did not write) and checked against
the shapes the tutorial describes, counted by hand; the commands it prints are the ones
docs/grid-to-flight.md walks through.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dicpp.cli import main
from dicpp.cli.tutorial import steps

rasterio = pytest.importorskip("rasterio")

ROOT = Path(__file__).resolve().parents[1]


def _run(*args, cwd, exe=(sys.executable, "-m", "dicpp.cli")):
    return subprocess.run([*exe, *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def test_the_tutorial_writes_the_surface_model_it_describes(tmp_path):
    out = _run("tutorial", "--out", "tut", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stderr == ""
    with rasterio.open(tmp_path / "tut" / "dsm.tif") as src:
        dsm, crs, res, bounds = src.read(1), src.crs, src.res, src.bounds
    assert dsm.shape == (30, 40) and res == (2.0, 2.0) and crs.to_epsg() == 32632
    assert (bounds.left, bounds.top) == (515000.0, 5035060.0)
    heights, counts = np.unique(dsm - 120.0, return_counts=True)
    # ground; barn 6 x 5 cells at 4 m; shed 10 x 9 at 5 m; house 6 x 8 at 6 m; tower 3 x 3 at 9 m
    assert dict(zip(heights.tolist(), counts.tolist(), strict=True)) == {
        0.0: 1200 - 30 - 90 - 48 - 9, 4.0: 30, 5.0: 90, 6.0: 48, 9.0: 9}
    with rasterio.open(tmp_path / "tut" / "roof.tif") as src:
        roof = src.read(1)
    assert int((~np.isnan(roof)).sum()) == 90 - 4       # the shed, less its four pillars
    assert np.all(roof[~np.isnan(roof)] == np.float32(123.5))
    lines = out.stdout.splitlines()
    assert lines[0].startswith("tut/dsm.tif: 30x40 cells of 2 m, EPSG:32632")
    assert [ln.strip() for ln in lines[3:]] == steps("tut")


def test_the_printed_steps_are_the_documented_ones():
    text = (ROOT / "docs" / "grid-to-flight.md").read_text(encoding="utf-8")
    section = text.split("## Tutorial: from a surface model to a flight plan", 1)[1]
    block = section.split("```\n", 2)[1]
    documented = [ln for ln in block.splitlines() if ln.startswith("dicpp ")]
    assert documented == ["dicpp tutorial --out tutorial", *steps("tutorial")]


def test_the_studies_script_is_the_same_command(tmp_path):
    out = _run("--out", "old", cwd=tmp_path,
               exe=(sys.executable, str(ROOT / "studies" / "tutorial_surface_model.py")))
    assert out.returncode == 0, out.stderr
    new = _run("tutorial", "--out", "new", cwd=tmp_path)
    assert new.returncode == 0, new.stderr
    for name in ("dsm.tif", "roof.tif"):
        assert (tmp_path / "old" / name).read_bytes() == (tmp_path / "new" / name).read_bytes()


def test_without_rasterio_the_tutorial_names_the_extra_in_one_line(tmp_path, monkeypatch,
                                                                   capsys):
    for name in ("rasterio", "rasterio.transform"):
        monkeypatch.setitem(sys.modules, name, None)    # import fails as if not installed
    assert main(["tutorial", "--out", str(tmp_path / "tut")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert "pip install 'dicpp-uav[geo]'" in err
    assert not (tmp_path / "tut").exists()
