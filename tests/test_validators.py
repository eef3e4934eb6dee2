"""dicpp._validators: one wording for the same mistake, and the caller's error class."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dicpp._validators import blank_as_none, check_choice, check_finite, check_int
from dicpp.errors import ConfigError, InputError, PlanInputError
from dicpp.planning.options import Method
from dicpp.tsp import TspMethod


def test_check_int():
    assert check_int(3, 0, "seed") == 3 and type(check_int(np.uint8(3), 0, "seed")) is int
    for bad in (-1, True, 2.0, "2", None):
        with pytest.raises(ConfigError) as e:
            check_int(bad, 0, "seed", ConfigError)
        assert str(e.value) == f"seed: expected an integer >= 0, got {bad!r}"


def test_check_finite():
    assert check_finite("2.5", "x") == 2.5 and check_finite(0, "p", at_least=0) == 0.0
    assert check_finite(-math.pi, "x") == -math.pi  # no bound: any finite number
    cases = [  # (value, bounds, how the bound reads)
        (math.inf, {}, ""), (math.nan, {}, ""), ("two", {}, ""), (True, {}, ""),
        (None, {}, ""), (-0.1, {"at_least": 0}, " >= 0"), (0.0, {"above": 0}, " > 0"),
        (1.0, {"above": 1.5}, " > 1.5"),
    ]  # fmt: skip
    for value, bounds, reads in cases:
        with pytest.raises(PlanInputError) as e:
            check_finite(value, "f", PlanInputError, **bounds)
        assert str(e.value) == f"f: expected a finite number{reads}, got {value!r}"


def test_check_choice_lists_plain_values():
    assert check_choice("merge1", tuple(Method), "merge") == "merge1"
    with pytest.raises(InputError) as e:
        check_choice("x", (TspMethod.local, TspMethod.highs), "tsp.method")
    assert str(e.value) == "tsp.method: expected one of local, highs, got 'x'"
    with pytest.raises(InputError) as e:
        check_choice(3, (1, 2), "n")
    assert str(e.value) == "n: expected one of 1, 2, got 3"


def test_blank_as_none():
    assert [blank_as_none(v) for v in (None, "", "  \t", "a", " a ")] == [None] * 3 + ["a", " a "]
    assert blank_as_none(0) == 0  # only text can be blank
