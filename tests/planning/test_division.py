"""The automatic division search: scores that bound what they claim, valid plans, determinism."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import cdist

from dicpp.errors import PlanInputError
from dicpp.planning.configuration import plan_configuration
from dicpp.planning.context import PlanningContext
from dicpp.planning.division import (
    EXHAUSTIVE_CELLS,
    HeightSearch,
    _plan_full,
    score_candidate,
    score_divisions,
    search_division,
)
from dicpp.planning.options import DEFAULT_OPTIONS, Method
from dicpp.planning.tour import validate
from dicpp.planning.zones import single_height, two_heights
from dicpp.world import Environment, load, save
from dicpp.world.division_candidates import axis_cuts, check_candidate, refinements
from dicpp.world.mapfolder import zones_auto

ALPHA = 60.0


def _shed_map() -> Environment:
    """12 x 16, one roof at level 2 over rows 3-7, cols 6-11, on four corner posts."""
    occ = np.zeros((4, 12, 16), bool)
    occ[2, 3:8, 6:12] = True
    for i, j in ((3, 6), (3, 11), (7, 6), (7, 11)):
        occ[:3, i, j] = True
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0)


def _xyz(env, pts):
    pts = np.asarray(pts).reshape(-1, 3)
    return np.stack([pts[:, 2] + 0.5, pts[:, 1] + 0.5, env.z[pts[:, 0]]], axis=1)


def test_zone_bounds_are_below_the_zone_tours():
    """ZoneScore.bound (MST with the depot) never exceeds the planned zone tour's cost."""
    env = _shed_map()
    ctx = PlanningContext(env, ALPHA)
    for cand in axis_cuts(env)[::4]:
        s = score_candidate(ctx, cand)
        for zs, zone in zip(s.zones, cand.division, strict=True):
            plan = (single_height if zone.type == 1 else two_heights)(
                env, zone, zs.level, ALPHA, ctx=ctx)
            assert plan.feasible and zs.n_points == plan.tour.n_points
            assert zs.bound <= plan.cost + 1e-9


def test_score_is_a_spanning_tree_of_the_union():
    """The score is at least the union's MST with the depot (computed here), as documented."""
    env = _shed_map()
    ctx = PlanningContext(env, ALPHA)
    cand = refinements(env, axis_cuts(env)[3], stride=4)[0]
    s = score_candidate(ctx, cand)
    pts = [(0, *env.depot)]
    for zs, zone in zip(s.zones, cand.division, strict=True):
        cs = ctx.covering_set(zone, zs.level, None if zone.type == 1 else 1)
        pts += [tuple(p) for p in cs.points]
    xyz = _xyz(env, pts)
    union_mst = minimum_spanning_tree(cdist(xyz, xyz)).sum()
    assert s.score >= union_mst - 1e-9
    assert np.isclose(s.score, sum(z.tree for z in s.zones) + s.links)


def test_search_finds_the_roofed_block_in_a_type_2_zone_and_its_best_tour(tmp_path):
    """`zones: auto` on a map with one roofed block: the block lies in the type-2 zone."""
    save(_shed_map(), tmp_path / "m")
    path = tmp_path / "m" / "map.yaml"
    path.write_text(yaml.safe_dump({**yaml.safe_load(path.read_text()), "zones": "auto"}))
    assert zones_auto(tmp_path / "m")
    env = load(tmp_path / "m")
    found = search_division(env, ALPHA, "merge2", max_zones=3, n_full=2)
    block = np.zeros(env.shape, bool)
    block[3:8, 6:12] = True
    type2 = [z for z in found.division if z.type == 2]
    assert len(type2) == 1 and (type2[0].mask | ~block).all()
    assert not any((z.mask & block).any() for z in found.division if z.type == 1)
    # the best merged tour is the full grid's best of that division, planned again here
    again = plan_configuration(check_candidate(env, found.division), ALPHA, "merge2")
    assert again.best[1] == pytest.approx(found.cost, rel=1e-12)
    assert found.cost == min(p.cost for p in found.planned if p.key is not None)
    validate(found.env, found.tour, found.env.free_ground, alpha_deg=ALPHA)
    assert "| 1 |" in found.markdown() and "whole map" in found.markdown()


def test_the_same_seed_gives_the_same_division():
    env = _shed_map()
    runs = [search_division(env, 70.0, "merge2", max_zones=3, n_full=1) for _ in range(2)]
    a, b = runs
    assert (a.division.labels() == b.division.labels()).all()
    assert [z.name for z in a.division] == [z.name for z in b.division]
    assert a.cost == b.cost
    assert [s.score for s in a.scores] == [s.score for s in b.scores]


