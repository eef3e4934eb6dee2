"""A missing optional dependency names the distribution that provides it (dicpp-uav)."""

import sys

import pytest

from dicpp.errors import MissingDependencyError
from dicpp.world.importers._common import require


def test_a_missing_geo_dependency_names_the_distribution_and_its_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "rasterio", None)  # import rasterio raises ImportError
    with pytest.raises(MissingDependencyError) as e:
        require("rasterio", "geo")
    # `pip install dicpp[geo]` would install an unrelated project of that name
    assert str(e.value).endswith("install it with `pip install 'dicpp-uav[geo]'`")
