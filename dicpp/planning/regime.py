"""Which regime plans a map: the faithful pipeline when it fits a budget, else the scalable one.

The faithful pipeline (`dicpp.planning.configuration`) builds one Theta* table over every
covering point of the map and casts one ray per (viewpoint, ground cell) pair of every
level, so its time and memory grow faster than the map (``results/bench/scale.md``).
`forecast_faithful` predicts both from the map alone, with no coverage set computed:

* the table's points: ``POINTS_FACTOR x sum over levels of g / (pi min(r_k, SIGHT_CAP)^2)``,
  with ``g`` the free ground cells and ``r_k`` the ground radius of level k; the cap
  stands for obstacles, which keep a wide cone from seeing its whole disc;
* the sensing rays: ``sum over levels of (free voxels of the level) x pi r_k^2``;
* the seconds: ``SECONDS_POINTS x (points / 1000)^1.7 + SECONDS_RAYS x (rays / 1e8)^1.7``.

The constants were fitted on the nine runs of the scale study that finished (tiles of
map A, 50x50 to 200x200 at 60 and 85 deg, 2-core AMD EPYC, Merge 2 over every pair): the
points within 15 % and the seconds within about 20 % of every run. A forecast is a
function of the map and the angle only, never of a clock, so the choice repeats.

`choose_regime` resolves ``regime=auto``: faithful when the forecast table holds at
most `BUDGET_POINTS` points and the forecast time is at most `BUDGET_SECONDS`, else
scalable (for the methods the scalable regime plans, `SCALABLE_METHODS`); the reason
says which bound decided.

Examples
--------
>>> from dicpp.world.builtin import load_builtin
>>> choice = choose_regime(load_builtin("A"), 60.0)
>>> str(choice.regime), choice.forecast.points < BUDGET_POINTS
('faithful', True)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dicpp._validators import check_alpha, check_choice, check_level
from dicpp.errors import PlanInputError
from dicpp.planning.options import SCALABLE_METHODS, Method, Regime
from dicpp.world.environment import Environment

__all__ = [
    "BUDGET_POINTS",
    "BUDGET_SECONDS",
    "Forecast",
    "RegimeChoice",
    "choose_regime",
    "forecast_faithful",
]

#: Covering points per ideal disc packing: the greedy cover's overlap (fitted, see above).
POINTS_FACTOR = 2.2
#: Cells of ground radius beyond which a cone sees little more (obstacles), for the points.
SIGHT_CAP = 7.5
#: Seconds of the faithful plan per (1000 points)^1.7 and per (1e8 rays)^1.7 (fitted).
SECONDS_POINTS = 24.3
SECONDS_RAYS = 5.96
#: Bytes per pair of points of a Theta* table (distances, sight, kept, path pointers).
TABLE_BYTES_PER_PAIR = 18

#: The faithful regime's budget under ``regime=auto``: a table of at most this many
#: points (its per-pair arrays about 0.6 GiB) ...
BUDGET_POINTS = 6000
#: ... and a forecast of at most this many seconds (the scale issue's five minutes).
BUDGET_SECONDS = 300.0


@dataclass(frozen=True)
class Forecast:
    """What the faithful plan of a map is predicted to cost (module docstring).

    Attributes
    ----------
    points : int
        Points of its Theta* table.
    rays : float
        Sensing rays (viewpoint, ground cell pairs within range) over its levels.
    seconds : float
        Wall seconds on a 2-core machine like the one the constants were fitted on.
    table_gib : float
        The table's per-pair arrays, GiB.
    """

    points: int
    rays: float
    seconds: float
    table_gib: float

    def fits(self) -> bool:
        """Whether the forecast is within `BUDGET_POINTS` and `BUDGET_SECONDS`."""
        return self.points <= BUDGET_POINTS and self.seconds <= BUDGET_SECONDS

    def text(self) -> str:
        """One line: the table's points and memory, the seconds."""
        return (f"a table of about {self.points} points ({self.table_gib:.2f} GiB) "
                f"and about {self.seconds:.0f} s")  # fmt: skip


