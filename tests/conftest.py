"""Shared fixtures: tiny map folders written into tmp_path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image


def write_map_folder(folder: Path, occ, meta: dict, *, images: dict | None = None) -> Path:
    """Write ``occ`` (K, R, C) bool as h0.png.. (8-bit grey, black = obstacle) and map.yaml.

    ``images`` maps extra file names to PIL images or uint8 arrays (e.g. zones.png),
    or to None to delete a level image that ``occ`` would have written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for k, level in enumerate(np.asarray(occ, dtype=bool)):
        Image.fromarray(np.where(level, 0, 255).astype(np.uint8)).save(folder / f"h{k}.png")
    for name, img in (images or {}).items():
        if img is None:
            (folder / name).unlink()
            continue
        if not isinstance(img, Image.Image):
            img = Image.fromarray(np.asarray(img))
        img.save(folder / name)
    (folder / "map.yaml").write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")
    return folder


@pytest.fixture
def make_map(tmp_path):
    """``make_map(occ, **meta)`` writes a map folder under tmp_path and returns its path.

    Defaults: heights 0, 2, 4, ... for the levels of ``occ``, cell_m 2, depot [0, 0].
    Pass ``images={...}`` for extra or replaced files, ``folder="name"`` to choose it.
    """
    counter = iter(range(10**6))

    def make(occ, *, images=None, folder=None, **meta):
        occ = np.asarray(occ, dtype=bool)
        base = {
            "heights_m": [2 * k for k in range(occ.shape[0])],
            "cell_m": 2,
            "depot": [0, 0],
        }
        base.update(meta)
        base = {k: v for k, v in base.items() if v is not None}
        path = tmp_path / (folder or f"map{next(counter)}")
        return write_map_folder(path, occ, base, images=images)

    return make
