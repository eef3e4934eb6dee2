"""The real surface model of the scale study (tests/data/ahn) imports into a valid map."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dicpp.world import validate_map

SAMPLE = Path(__file__).resolve().parents[1] / "data" / "ahn" / "dsm_1m.tif"


def test_the_ahn_sample_imports_at_1_m_with_the_study_s_flags():
    rasterio = pytest.importorskip("rasterio")
    from dicpp.world.importers import ImportOptions
    from dicpp.world.importers.geotiff import import_geotiff
    from studies import scale

    assert SAMPLE.stat().st_size < 2 * 2**20  # small enough to live in the repository
    imp = import_geotiff(SAMPLE, ground_m=scale.DSM_GROUND_M,
                         options=ImportOptions(unreachable="obstacle"))
    env = imp.env
    assert env.cell_m == 1.0 and env.shape == (420, 481)  # at least 300 x 150 cells
    assert validate_map(env) is env
    # the voxels follow the raster read by rasterio itself: a cell at most 4 m NAP is
    # free ground (but for the few walled in), one above it an obstacle at the ground,
    # one above 4 m + 1 m (the slab boundary between the levels at 0 and 2 m) at level 1
    with rasterio.open(SAMPLE) as src:
        z = src.read(1)
    low = z <= scale.DSM_GROUND_M
    assert (~env.occ[0])[low].mean() > 0.9 and env.occ[0][z > scale.DSM_GROUND_M].all()
    assert env.occ[1][z > scale.DSM_GROUND_M + 1.0].all()
    assert not env.occ[1][z <= scale.DSM_GROUND_M + 1.0].all()
    assert np.isnan(z).mean() < 0.1 and env.occ[:, np.isnan(z)].all()
