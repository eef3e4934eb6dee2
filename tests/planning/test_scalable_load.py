"""The scalable regime's plan repeats under CPU load: no clock decides any of it."""

from __future__ import annotations

import multiprocessing as mp
import time

import numpy as np
import pytest

from dicpp.planning.scalable import plan_scalable
from dicpp.world.builtin import load_builtin


def _burn(stop_at: float) -> None:
    x = 0
    while time.monotonic() < stop_at:
        x += 1


def _plan():
    env = load_builtin("A")
    return plan_scalable(env, 85.0, zone_cells=1200, n_jobs=2)


@pytest.mark.slow
def test_the_same_seed_gives_the_same_tour_beside_cpu_load():
    quiet = _plan()
    ctx = mp.get_context("spawn")
    burners = [ctx.Process(target=_burn, args=(time.monotonic() + 600,)) for _ in range(3)]
    for p in burners:
        p.start()
    try:
        loaded = _plan()
    finally:
        for p in burners:
            p.kill()
            p.join()
    assert np.array_equal(quiet.tour.polyline, loaded.tour.polyline)
    assert quiet.cost == loaded.cost
    assert quiet.work == loaded.work
    assert [z.level for z in quiet.zone_plans] == [z.level for z in loaded.zone_plans]