@pytest.mark.parametrize("k", [3, 4])
@pytest.mark.parametrize("merge", ["merge2", "tsp_union"])
def test_k_zone_divisions_plan_end_to_end_and_validate(k, merge):
    env = _shed_map()
    cand = axis_cuts(env)[5]  # cut row 6
    while cand.k < k:
        cand = refinements(env, cand, stride=4)[0]
    env_d = check_candidate(env, cand.division)
    res = plan_configuration(env_d, ALPHA, merge, levels=(1, 3))
    assert res.costs.ndim == k and res.best is not None
    assert len(res.tours) == np.isfinite(res.costs).sum() > 0
    for tour in res.tours.values():
        validate(env_d, tour, env_d.free_ground, alpha_deg=ALPHA)
        assert tour.zone.count("+") == k - 1


def test_four_zones_at_five_levels_take_the_pruned_search_and_its_best_is_exhaustive():
    """5^4 = 625 cells > EXHAUSTIVE_CELLS: pruned, with the exhaustive grid's best cost."""
    base = _shed_map()
    occ = np.concatenate([base.occ, np.zeros((2, *base.shape), bool)])
    env = Environment(occ, [0, 2, 4, 6, 8, 10], cell_m=2.0)
    cand = axis_cuts(env)[5]
    while cand.k < 4:
        cand = refinements(env, cand, stride=4)[0]
    ctx = PlanningContext(env, 85.0)
    scored = score_candidate(ctx, cand)
    env_d = check_candidate(env, cand.division)
    planned, _ = _plan_full(env_d, scored, ctx, Method.merge2, (1, 2, 3, 4, 5), DEFAULT_OPTIONS)
    assert planned.search is HeightSearch.pruned
    full = plan_configuration(env_d, 85.0, "merge2")
    assert full.costs.size == 625 > EXHAUSTIVE_CELLS
    assert planned.cost == pytest.approx(full.best[1], rel=1e-12)
    validate(env_d, planned.tour, env_d.free_ground, alpha_deg=85.0)


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"max_zones": 5}, "max_zones: must be 2, 3 or 4"),
        ({"n_full": 0}, "n_full"),
        ({"stride": 0}, "stride"),
        ({"merge": "merge9"}, "merge"),
    ],
)
def test_bad_arguments_are_refused(kw, message):
    kw = {"merge": "merge2", **kw}
    with pytest.raises(PlanInputError, match=message):
        search_division(_shed_map(), ALPHA, kw.pop("merge"), **kw)


def test_show_draws_the_division_it_found(tmp_path):
    save(_shed_map(), tmp_path / "m")
    out = tmp_path / "m.png"
    r = subprocess.run(
        [sys.executable, "-m", "dicpp.world", "show", str(tmp_path / "m"), "--division", "auto",
         "--alpha", "70", "--max-zones", "2", "--n-full", "1", "--out", str(out), "--dpi", "20"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[-1] == str(out) and lines[0].startswith("| rank |")
    assert out.stat().st_size > 0


def _score_fields(s) -> tuple:
    return (s.candidate.name, s.score, s.links, s.reason,
            [(z.zone, z.type, z.level, z.n_points, z.tree, z.bound) for z in s.zones])  # fmt: skip


def test_scores_kept_per_zone_equal_each_candidate_scored_on_its_own():
    """`score_divisions` scores a zone shared by many candidates once; every candidate's
    score is still the one `score_candidate` gives it alone, on a fresh context."""
    env = _shed_map()
    got = score_divisions(env, ALPHA, max_zones=3, beam=2, stride=4)
    assert len(got.scores) > 20
    zones = {(z.name, np.packbits(z.mask).tobytes())
             for s in got.scores for z in s.candidate.division}  # fmt: skip
    n_zones = sum(len(s.candidate.division) for s in got.scores)
    assert len(zones) < n_zones  # candidates do share zones: the memo has work to save
    for s in [*got.scores, got.whole_map]:
        alone = score_candidate(PlanningContext(env, ALPHA), s.candidate)
        assert _score_fields(alone) == _score_fields(s)


def test_a_search_given_its_scores_and_contexts_finds_what_it_finds_alone():
    """`search_division` with ``scores`` and ``plan_context`` (a cache's hooks) returns the
    search of its own: the same scores, planned candidates, best cell and tour."""
    env = _shed_map()
    kw = {"max_zones": 3, "beam": 2, "stride": 4, "n_full": 2}
    alone = search_division(env, ALPHA, "merge2", **kw)
    scores = score_divisions(env, ALPHA, max_zones=3, beam=2, stride=4)
    asked = []

    def plan_context(env_d, search):
        asked.append(search)
        return PlanningContext(env_d, ALPHA)

    given = search_division(env, ALPHA, "merge2", scores=scores, plan_context=plan_context, **kw)
    assert [_score_fields(s) for s in given.scores] == [_score_fields(s) for s in alone.scores]
    assert len(asked) == len(alone.planned) and set(asked) == {HeightSearch.exhaustive}
    for a, b in zip(given.planned, alone.planned, strict=True):
        assert (a.scored.candidate.name, a.key, a.cost) == (b.scored.candidate.name, b.key, b.cost)
    np.testing.assert_array_equal(given.tour.polyline, alone.tour.polyline)
    assert given.markdown() == alone.markdown()
