"""Candidate divisions from the grid: each valid by the loader's own checks; each rule's shape."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from dicpp.errors import MapError, MapFormatError, ZoneTypeError
from dicpp.world import Division, Environment, Zone, load, load_builtin, save, validate_map
from dicpp.world.division_candidates import (
    CandidateRule,
    axis_cuts,
    candidate_divisions,
    check_candidate,
    column_types,
    corridor_regions,
    partition_key,
    refinements,
    roof_regions,
)
from dicpp.world.mapfolder import zones_auto


def _shed_map() -> Environment:
    """12 x 16, one roof at level 2 over rows 3-7, cols 6-11, on four corner posts."""
    occ = np.zeros((4, 12, 16), bool)
    occ[2, 3:8, 6:12] = True
    for i, j in ((3, 6), (3, 11), (7, 6), (7, 11)):
        occ[:3, i, j] = True
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0)


def _roofed(occ: np.ndarray) -> np.ndarray:
    """Columns with a free voxel under an occupied one, computed level by level here."""
    out = np.zeros(occ.shape[1:], bool)
    for k in range(1, occ.shape[0]):
        out |= occ[k] & ~occ[k - 1]
    return out


def _assert_valid(env: Environment, division: Division) -> None:
    """The loader's own checks, and the same properties computed independently."""
    checked = validate_map(Environment(env.occ, env.heights_m, cell_m=env.cell_m, depot=env.depot,
                                   division=division))  # fmt: skip
    assert checked.division is division
    count = sum(z.mask.astype(int) for z in division)
    assert (count == 1).all()  # disjoint and covering
    roofed = _roofed(env.occ)
    for z in division:
        assert z.type == (2 if (roofed & z.mask).any() else 1)
        assert (z.mask & ~env.occ[0]).any()  # something to cover


