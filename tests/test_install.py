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
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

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

    # with the extra, the packaged conf/ composes and one small job plans
    out = subprocess.run(
        [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-compile",
         "--constraint", str(ROOT / "requirements.lock"), f"{src}[campaign]"],
        capture_output=True, text=True, env=env, timeout=1200)
    assert out.returncode == 0, out.stderr[-3000:]
    helped = run("plan", "--help")
    assert helped.returncode == 0 and "env: A, B, C, custom" in helped.stdout, helped.stderr
    planned = run("plan", "env=A", "fov=85", "merge=2", "heights.single=1", "heights.two=1")
    assert planned.returncode == 0, planned.stderr[-3000:]
    rows = list((work / "results" / "runs").rglob("rows.parquet"))
    assert len(rows) == 1, planned.stdout[-2000:]
