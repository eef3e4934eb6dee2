"""dicpp.planning.options: the planners' options, their checks and their cache key."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dicpp.errors import PlanInputError
from dicpp.planning.options import ALL_MERGES, MERGES, Method, PlanOptions, merge_method
from dicpp.tsp import TspMethod

#: A value for every field, each different from its default.
CHANGED = {"K": 2, "perception": 0.5, "tsp_method": "highs", "tsp_time_limit": 3.0, "seed": 7,
           "agp": "exact", "agp_node_limit": 50}


def test_key_is_every_field_in_order():
    opts = PlanOptions(**CHANGED)
    assert [f.name for f in dataclasses.fields(PlanOptions)] == list(CHANGED)
    assert opts.key() == (2, 0.5, "highs", 3.0, 7, "exact", 50)
    assert type(opts.key()[2]) is str and type(opts.key()[5]) is str  # plain, not enum members
    assert PlanOptions().key() == (1, 0.0, "local", None, 0, "greedy", 10_000)


def test_key_without_leaves_out_only_the_named_fields():
    # the zone plans' key (dicpp.planning.zones) drops K, which only chose the covering set
    opts = PlanOptions(**CHANGED)
    assert opts.key(without=("K",)) == opts.key()[1:]
    assert PlanOptions(K=3).key(without=("K",)) == PlanOptions().key(without=("K",))
    with pytest.raises(PlanInputError, match="nope"):
        opts.key(without=("nope",))


@pytest.mark.parametrize("name", list(CHANGED))
def test_key_changes_with_every_field(name):
    # a field that does not change the key would share cache entries across its values
    assert PlanOptions().replace(**{name: CHANGED[name]}).key() != PlanOptions().key()


def test_fields_are_normalised():
    opts = PlanOptions(K=np.int64(2), perception=1, tsp_method=TspMethod.gurobi,
                       tsp_time_limit=5, seed=np.int32(3))  # fmt: skip
    assert (type(opts.K), type(opts.seed), type(opts.perception)) == (int, int, float)
    assert opts.tsp_method is TspMethod.gurobi and opts.tsp_time_limit == 5.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"K": 0}, "K: expected an integer >= 1, got 0"),
        ({"K": 1.0}, "K: expected an integer >= 1, got 1.0"),
        ({"seed": -1}, "seed: expected an integer >= 0, got -1"),
        ({"seed": True}, "seed: expected an integer >= 0, got True"),
        ({"perception": -0.5}, "perception: expected a finite number >= 0, got -0.5"),
        ({"perception": math.nan}, "perception: expected a finite number >= 0, got nan"),
        ({"perception": "much"}, "perception: expected a finite number >= 0, got 'much'"),
        ({"tsp_time_limit": 0}, "tsp_time_limit: expected a finite number > 0, got 0"),
        ({"tsp_time_limit": math.inf}, "tsp_time_limit: expected a finite number > 0, got inf"),
        ({"tsp_method": "fast"},
         "tsp_method: expected one of local, certified, gurobi, highs, heuristic, exact, "
         "got 'fast'"),
    ],
)
def test_checks_name_the_field(kwargs, message):
    with pytest.raises(PlanInputError) as e:
        PlanOptions(**kwargs)
    assert str(e.value) == message


def test_merge_method():
    assert [merge_method(str(m)) for m in ALL_MERGES] == list(ALL_MERGES)
    assert MERGES == (Method.merge1, Method.merge2, Method.tsp_union)  # the thesis's, in order
    choices = "merge1, merge2, tsp_union, merge1_opt, merge2_opt"
    for bad in ("whole_map", "lawnmower", "merge3", 2):
        with pytest.raises(PlanInputError) as e:
            merge_method(bad)
        assert str(e.value) == f"merge: expected one of {choices}, got {bad!r}"
    assert {m.base for m in ALL_MERGES} == set(MERGES)
    assert [m for m in Method if m.reoptimised] == [Method.merge1_opt, Method.merge2_opt]
