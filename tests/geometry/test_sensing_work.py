"""The sensing work count: rays counted from the inputs = segment tests the definition makes."""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.geometry import _sensing_reference
from dicpp.geometry.sensing import coverage, ray_counts
from dicpp.world import Environment


@pytest.mark.parametrize("seed", range(4))
def test_ray_counts_equal_the_reference_segment_tests(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    occ = rng.random((3, 7, 9)) < 0.2
    occ[0, 0, 0] = False
    env = Environment(occ, [0.0, 2.0, 4.0], cell_m=2.0)
    calls = []
    real = _sensing_reference.segment_free

    def counted(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(_sensing_reference, "segment_free", counted)
    for level, alpha in ((1, 60.0), (2, 45.0), (2, 70.0)):
        calls.clear()
        cov = coverage(env, level, alpha, kernel="python")
        counts = ray_counts(env, cov)
        assert counts.shape == (len(cov.viewpoints),)
        assert int(counts.sum()) == len(calls)
        # the compiled kernel's sets cost the same count: it depends on the inputs only
        assert np.array_equal(ray_counts(env, coverage(env, level, alpha)), counts)
