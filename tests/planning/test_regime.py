"""The regime forecast and ``regime=auto``'s choice (`dicpp.planning.regime`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dicpp.errors import PlanInputError
from dicpp.planning.options import Method, Regime
from dicpp.planning.regime import (
    BUDGET_POINTS,
    BUDGET_SECONDS,
    choose_regime,
    forecast_faithful,
)
from dicpp.world import Environment
from dicpp.world.builtin import load_builtin
from dicpp.world.generate import city


def test_forecast_of_an_open_field_by_hand():
    # 40 x 40 open field, levels at 2 m and 4 m of 2 m cells: z = 1 and 2 cells, so at
    # 60 deg the radii are sqrt(3) and 2 sqrt(3), both below the sight cap of 7.5 cells
    env = Environment(np.zeros((3, 40, 40), bool), [0, 2, 4], cell_m=2.0)
    f = forecast_faithful(env, 60.0)
    discs = [math.pi * 3.0, math.pi * 12.0]
    assert f.points == round(2.2 * sum(1600 / d for d in discs))
    assert f.rays == pytest.approx(1600 * sum(discs))
    assert f.table_gib == pytest.approx(18 * f.points**2 / 2**30)
    # one level only: its own disc alone
    assert forecast_faithful(env, 60.0, levels=[2]).points == round(2.2 * 1600 / discs[1])


def test_the_sight_cap_bounds_the_disc_of_a_wide_cone():
    env = Environment(np.zeros((2, 50, 50), bool), [0, 40], cell_m=2.0)  # z = 20 cells
    f = forecast_faithful(env, 85.0)  # radius 228 cells, capped at 7.5 for the points
    assert f.points == round(2.2 * 2500 / (math.pi * 7.5**2))
    assert f.rays == pytest.approx(2500 * math.pi * (20 * math.tan(math.radians(85))) ** 2)


@pytest.mark.parametrize("name", ["A", "B", "C"])
@pytest.mark.parametrize("fov", [60.0, 85.0])
def test_auto_keeps_the_thesis_maps_faithful(name, fov):
    choice = choose_regime(load_builtin(name), fov)
    assert choice.regime is Regime.faithful
    assert choice.forecast.fits() and "fits" in choice.reason


@pytest.mark.parametrize("fov", [60.0, 85.0])
def test_auto_goes_scalable_on_the_400_city_and_says_why(fov):
    env = city(400, 400, seed=0)  # the scale issue's 400 x 400 x 6 city of roofed blocks
    choice = choose_regime(env, fov)
    assert choice.regime is Regime.scalable
    f = choice.forecast
    assert f.points > BUDGET_POINTS or f.seconds > BUDGET_SECONDS
    assert "exceeds" in choice.reason and str(f.points) in choice.reason
    # a method the scalable regime does not plan stays faithful, and says so
    kept = choose_regime(env, fov, method=Method.tsp_union)
    assert kept.regime is Regime.faithful and "no scalable plan" in kept.reason


def test_an_explicit_regime_is_kept_or_refused():
    env = load_builtin("A")
    assert choose_regime(env, 60.0, "scalable").regime is Regime.scalable
    assert choose_regime(env, 60.0, "faithful").regime is Regime.faithful
    with pytest.raises(PlanInputError, match="regime: scalable merges"):
        choose_regime(env, 60.0, "scalable", method="whole_map")
    with pytest.raises(PlanInputError, match="regime"):
        choose_regime(env, 60.0, "fast")
