"""Comparing environments (dicpp.world.compare)."""

from __future__ import annotations

from dicpp.world import Division, Zone, environment_equal
from dicpp.world.builtin import load_builtin
from dicpp.world.compare import environment_differences
from tests.world.world_cases import round_trip_cases


def test_environment_equal_detects_each_field():
    env = round_trip_cases()[3]
    occ = env.occ.copy()
    occ[1, 0, 5] = True
    other = env.division.zones
    swapped = Division((other[1], other[0]))
    retyped = Division((Zone(other[0].name, 2, other[0].mask), other[1]))
    variants = [
        env.replace(occ=occ),
        env.replace(heights_m=[0, 2, 5]),
        env.replace(cell_m=1.0),
        env.replace(depot=(0, 1)),
        env.replace(name="x"),
        env.replace(division=None),
        env.replace(division=swapped),
        env.replace(division=retyped),
    ]
    assert environment_equal(env, env.replace())
    for v in variants:
        assert not environment_equal(env, v)
        assert not environment_equal(v, env)


def test_differences_are_reported():
    env = load_builtin("A")
    occ = env.occ.copy()
    occ[3, 40, 50] = not occ[3, 40, 50]
    diffs = environment_differences(env, env.replace(occ=occ, cell_m=1.0))
    assert diffs == ["cell_m: 2.0 vs 1.0", "level 3: 1 cells differ, e.g. row 40 col 50"]
