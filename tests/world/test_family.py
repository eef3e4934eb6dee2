"""The evidence family (issue 25): F00..F29, each a pure function of its index."""

from __future__ import annotations

import hashlib
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from dicpp.errors import InputError, MapFormatError
from dicpp.world import NAMED_MAPS, load_named, roofed_ground_cells, validate_map
from dicpp.world.family import (
    DEPOTS,
    FAMILY_SIZE,
    ROOF_KINDS,
    TYPE2_SHARES,
    ZONE_SHAPES,
    family_markdown,
    family_member,
    family_names,
    family_params,
)
from dicpp.world.validate import check_zone_types

ROOT = Path(__file__).resolve().parents[2]
MEMBERS = range(FAMILY_SIZE)


def digest(env) -> str:
    """A hash of every array a planner reads, computed here, not by the package."""
    h = hashlib.sha256(np.packbits(env.occ).tobytes())
    h.update(np.asarray(env.heights_m, np.float64).tobytes() + repr(env.depot).encode())
    for z in env.division:
        h.update(z.name.encode() + bytes([z.type]) + np.packbits(z.mask).tobytes())
    return h.hexdigest()


@pytest.fixture(scope="module")
def family():
    return [family_member(i) for i in MEMBERS]


def test_at_least_thirty_members_named_as_jobs_select_them():
    assert FAMILY_SIZE >= 30
    assert family_names() == tuple(f"F{i:02d}" for i in MEMBERS)
    assert set(family_names()) < set(NAMED_MAPS)


@pytest.mark.parametrize("i", MEMBERS)
def test_member_passes_the_loaders_checks(family, i):
    env = family[i]
    assert validate_map(env) is env  # reachable, seen at any FOV, zone types as declared
    check_zone_types(env)
    assert env.name == f"F{i:02d}"
    masks = np.stack([z.mask for z in env.division])
    assert (masks.sum(axis=0) == 1).all() and masks.shape[0] == 2  # two zones tile it
    assert sorted(z.type for z in env.division) == [1, 2]
    # type 2 has a roof over free ground, type 1 none: the grid's own test, redone here
    over = (env.occ[1:] & ~env.occ[:-1]).any(axis=0)
    for z in env.division:
        assert over[z.mask].any() == (z.type == 2)
    assert not roofed_ground_cells(env).size
    assert not env.occ[:, env.depot[0], env.depot[1]].any()
    # every free voxel face-connected to the depot (scipy's labelling, not the package's)
    labels, _ = ndimage.label(~env.occ, ndimage.generate_binary_structure(3, 1))
    assert (labels[~env.occ] == labels[0, env.depot[0], env.depot[1]]).all()


def test_sizes_span_60x70_to_150x150_skewed_small(family):
    shapes = [env.shape for env in family]
    assert all(60 <= r <= 150 and 70 <= c <= 150 for r, c in shapes)
    assert min(shapes, key=lambda s: s[0] * s[1]) == (60, 70)
    assert max(shapes, key=lambda s: s[0] * s[1]) == (150, 150)
    assert sum(r * c <= 100 * 100 for r, c in shapes) >= FAMILY_SIZE - 2  # few large ones


def test_same_index_same_map_and_distinct_indices_differ(family):
    again = [digest(family_member(i)) for i in MEMBERS]
    assert again == [digest(env) for env in family]
    assert len(set(again)) == FAMILY_SIZE
    # the loader's cached copy is the same map
    assert digest(load_named("F07")) == again[7]


def test_parameters_vary_across_the_family_as_documented(family):
    params = [family_params(i) for i in MEMBERS]
    assert {p.roof_kind for p in params} == set(ROOF_KINDS)
    assert {p.zone_shape for p in params} == set(ZONE_SHAPES)
    assert {p.type2_share for p in params} == set(TYPE2_SHARES)
    assert len({p.depot for p in params}) >= 4 and {p.depot for p in params} <= set(DEPOTS)
    # every (roof, shape, share) combination once among the first 27 members
    combos = Counter((p.roof_kind, p.zone_shape, p.type2_share) for p in params[:27])
    assert len(combos) == 27
    for p, env in zip(params, family, strict=True):
        z2 = next(z for z in env.division if z.type == 2)
        assert abs(z2.mask.mean() - p.type2_share) < 0.03  # the share the grid holds
        assert env.depot == p.depot_cell and env.shape == (p.rows, p.cols)


def test_roof_kinds_build_what_they_say(family):
    for i, env in enumerate(family):
        kind = family_params(i).roof_kind
        occ = env.occ
        roofed = ~occ[0] & occ[2:].any(axis=0)  # free ground under something
        assert roofed.any()
        # levels of the obstacles over free ground
        lowest = np.argmax(occ[2:] & roofed, axis=0)[roofed] + 2
        if kind == "flat":
            assert set(lowest.tolist()) == {2} and not occ[3:][:, roofed].any()
        elif kind == "canopy":  # the canopy at level 3 (6 m) beside a building
            assert set(lowest.tolist()) == {3}
        else:  # stacked: a roof at level 2 and, over part of it, a free level 3 then 4
            stack = roofed & occ[2] & ~occ[3] & occ[4]
            assert stack.any()


def test_index_out_of_range_is_refused():
    for bad in (-1, FAMILY_SIZE, 1.0, True):
        with pytest.raises(InputError, match="index must be an integer"):
            family_params(bad)
    with pytest.raises(MapFormatError, match="unknown built-in map 'F99'"):
        load_named("F99")


def test_the_docs_table_is_the_generators():
    page = (ROOT / "docs" / "generated" / "family.md").read_text(encoding="utf-8")
    regenerate = "python -m dicpp.world family --out docs/generated/family.md"
    assert page == family_markdown(), f"out of date: run {regenerate}"
    lines = family_markdown().splitlines()
    assert len(lines) == 2 + FAMILY_SIZE and lines[2].startswith("| F00 | 60 x 70 |")


def test_family_cli_check(tmp_path):
    out = tmp_path / "family.md"
    run = [sys.executable, "-m", "dicpp.world", "family", "--out", str(out)]
    assert subprocess.run(run, capture_output=True, text=True, cwd=ROOT).returncode == 0
    assert out.read_text(encoding="utf-8") == family_markdown()
    ok = subprocess.run([*run, "--check"], capture_output=True, text=True, cwd=ROOT)
    assert ok.returncode == 0 and "up to date" in ok.stdout
    out.write_text("stale\n", encoding="utf-8")
    stale = subprocess.run([*run, "--check"], capture_output=True, text=True, cwd=ROOT)
    assert stale.returncode == 1 and "out of date" in stale.stdout
