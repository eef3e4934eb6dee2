"""Fixtures of the command-line tests: map folders a sweep can plan in a second, and run.py.

* ``hand_map``: `tests.maps.hand_env` saved as a map folder named ``hand`` (12 x 16
  cells, 4 levels, two zones): every method plans it in well under a second.
* ``bad_map``: a map folder whose map.yaml has an unknown field, so loading it is
  refused inside the job, after Hydra has made the job's folder.
* ``run_py(*args, env=..., umask=...)``: ``python run.py ARGS`` in a subprocess
  (in tmp_path, without ``$DICPP_CACHE`` or a debug switch unless given);
  ``popen_run_py`` starts one without waiting, in its own session.
* ``hydra_conf``: Hydra initialised on the project's conf/ for ``compose`` calls
  (cleared before and after).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dicpp.world import save
from tests.maps import hand_env

ROOT = Path(__file__).resolve().parents[2]
RUN_PY = ROOT / "run.py"


@pytest.fixture
def hydra_conf():
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        yield
    GlobalHydra.instance().clear()


@pytest.fixture(scope="session")
def hand_map(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("maps") / "hand"
    save(hand_env().replace(name="hand"), folder)
    return folder


@pytest.fixture(scope="session")
def bad_map(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("badmaps") / "bad"
    save(hand_env().replace(name="bad"), folder)
    with open(folder / "map.yaml", "a", encoding="utf-8") as fh:
        fh.write("bogus: 1\n")
    return folder


def _env(extra: dict | None) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("DICPP_CACHE", "DICPP_DEBUG", "HYDRA_FULL_ERROR")}  # fmt: skip
    env.update(extra or {})
    return env


@pytest.fixture
def run_py(tmp_path):
    """``run_py(*args, env=None, umask=None, timeout=300)`` -> CompletedProcess (text)."""

    def run(*args: str, env: dict | None = None, umask: int | None = None, timeout=300):
        preexec = None if umask is None else (lambda: os.umask(umask))
        return subprocess.run(
            [sys.executable, str(RUN_PY), *args], cwd=tmp_path, env=_env(env),
            capture_output=True, text=True, timeout=timeout, preexec_fn=preexec,
        )  # fmt: skip

    return run


@pytest.fixture
def popen_run_py(tmp_path):
    """``popen_run_py(*args, env=None)``: run.py started in its own session, not waited for.

    Its own session: ``os.killpg`` then reaches the sweep's worker processes too.
    Output goes to files in tmp_path (a pipe nobody reads could block the sweep).
    """

    def start(*args: str, env: dict | None = None, name: str = "run") -> subprocess.Popen:
        out = open(tmp_path / f"{name}.out", "w")  # noqa: SIM115 - closed by the caller's wait
        return subprocess.Popen(
            [sys.executable, str(RUN_PY), *args], cwd=tmp_path, env=_env(env),
            stdout=out, stderr=subprocess.STDOUT, text=True, start_new_session=True,
        )  # fmt: skip

    return start
