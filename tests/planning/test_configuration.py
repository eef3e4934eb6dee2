"""plan_configuration and whole_map_row on the hand-made maps of tests/maps.py."""

from __future__ import annotations

import logging

import numpy as np
import pytest

import dicpp.planning.merge as merge_mod
from dicpp.errors import NotDividedError, PlanInputError
from dicpp.planning import context as coverage_mod
from dicpp.planning.configuration import plan_configuration, whole_map_row
from dicpp.planning.context import PlanningContext
from dicpp.planning.options import PlanOptions
from dicpp.planning.tour import validate
from dicpp.world import Division, Zone
from tests.maps import DEPOT_XYZ, HAND_SHED_SHAPE, hand_env, shed_env, voxel_xyz

R, C = HAND_SHED_SHAPE
EVERYTHING = np.ones((R, C), bool)


@pytest.fixture(scope="module")
def hand_results():
    env = hand_env()
    ctx = PlanningContext(env, 85.0)
    out = {m: plan_configuration(env, 85.0, m, ctx=ctx) for m in ("merge1", "merge2", "tsp_union")}
    return env, ctx, out


def test_hand_checked_merged_cost(hand_results):
    """Row h3 x column h1: one point p1 (west, level 3) and one p2 (east, level 1).

    Every merge of two one-point tours is the triangle depot -> p1 -> p2 -> depot
    (either direction, same length). The three segments are straight and free: the
    depot-p1 segment passes over the ground-only box at z >= 2; p1-p2 descends from
    z = 3 to 1 and reaches the corner roof's columns (x >= 14) only in its last
    fifth, where z < 1.5; p2-depot stays at z <= 1 and north of the box.
    """
    env, _, out = hand_results
    for res in out.values():
        p1 = res.zone_plans["west"][3].tour.points
        p2 = res.zone_plans["east"][1].tour.points
        assert len(p1) == len(p2) == 1
        a, b = voxel_xyz(env, p1[0]), voxel_xyz(env, p2[0])
        expected = (
            np.linalg.norm(a - DEPOT_XYZ) + np.linalg.norm(b - a) + np.linalg.norm(DEPOT_XYZ - b)
        )
        assert res.costs[res.single_levels.index(3), 0] == pytest.approx(expected, abs=1e-9)
        assert res.tours[(3, 1)].cost == pytest.approx(expected, abs=1e-9)
        assert res.tours[(3, 1)].n_points == 2


def test_grid_shape_labels_best_and_validation(hand_results):
    env, ctx, out = hand_results
    assert ctx.n_builds == 1  # one Theta* table for all zone plans and all merges
    for merge, res in out.items():
        assert res.merge == merge and res.env_name == "hand"
        assert res.zones == ("west", "east") and res.zone_types == (1, 2)
        assert res.single_levels == (1, 2, 3)
        assert res.two_pairs == ((1, 1), (2, 1), (3, 1))
        assert res.costs.shape == (3, 3) and np.isfinite(res.costs).all()
        assert set(res.tours) == {(r, c) for r in (1, 2, 3) for c in (1, 2, 3)}
        i, j = np.unravel_index(np.argmin(res.costs), res.costs.shape)
        assert res.best == ((res.single_levels[i], res.two_pairs[j][0]), res.costs[i, j])
        for (r, c), t in res.tours.items():
            assert t.cost == res.costs[r - 1, c - 1]
            assert t.zone in ("west+east", "east+west")
            validate(env, t, EVERYTHING, alpha_deg=85.0)
        for zname, plans in res.zone_plans.items():
            for p in plans.values():
                validate(env, p.tour, env.division.zone(zname).mask, alpha_deg=85.0)
        assert {"sensing", "art_gallery", "theta_star", "tsp", "merge", "total", "wall"} <= set(
            res.seconds
        )
    # tsp_union over the same points is never worse than Merge 1 on a proven-optimal solve
    u, m1 = out["tsp_union"], out["merge1"]
    for key, t in u.tours.items():
        if t.tsp_optimal:
            assert t.cost <= m1.tours[key].cost + 1e-9
    assert "Single h3" in out["merge2"].markdown() and "h1,3" in out["merge2"].markdown()


