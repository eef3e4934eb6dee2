"""A real install, the way a new user makes one: a clean virtual environment, ``pip install``
with the dependencies (not ``--no-deps`` into the development venv, where every test
extra is already present and a missing run-time dependency cannot show).

The defect this catches: ``pip install .`` gave a ``dicpp`` command that crashed on
every call, ``--help`` included, because a module imported at load (``lxml``, by the
KML export) was only in the ``test`` extra.

The versions are held to ``requirements.lock`` (``--constraint``), so the install takes
the wheels ``make setup`` already fetched and the test repeats; what it checks is that
the package's own dependency list is complete, which the constraint file cannot mend
(a constraint only pins a package something asks for; it installs nothing by itself).

Then the new user's path, from an empty folder outside the project, every step without
a traceback: ``dicpp --version``; the tutorial from the installed package (``dicpp
tutorial`` and the commands it prints: import, show, plan, report, export); a plan
with every export format; an OSM-style GeoJSON footprint and a two-level ROS map
written here, imported, with their size in metres (cells times cell size) checked
against what was written. The extras are installed once (``[all]``); if ``[geo]``
cannot install, the steps that need rasterio are reported as skipped at the end.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dicpp.io.missions import FORMATS

ROOT = Path(__file__).resolve().parents[1]
SUBCOMMANDS = ("plan", "campaign", "show", "import", "report", "publish", "export")


def _copy_project(dst: Path) -> Path:
    """The files a build reads, copied (dicpp/conf stays a link to conf/)."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    dst.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, dst / name)
    shutil.copytree(ROOT / "conf", dst / "conf", ignore=ignore)
    shutil.copytree(ROOT / "dicpp", dst / "dicpp", symlinks=True, ignore=ignore)
    return dst


def _clean_env() -> dict[str, str]:
    """The environment without the development venv's traces (a user's shell)."""
    drop = ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME", "PYTHONSTARTUP")
    return {k: v for k, v in os.environ.items() if k not in drop}


def _pip_install(py: Path, target: str, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-compile",
         "--constraint", str(ROOT / "requirements.lock"), target],
        capture_output=True, text=True, env=env, timeout=1200)


def _write_footprint(folder: Path) -> Path:
    """An OSM-style GeoJSON (WGS84, tags as properties, an ``id``): one 20 x 10 m building,
    its corners at whole metres of UTM 32N (pyproj, not dicpp, converts them)."""
    from pyproj import Transformer

    to_wgs84 = Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    corners = [(515010, 5035010), (515030, 5035010), (515030, 5035020), (515010, 5035020)]
    ring = [list(to_wgs84.transform(x, y)) for x, y in [*corners, corners[0]]]
    feature = {"type": "Feature", "id": "way/1",
               "properties": {"building": "yes", "height": 6},
               "geometry": {"type": "Polygon", "coordinates": [ring]}}
    path = folder / "buildings.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    return path