@dataclass(frozen=True)
class RegimeChoice:
    """The regime a job runs under and why (`choose_regime`)."""

    regime: Regime
    reason: str
    forecast: Forecast


def forecast_faithful(
    env: Environment, alpha_deg: float, levels: Sequence[int] | None = None
) -> Forecast:
    """The faithful plan's forecast over ``levels`` (None: every flight level).

    Examples
    --------
    >>> import numpy as np
    >>> env = Environment(np.zeros((3, 40, 40), bool), [0, 2, 4], cell_m=2.0)
    >>> f = forecast_faithful(env, 60.0)    # an empty 40 x 40 field, radii 1.7 and 3.5 cells
    >>> f.points, f.fits()
    (467, True)
    """
    a = check_alpha(alpha_deg, error=PlanInputError)
    lv = range(1, env.n_levels) if levels is None else [
        check_level(k, env.n_levels, "levels", PlanInputError) for k in levels]
    g = float(env.free_ground.sum())
    tan = float(np.tan(np.radians(a)))
    points = rays = 0.0
    for k in lv:
        r = float(env.z[k]) * tan
        capped = min(r, SIGHT_CAP)
        points += g / max(np.pi * capped * capped, 1.0)
        rays += float((~env.occ[k]).sum()) * np.pi * r * r
    n = int(round(POINTS_FACTOR * points))
    seconds = SECONDS_POINTS * (n / 1000) ** 1.7 + SECONDS_RAYS * (rays / 1e8) ** 1.7
    return Forecast(points=n, rays=rays, seconds=float(seconds),
                    table_gib=TABLE_BYTES_PER_PAIR * n * n / 2**30)  # fmt: skip


def choose_regime(
    env: Environment,
    alpha_deg: float,
    regime: Regime | str = Regime.auto,
    *,
    method: Method | str = Method.merge2,
    levels: Sequence[int] | None = None,
) -> RegimeChoice:
    """The regime that plans ``env`` at ``alpha_deg`` with ``method`` (module docstring).

    ``faithful`` and ``scalable`` are kept as asked (``scalable`` only for
    `SCALABLE_METHODS`); ``auto`` becomes ``faithful`` when the forecast fits the
    budget or the method has no scalable plan, else ``scalable``.

    Raises
    ------
    PlanInputError
        An unknown regime, or ``scalable`` for a method it does not plan.

    Examples
    --------
    >>> from dicpp.world.builtin import load_builtin
    >>> c = choose_regime(load_builtin("B"), 85.0, "scalable")
    >>> str(c.regime), c.reason
    ('scalable', 'regime=scalable was asked for')
    """
    asked = Regime(str(check_choice(regime, tuple(Regime), "regime", PlanInputError)))
    m = Method(str(method))
    forecast = forecast_faithful(env, alpha_deg, levels)
    if asked is Regime.scalable and m not in SCALABLE_METHODS:
        names = ", ".join(str(x) for x in SCALABLE_METHODS)
        raise PlanInputError(f"regime: scalable merges zone cycles with {names}, not {m}")
    if asked is not Regime.auto:
        return RegimeChoice(asked, f"regime={asked} was asked for", forecast)
    budget = f"the budget of {BUDGET_POINTS} points and {BUDGET_SECONDS:g} s"
    if forecast.fits():
        return RegimeChoice(Regime.faithful, f"auto: the faithful plan's forecast, "
                            f"{forecast.text()}, fits {budget}", forecast)  # fmt: skip
    if m not in SCALABLE_METHODS:
        return RegimeChoice(Regime.faithful, f"auto: the forecast, {forecast.text()}, exceeds "
                            f"{budget}, but {m} has no scalable plan", forecast)  # fmt: skip
    return RegimeChoice(Regime.scalable, f"auto: the faithful plan's forecast, "
                        f"{forecast.text()}, exceeds {budget}", forecast)  # fmt: skip