def test_markdown_is_the_thesis_layout(hand_results):
    """Rows Single h1..h3, columns h1, h1,2, h1,3; the best cell bold, costs to `digits`."""
    _, _, out = hand_results
    res = out["merge2"]
    lines = res.markdown(digits=2).splitlines()
    assert lines[:2] == ["| merge2 | h1 | h1,2 | h1,3 |", "|---|---:|---:|---:|"]
    best = (res.single_levels.index(res.best[0][0]), res.best[0][1] - 1)
    for i, h in enumerate(res.single_levels):
        cells = [f"{c:.2f}" for c in res.costs[i]]
        if i == best[0]:
            cells[best[1]] = f"**{cells[best[1]]}**"
        assert lines[2 + i] == f"| Single h{h} | " + " | ".join(cells) + " |"


def test_labels_follow_the_fixed_level_K():
    """With K = 2 the pairs (1, 2), (2, 2), (3, 2) read h1,2, h2, h2,3."""
    env = shed_env()
    res = plan_configuration(env, 60.0, "merge1", options=PlanOptions(K=2))
    assert res.markdown().splitlines()[0] == "| merge1 | h1,2 | h2 | h2,3 |"
    row = whole_map_row(env, 60.0, options=PlanOptions(K=2))
    assert row.pairs == ((1, 2), (2, 2), (3, 2))
    assert row.markdown().splitlines()[0] == "| whole map | h1,2 | h2 | h2,3 |"