def _write_ros_levels(folder: Path) -> list[Path]:
    """Two ROS occupancy maps (map_server's yaml + pgm): 40 x 60 pixels of 0.5 m, a
    5 x 5 m block on both levels and a 2.5 x 5 m one on level 0 only."""
    paths = []
    for k in range(2):
        img = np.full((40, 60), 254, np.uint8)   # free
        img[10:20, 20:30] = 0                    # occupied
        if k == 0:
            img[30:35, 40:50] = 0
        Image.fromarray(img).save(folder / f"level{k}.pgm")
        paths.append(folder / f"level{k}.yaml")
        paths[-1].write_text(f"image: level{k}.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n"
                             "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return paths


#: Prints a map folder's (rows, cols, cell_m, occupied ground cells), in the new venv.
_MEASURE = ("import sys; from dicpp.world import load; e = load(sys.argv[1]); "
            "print(*e.shape, e.cell_m, int(e.occ[0].sum()))")


@pytest.mark.slow
def test_pip_install_in_a_clean_venv_gives_a_working_dicpp_command(tmp_path):
    src = _copy_project(tmp_path / "src")
    venv = tmp_path / "venv"
    env = _clean_env()
    # the base interpreter, not the development venv's (whose site-packages a venv made
    # from it would not see either, but its prefix is the user's Python)
    base = getattr(sys, "_base_executable", sys.executable)
    made = subprocess.run([base, "-m", "venv", str(venv)], capture_output=True, text=True,
                          env=env, timeout=300)
    assert made.returncode == 0, made.stderr
    py = venv / "bin" / "python"
    out = subprocess.run(
        [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-compile",
         "--constraint", str(ROOT / "requirements.lock"), str(src)],
        capture_output=True, text=True, env=env, timeout=1200)
    if out.returncode != 0 and "No matching distribution" in out.stderr:
        pytest.skip(f"the package index is out of reach: {out.stderr.strip()[-300:]}")
    assert out.returncode == 0, out.stderr[-3000:]
    # the configuration is real files inside the installed package, not a link
    where = subprocess.run([str(py), "-c", "import dicpp, sys; print(dicpp.__file__)"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert where.returncode == 0, where.stderr
    pkg = Path(where.stdout.strip()).parent
    assert pkg.is_relative_to(venv), where.stdout  # not the checkout
    conf = pkg / "conf"
    assert not conf.is_symlink() and (conf / "config.yaml").is_file()
    assert (conf / "env" / "A.yaml").is_file() and (conf / "hydra" / "default.yaml").is_file()

    exe = str(venv / "bin" / "dicpp")
    work = tmp_path / "elsewhere"
    work.mkdir()

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([exe, *args], capture_output=True, text=True, env=env,
                              cwd=work, timeout=600)

    helped = run("--help")
    assert helped.returncode == 0, helped.stderr[-3000:]
    assert all(s in helped.stdout for s in SUBCOMMANDS), helped.stdout
    for sub in ("show", "import", "report", "publish", "export"):
        sub_help = run(sub, "--help")
        assert sub_help.returncode == 0, (sub, sub_help.stderr[-3000:])
    shown = run("show", "A")
    assert shown.returncode == 0, shown.stderr[-3000:]
    assert (work / "A.png").stat().st_size > 0
    # without the [campaign] extra, planning says which extra it needs in one line
    planned = run("plan", "env=B")
    assert planned.returncode != 0
    assert "Traceback" not in planned.stderr, planned.stderr[-3000:]
    assert "[campaign]" in planned.stderr, planned.stderr

    # without the [geo] extra, the tutorial names it in one line
    untaught = run("tutorial", "--out", "tutorial")
    assert untaught.returncode == 2 and "Traceback" not in untaught.stderr, untaught.stderr
    assert "[geo]" in untaught.stderr and untaught.stderr.count("\n") == 1, untaught.stderr

    # the extras, once: [all]; without [geo] (no rasterio wheel), [campaign] and a skip
    out = _pip_install(py, f"{src}[all]", env)
    no_geo = None
    if out.returncode != 0:
        no_geo = out.stderr.strip()[-500:]
        out = _pip_install(py, f"{src}[campaign]", env)
    assert out.returncode == 0, out.stderr[-3000:]
    _new_users_path(tmp_path, py, run, geo=no_geo is None)
    if no_geo is not None:
        pytest.skip(f"every step ran but the tutorial and the footprints: [geo] did not "
                    f"install: {no_geo}")


def _new_users_path(tmp_path: Path, py: Path, run, geo: bool) -> None:
    """The steps after ``pip install '.[all]'``, each without a traceback."""
    work = tmp_path / "elsewhere"

    def step(*args: str) -> subprocess.CompletedProcess:
        done = run(*args)
        assert "Traceback" not in done.stderr, (args, done.stderr[-3000:])
        assert done.returncode == 0, (args, done.stderr[-3000:])
        return done

    def measured(folder: Path) -> tuple[float, float, float]:
        """(height m, width m, occupied ground m^2) of a map folder, read in the venv."""
        got = subprocess.run([str(py), "-c", _MEASURE, str(folder)], capture_output=True,
                             text=True, cwd=work, timeout=300)
        assert got.returncode == 0, got.stderr[-3000:]
        rows, cols, cell, occupied = got.stdout.split()
        c = float(cell)
        return int(rows) * c, int(cols) * c, int(occupied) * c * c

    with open(ROOT / "pyproject.toml", "rb") as f:
        version = f"dicpp {tomllib.load(f)['project']['version']}\n"
    assert step("--version").stdout == version
    assert step("plan", "--version").stdout == version   # dicpp's, not Hydra's
    helped = step("plan", "--help")
    family = ", ".join(f"F{i:02d}" for i in range(30))  # the generated family's members
    assert f"env: A, B, C, {family}, custom" in helped.stdout, helped.stdout

    # one small job with every export format
    planned = step("plan", "env=A", "fov=85", "merge=2", "heights.single=1", "heights.two=1",
                   f"export={','.join(FORMATS)}")
    rows = list((work / "results" / "runs").rglob("rows.parquet"))
    assert len(rows) == 1, planned.stdout[-2000:]
    for suffix, _ in FORMATS.values():
        assert (rows[0].parent / f"mission{suffix}").stat().st_size > 0, suffix

    # a ROS map from outside the project: 40 x 60 pixels of 0.5 m
    levels = _write_ros_levels(work)
    step("import", "ros", *map(str, levels), "--heights", "0,2", "--out", "ros_map")
    assert measured(work / "ros_map") == (20.0, 30.0, (10 * 10 + 5 * 10) * 0.25)
    if not geo:
        return

    # an OSM-style footprint: a 30 x 40 m ground extent in UTM 32N, 2 m cells
    geojson = _write_footprint(work)
    step("import", "footprints", str(geojson), "--extent", "515000", "5035000", "515040",
         "5035030", "--cell", "2", "--out", "footprints_map")
    assert measured(work / "footprints_map") == (30.0, 40.0, 200.0)

    # the tutorial from the installed package, its steps as it prints them
    taught = step("tutorial", "--out", "tutorial")
    commands = [ln.strip() for ln in taught.stdout.splitlines() if ln.startswith("  dicpp ")]
    assert len(commands) == 5, taught.stdout
    for command in commands:
        step(*command.split()[1:])
    # 30 x 40 cells of 2 m; the barn, the house and the tower stand on the ground
    # (the shed's roof stands on four pillars: 4 cells)
    assert measured(work / "tutorial" / "farm") == (60.0, 80.0, (30 + 48 + 9 + 4) * 4.0)
    assert (work / "tutorial" / "report" / "README.md").is_file()
    job = work / "tutorial" / "results" / "runs" / "default" / "farm-fov85-merge2"
    for suffix in (".plan", ".kml", ".waypoints", ".kmz", ".geojson"):
        assert (job / f"mission{suffix}").is_file(), suffix
