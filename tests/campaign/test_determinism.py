"""Results are a function of (configuration, seed, code): not of the machine's load or workers.

The same sweep runs twice through ``run.py``: once with one worker on a quiet machine,
once with two workers beside a process that keeps a core busy. Every row's cost, TSP
gap and bound-derived fields, and every stored tour's waypoints, must be identical.
The configurations are 60 deg ones whose TSPs have 150-250 points, the size at which a
clock-stopped solver used to give different tours under load.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dicpp.campaign.store import load, load_waypoints

ROOT = Path(__file__).resolve().parents[2]
COMPARED = ["row_key", "cost", "length", "n_points", "tsp_gap", "tsp_optimal", "tsp_solver",
            "status", "message"]  # fmt: skip


def _sweep(out: Path, n_jobs: int) -> Path:
    env = {k: v for k, v in os.environ.items() if k != "DICPP_CACHE"}  # a cold cache each
    cmd = [sys.executable, str(ROOT / "run.py"), "-m", "env=A", "fov=60", "merge=2,tsp_union",
           "heights.single=2", "heights.two=2", "campaign.name=det",
           f"hydra.launcher.n_jobs={n_jobs}", f"paths.results_dir={out}"]  # fmt: skip
    res = subprocess.run(cmd, cwd=out.parent, env=env, capture_output=True, text=True,
                         timeout=600)  # fmt: skip
    assert res.returncode == 0, res.stderr[-3000:]
    return out / "runs" / "det"


@pytest.mark.slow
def test_a_sweep_gives_the_same_digits_alone_and_beside_cpu_load(tmp_path):
    quiet = _sweep(tmp_path / "quiet", n_jobs=1)
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        loaded = _sweep(tmp_path / "loaded", n_jobs=2)
    finally:
        burner.kill()
        burner.wait()
    a = load(quiet).sort_values("row_key").reset_index(drop=True)
    b = load(loaded).sort_values("row_key").reset_index(drop=True)
    assert len(a) == 2 and set(a.status) == {"ok"}
    assert a["n_points"].min() > 150  # large enough that a clock used to matter
    assert a[COMPARED].equals(b[COMPARED])
    wa = load_waypoints(quiet).sort_values(["row_key", "seq"]).reset_index(drop=True)
    wb = load_waypoints(loaded).sort_values(["row_key", "seq"]).reset_index(drop=True)
    assert wa.equals(wb)
