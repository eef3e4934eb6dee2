"""Intervals and verdicts of the evidence page: a paired, seeded percentile bootstrap.

A comparison of the divided map against the whole map is a set of paired units (the
same seed, or the same map, planned both ways). Its statistic is the **ratio of sums**
``sum(divided) / sum(whole)`` over the units (a ratio of means, so a unit with a large
cost or time weighs as much as it costs). `ratio_interval` resamples the units with
replacement, pairs kept together, and takes the 2.5 and 97.5 percentiles of the
resampled ratios (``numpy.quantile``'s default, linear interpolation). It is
deterministic: with at most `EXHAUSTIVE_LIMIT` possible resamples (``n ** n``: n <= 5)
every resample is enumerated once, the exact bootstrap distribution; above it
`N_RESAMPLES` resamples are drawn with the generator seeded by `SEED`.

`verdict` combines a cost interval and a time interval into "pays", "does not pay"
or "tie" (`TIE_TOLERANCE`, module `dicpp.report.evidence` for where the intervals
come from):

* **pays**: the cost ratio's interval lies entirely at or below ``1 + TIE_TOLERANCE``
  (the divided tour is cheaper, or dearer by at most the tolerance) **and** the time
  ratio's interval lies entirely below 1 (the division is faster);
* **does not pay**: the cost interval lies entirely above ``1 + TIE_TOLERANCE``, or
  the time interval lies entirely above 1;
* **tie**: anything else (an interval across the line).

A 1-2 % cost difference is what a different tie-break of the greedy cover makes, so
it is no win: the cost axis alone calls a ratio below ``1 - TIE_TOLERANCE`` "cheaper",
above ``1 + TIE_TOLERANCE`` "dearer" and between them "same cost" (`cost_side`).

Examples
--------
>>> lo, hi = ratio_interval([1.0, 3.0], [2.0, 2.0])
>>> round(lo, 4), round(hi, 4)
(0.5375, 1.4625)
>>> verdict((0.95, 1.005), (0.5, 0.8)), verdict((1.02, 1.05), (0.5, 0.8))
('pays', 'does not pay')
>>> verdict((0.9, 0.95), (0.9, 1.1))
'tie'
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from dicpp.errors import InputError

__all__ = ["EXHAUSTIVE_LIMIT", "LEVEL", "NOT_JUDGED", "N_RESAMPLES", "SEED", "TIE_TOLERANCE",
           "cost_side", "envelope", "exponent_interval", "ratio_interval", "resample_indices",
           "time_side", "verdict", "work_ratios", "work_side"]

#: Relative cost difference within which two tours cost the same (1 %).
TIE_TOLERANCE = 0.01
#: Coverage of the intervals.
LEVEL = 0.95
#: Resamples drawn when they are too many to enumerate, and the seed of their generator.
N_RESAMPLES, SEED = 10_000, 0
#: Work counters the time axis does not judge: the merge is the division's own step, a
#: few milliseconds (finding 2) that the whole map never does, so its ratio is always
#: infinite and would say "slower" whatever the other stages did.
NOT_JUDGED = ("work_merge_evaluations",)
#: Largest number of possible resamples (``n ** n``) that is enumerated exactly.
EXHAUSTIVE_LIMIT = 5 ** 5


def resample_indices(n: int, *, exhaustive: bool | None = None,
                     n_resamples: int = N_RESAMPLES, seed: int = SEED) -> np.ndarray:
    """The resamples of ``n`` units as rows of unit indices, shape (resamples, n).

    ``exhaustive`` None: every resample when ``n ** n <= EXHAUSTIVE_LIMIT``, else
    ``n_resamples`` drawn with ``numpy.random.default_rng(seed)``.

    >>> resample_indices(2).tolist()
    [[0, 0], [0, 1], [1, 0], [1, 1]]
    """
    if n < 1:
        raise InputError("a bootstrap needs at least one unit")
    if exhaustive is None:
        exhaustive = n ** n <= EXHAUSTIVE_LIMIT
    if exhaustive:
        return np.array(list(itertools.product(range(n), repeat=n)), dtype=np.int64)
    return np.random.default_rng(seed).integers(0, n, size=(n_resamples, n))


def ratio_interval(divided: Sequence[float], whole: Sequence[float], *, level: float = LEVEL,
                   exhaustive: bool | None = None, n_resamples: int = N_RESAMPLES,
                   seed: int = SEED) -> tuple[float, float]:
    """Percentile interval of ``sum(divided) / sum(whole)`` over paired units.

    Parameters
    ----------
    divided, whole : sequence of float
        One value per unit, in the same order (unit i planned both ways).
    level : float
        Coverage (0.95: the 2.5 and 97.5 percentiles).
    exhaustive, n_resamples, seed
        `resample_indices`.

    Returns
    -------
    (float, float)
        ``(lo, hi)``; one unit gives the point ``(r, r)``. A resample whose whole-map
        sum is 0 has no ratio and is left out (nan when all are).

    Raises
    ------
    InputError
        Unequal lengths or no unit.

    Examples
    --------
    >>> ratio_interval([2.0, 4.0, 6.0], [4.0, 8.0, 12.0])
    (0.5, 0.5)
    """
    d, w = np.asarray(divided, dtype=float), np.asarray(whole, dtype=float)
    if d.shape != w.shape or d.ndim != 1:
        raise InputError(f"paired units: {d.size} divided values against {w.size} whole-map")
    idx = resample_indices(d.size, exhaustive=exhaustive, n_resamples=n_resamples, seed=seed)
    num, den = d[idx].sum(axis=1), w[idx].sum(axis=1)
    keep = den > 0
    if not keep.any():
        return (float("nan"), float("nan"))
    r = num[keep] / den[keep]
    tail = (1.0 - level) / 2
    lo, hi = np.quantile(r, [tail, 1.0 - tail])
    return (float(lo), float(hi))


def exponent_interval(n: Sequence[float], seconds: Sequence[float], *, level: float = LEVEL,
                      n_resamples: int = N_RESAMPLES, seed: int = SEED
                      ) -> tuple[float, float]:  # fmt: skip
    """Percentile interval of the exponent k of ``seconds = c * n ** k`` over the points.

    Resamples the (n, seconds) points with replacement (`resample_indices`) and fits
    each on a log-log scale by least squares; a resample with fewer than two distinct
    sizes has no fit and is left out. Points with a non-positive value are dropped.

    >>> lo, hi = exponent_interval([10, 20, 40, 80], [1.0, 4.0, 16.0, 64.0])
    >>> round(lo, 9), round(hi, 9)
    (2.0, 2.0)
    """
    x, y = np.asarray(n, dtype=float), np.asarray(seconds, dtype=float)
    keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    lx, ly = np.log(x[keep]), np.log(y[keep])
    if len(np.unique(lx)) < 2:
        return (float("nan"), float("nan"))
    idx = resample_indices(lx.size, n_resamples=n_resamples, seed=seed)
    bx, by = lx[idx], ly[idx]
    mx, my = bx.mean(axis=1, keepdims=True), by.mean(axis=1, keepdims=True)
    sxx = ((bx - mx) ** 2).sum(axis=1)
    ok = sxx > 1e-12
    k = ((bx - mx) * (by - my)).sum(axis=1)[ok] / sxx[ok]
    tail = (1.0 - level) / 2
    lo, hi = np.quantile(k, [tail, 1.0 - tail])
    return (float(lo), float(hi))


def envelope(intervals: Sequence[tuple[float, float]]) -> tuple[float, float]:
    """The smallest interval holding every one of ``intervals`` (nan ones left out).

    The work axis of a comparison: the division does less work when every counter's
    interval is below 1, that is when the envelope is.

    >>> envelope([(0.5, 0.8), (0.7, 0.9)])
    (0.5, 0.9)
    """
    ok = [(lo, hi) for lo, hi in intervals if np.isfinite(lo) and np.isfinite(hi)]
    if not ok:
        return (float("nan"), float("nan"))
    return (min(lo for lo, _ in ok), max(hi for _, hi in ok))


def cost_side(ci: tuple[float, float], tol: float = TIE_TOLERANCE) -> str:
    """"cheaper", "dearer" or "same cost" of a cost-ratio interval (module docstring).

    >>> cost_side((0.95, 0.98)), cost_side((0.995, 1.0)), cost_side((1.02, 1.1))
    ('cheaper', 'same cost', 'dearer')
    """
    lo, hi = ci
    if hi < 1.0 - tol:
        return "cheaper"
    if lo > 1.0 + tol:
        return "dearer"
    return "same cost"


def time_side(ci: tuple[float, float]) -> str:
    """"faster", "slower" or "same time" of a time- or work-ratio interval.

    >>> time_side((0.5, 0.9)), time_side((0.9, 1.1)), time_side((1.1, 1.2))
    ('faster', 'same time', 'slower')
    """
    lo, hi = ci
    if hi < 1.0:
        return "faster"
    if lo > 1.0:
        return "slower"
    return "same time"


def work_ratios(divided: Sequence[dict[str, int]], whole: Sequence[dict[str, int]],
                **kw) -> dict[str, tuple[float, tuple[float, float]]]:
    """Ratio and interval (`ratio_interval`) of every judged work counter over paired units.

    A counter neither side does is left out, and so are `NOT_JUDGED`. A counter only
    the division does (the whole map's sum 0, the division's positive: e.g. exact
    solves of zone TSPs small enough for them) is infinitely more work: ``(inf, (inf,
    inf))``, never dropped.

    >>> work_ratios([{"work_a": 2, "work_b": 3, "work_merge_evaluations": 9}],
    ...             [{"work_a": 4, "work_b": 0, "work_merge_evaluations": 0}])
    {'work_a': (0.5, (0.5, 0.5)), 'work_b': (inf, (inf, inf))}
    """
    out: dict[str, tuple[float, tuple[float, float]]] = {}
    names = sorted(set().union(*divided, *whole) - set(NOT_JUDGED))
    inf = float("inf")
    for c in names:
        d = [float(u.get(c, 0)) for u in divided]
        w = [float(u.get(c, 0)) for u in whole]
        if sum(w) > 0:
            out[c] = (sum(d) / sum(w), ratio_interval(d, w, **kw))
        elif sum(d) > 0:
            out[c] = (inf, (inf, inf))
    return out


def work_side(intervals: Sequence[tuple[float, float]], tol: float = TIE_TOLERANCE) -> str:
    """"faster", "slower" or "same time" of the work counters' ratio intervals.

    A counter whose interval lies within ``tol`` of 1 (both sides did the same work, as
    the sensing of the same levels, or a greedy cover a few gain updates apart) says
    nothing and is left out, as a cost within the tolerance is the same cost; of the
    others, the division is faster when none is above 1 and at least one is below,
    slower when none is below 1 and at least one above, and neither when they disagree.

    >>> work_side([(1.0, 1.0), (0.5, 0.8)]), work_side([(0.9999, 1.0), (1.2, 2.0)])
    ('faster', 'slower')
    >>> work_side([(0.5, 0.8), (1.2, 2.0)]), work_side([(1.0, 1.0)])
    ('same time', 'same time')
    """
    ok = [(lo, hi) for lo, hi in intervals if not (np.isnan(lo) or np.isnan(hi))]
    judged = [(lo, hi) for lo, hi in ok if not (lo >= 1.0 - tol and hi <= 1.0 + tol)]
    if judged and all(hi <= 1.0 for _, hi in judged) and any(hi < 1.0 for _, hi in judged):
        return "faster"
    if judged and all(lo >= 1.0 for lo, _ in judged) and any(lo > 1.0 for lo, _ in judged):
        return "slower"
    return "same time"


def verdict(cost: tuple[float, float], time: tuple[float, float],
            tol: float = TIE_TOLERANCE, *, side: str | None = None) -> str:
    """"pays", "does not pay" or "tie" of a cost and a time interval (module docstring).

    ``side``: the time axis's side when it is already judged (`work_side`); else
    `time_side` of ``time``. A nan interval is unknown: it cannot say "pays", nor
    "does not pay" alone.
    """
    c_lo, c_hi = cost
    side = time_side(time) if side is None else side
    if c_lo > 1.0 + tol or side == "slower":
        return "does not pay"
    if c_hi <= 1.0 + tol and side == "faster":
        return "pays"
    return "tie"