def test_zone_tours_are_planned_once_and_reused(monkeypatch):
    env = shed_env()
    calls = {"ag": 0, "merge": []}
    real_ag, real_m1 = coverage_mod.art_gallery, merge_mod.merge1

    def counting_ag(*a, **k):
        calls["ag"] += 1
        return real_ag(*a, **k)

    def recording_m1(t1, t2, table):
        calls["merge"].append((t1, t2))
        return real_m1(t1, t2, table)

    monkeypatch.setattr(coverage_mod, "art_gallery", counting_ag)
    monkeypatch.setattr(merge_mod, "merge1", recording_m1)
    ctx = PlanningContext(env, 60.0)
    res = plan_configuration(env, 60.0, "merge1", ctx=ctx)
    # west: 3 levels; east: h1 alone + (h, then K on the rest) for h = 2, 3
    assert calls["ag"] == 3 + 1 + 2 * 2
    assert ctx.n_builds == 1
    assert len(calls["merge"]) == 9
    for n, (t1, t2) in enumerate(calls["merge"]):
        r, c = res.single_levels[n // 3], res.two_pairs[n % 3][0]
        assert t1 is res.zone_plans["west"][r].tour
        assert t2 is res.zone_plans["east"][c].tour
    # a second merge method on the same context reuses every zone tour
    res2 = plan_configuration(env, 60.0, "merge2", ctx=ctx)
    assert calls["ag"] == 8 and ctx.n_builds == 1
    for z in ("west", "east"):
        for lv in (1, 2, 3):
            assert res2.zone_plans[z][lv].tour is res.zone_plans[z][lv].tour


def test_infeasible_cells_are_nan_and_best_is_the_finite_argmin(caplog):
    """With K = 2 the shed's deep cells are seen by neither level 2 nor 3 (test_zones)."""
    env = shed_env()
    with caplog.at_level(logging.INFO, logger="dicpp.planning"):
        res = plan_configuration(env, 60.0, "merge2", options=PlanOptions(K=2))
    lines = [r.getMessage() for r in caplog.records]
    assert any("not seen" in line for line in lines) and "merged tours" in lines[-1]
    assert res.two_pairs == ((1, 2), (2, 2), (3, 2))
    assert np.isfinite(res.costs[:, 0]).all()
    assert np.isnan(res.costs[:, 1:]).all()
    assert set(res.tours) == {(r, 1) for r in (1, 2, 3)}
    i = int(np.argmin(res.costs[:, 0]))
    assert res.best == ((res.single_levels[i], 1), res.costs[i, 0])
    assert not res.zone_plans["east"][2].feasible and not res.zone_plans["east"][3].feasible
    assert "—" in res.markdown()
    for t in res.tours.values():
        validate(env, t, EVERYTHING, alpha_deg=60.0)


def test_same_seed_same_configuration_twice():
    a = plan_configuration(shed_env(), 60.0, "merge2", options=PlanOptions(seed=3))
    b = plan_configuration(shed_env(), 60.0, "merge2", options=PlanOptions(seed=3))
    for res in (a, b):
        assert all(p.tour.tsp_optimal for zp in res.zone_plans.values() for p in zp.values())
    assert np.array_equal(a.costs, b.costs)
    assert a.best == b.best
    for key in a.tours:
        assert np.array_equal(a.tours[key].points, b.tours[key].points)
        assert np.array_equal(a.tours[key].polyline, b.tours[key].polyline)


def test_three_zones_merge_pairwise():
    env = hand_env()
    west = np.zeros((R, C), bool)
    west[:, :5] = True
    mid = np.zeros((R, C), bool)
    mid[:, 5:8] = True
    div = Division((Zone("east", 2, ~(west | mid)), Zone("mid", 1, mid), Zone("west", 1, west)))
    env3 = env.replace(division=div)
    res = plan_configuration(env3, 85.0, "merge2", levels=(2, 3))
    assert res.zones == ("mid", "west", "east") and res.zone_types == (1, 1, 2)
    assert res.costs.shape == (2, 2, 2) and np.isfinite(res.costs).all()
    assert len(res.tours) == 8
    flat = int(np.argmin(res.costs))
    idx = np.unravel_index(flat, res.costs.shape)
    assert res.best[1] == res.costs[idx]
    assert res.best[0] == tuple((2, 3)[i] for i in idx)
    for key, t in res.tours.items():
        parts = [res.zone_plans[z][lv].tour for z, lv in zip(res.zones, key, strict=True)]
        assert t.n_points == sum(p.n_points for p in parts)
        assert sorted(t.zone.split("+")) == ["east", "mid", "west"]
        validate(env3, t, EVERYTHING, alpha_deg=85.0)
    with pytest.raises(PlanInputError, match="two zones"):
        res.markdown()


def test_whole_map_row():
    env = shed_env()
    row = whole_map_row(env, 60.0, levels=(1, 3))
    assert row.pairs == ((1, 1), (3, 1))
    assert np.isfinite(row.costs).all()
    for h, p in row.plans.items():
        assert p.zone == "map" and p.tour.cost == row.costs[(1, 3).index(h)]
        validate(env, p.tour, EVERYTHING, alpha_deg=60.0)
    assert row.best[1] == row.costs.min()
    assert "h1,3" in row.markdown()


def test_undivided_and_bad_arguments():
    env = shed_env()
    plain = env.replace(division=None)
    with pytest.raises(NotDividedError, match="whole_map"):
        plan_configuration(plain, 60.0, "merge1")
    one = Division((Zone("all", 2, EVERYTHING),))
    with pytest.raises(NotDividedError, match="single zone"):
        plan_configuration(env.replace(division=one), 60.0, "merge1")
    with pytest.raises(PlanInputError, match="merge"):
        plan_configuration(env, 60.0, "merge3")
    with pytest.raises(PlanInputError, match="levels"):
        plan_configuration(env, 60.0, "merge1", levels=(1, 4))
    with pytest.raises(PlanInputError, match="levels"):
        plan_configuration(env, 60.0, "merge1", levels=(2, 2))