def test_column_types_match_the_roof_rule():
    env = _shed_map()
    t = column_types(env.occ)
    assert (t == 2).sum() == 5 * 6 - 4  # under the roof, posts aside
    assert (t[3:8, 6:12] == 2).sum() == 26 and (t[:3] == 1).all()


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_every_grid_candidate_of_a_builtin_map_is_valid(name):
    env = load_builtin(name)
    cands = candidate_divisions(env, seed=0)
    r, c = env.shape
    assert sum(x.rule is CandidateRule.cut for x in cands) == (r - 1) + (c - 1)
    assert {x.rule for x in cands} == {CandidateRule.cut, CandidateRule.roofs,
                                       CandidateRule.corridors}  # fmt: skip
    assert len({partition_key(x.division) for x in cands}) == len(cands)
    for x in cands:
        _assert_valid(env, x.division)
    # the recursive rule too, on one division per map
    for x in refinements(env, cands[len(cands) // 2], stride=7):
        assert x.k == 3
        _assert_valid(env, x.division)


def test_axis_cuts_are_the_half_planes():
    env = Environment(np.zeros((2, 3, 4), bool), [0, 2])
    cands = axis_cuts(env)
    assert [x.name for x in cands] == ["cut row 1", "cut row 2", "cut col 1", "cut col 2",
                                       "cut col 3"]  # fmt: skip
    north = cands[1].division.zone("north").mask
    assert north[:2].all() and not north[2:].any()
    west = cands[3].division.zone("west").mask
    assert west[:, :2].all() and not west[:, 2:].any()


def test_a_candidate_made_into_a_map_folder_loads_back(tmp_path):
    """The loader itself (map.yaml and zones.png) accepts a non-rectangular candidate."""
    env = load_builtin("C")
    cand = next(x for x in candidate_divisions(env) if x.rule is CandidateRule.corridors)
    save(check_candidate(env, cand.division), tmp_path / "c")
    back = load(tmp_path / "c")
    assert partition_key(back.division) == partition_key(cand.division)
    assert [z.type for z in back.division] == [z.type for z in cand.division]


def test_the_roof_rule_finds_the_obvious_block():
    env = _shed_map()
    by_name = {x.name: x for x in roof_regions(env, margins=(0, 2))}
    roofs = by_name["roofs +0"].division.zone("roofs")
    expected = np.zeros(env.shape, bool)
    expected[3:8, 6:12] = True  # the roof's bounding box, posts included
    assert roofs.type == 2 and (roofs.mask == expected).all()
    assert by_name["roofs +0"].division.zone("open").type == 1
    grown = by_name["roofs +2"].division.zone("roofs").mask
    assert grown.sum() == (5 + 4) * (6 + 4)


def test_corridor_borders_run_mid_corridor():
    occ = np.zeros((3, 6, 12), bool)
    occ[:, 1:5, 1:3] = True  # a building in the west, columns 1-2
    occ[:, 1:5, 9:11] = True  # one in the east, columns 9-10
    env = Environment(occ, [0, 2, 4])
    (cand,) = corridor_regions(env, groups=(2,))
    west = cand.division.zones[0].mask
    # nearest building: columns 0-5 are nearer (or as near) the west one, 6-11 the east
    assert (west[:, :6]).all() and not west[:, 6:].any()


def test_the_same_seed_gives_the_same_candidates():
    env = load_builtin("C")
    one = corridor_regions(env, seed=5)
    two = corridor_regions(env, seed=5)
    assert [partition_key(x.division) for x in one] == [partition_key(x.division) for x in two]
    assert [[z.name for z in x.division] for x in one] == [[z.name for z in x.division]
                                                           for x in two]  # fmt: skip


def test_refinements_split_one_zone_in_two():
    env = _shed_map()
    parent = axis_cuts(env)[0]  # cut row 1
    seen: set[bytes] = set()
    kids = refinements(env, parent, stride=3, seen=seen)
    assert kids and all(x.k == 3 and x.rule is CandidateRule.recursive for x in kids)
    for x in kids:
        old = {z.name: z.mask for z in parent.division}
        split = [n for n in old if n not in {z.name for z in x.division}]
        assert len(split) == 1
        parts = [z.mask for z in x.division if z.name.startswith(split[0] + ".")]
        assert len(parts) == 2 and ((parts[0] | parts[1]) == old[split[0]]).all()
    assert refinements(env, parent, stride=3, seen=seen) == []  # each partition once
    with pytest.raises(MapError, match="stride"):
        refinements(env, parent, stride=0)


def test_check_candidate_refuses_what_the_loader_refuses():
    env = _shed_map()
    west = np.zeros(env.shape, bool)
    west[:, :8] = True
    with pytest.raises(ZoneTypeError, match="declared type 1"):
        check_candidate(env, Division((Zone("w", 1, west), Zone("e", 2, ~west))))
    occ = np.zeros((2, 2, 3), bool)
    occ[:, :, 2] = True  # column 2 is a wall at every level
    wall = np.zeros((2, 3), bool)
    wall[:, 2] = True
    with pytest.raises(MapError, match="no free ground cell"):
        check_candidate(Environment(occ, [0, 2]),
                        Division((Zone("a", 1, ~wall), Zone("b", 1, wall))))  # fmt: skip


def test_zones_auto_in_map_yaml(tmp_path):
    save(_shed_map(), tmp_path / "m")
    path = tmp_path / "m" / "map.yaml"
    data = yaml.safe_load(path.read_text())
    assert not zones_auto(tmp_path / "m")
    path.write_text(yaml.safe_dump({**data, "zones": "auto"}))
    assert zones_auto(tmp_path / "m") and zones_auto(path)
    assert load(tmp_path / "m").division is None
    path.write_text(yaml.safe_dump({**data, "zones": "auto", "types": {0: 1}}))
    with pytest.raises(MapFormatError, match="types: only allowed with a zones label image"):
        load(tmp_path / "m")
