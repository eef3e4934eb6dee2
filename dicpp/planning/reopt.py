"""Re-optimising a merged tour: a local search on its order over the Theta* table.

Merge 1 and Merge 2 join zone tours without changing the order inside either, so a
merged tour may cross itself or leave a covering point stranded next to the seam
(thesis §5.3.2: "the merge algorithms do not optimize the sequence order").
`reoptimise` repairs that with a deterministic descent, `dicpp.tsp.local_search`
(2-opt and Or-opt, the moves of the TSP engine's local search, without its kicks) on
the sub-matrix of ``table.D`` over the depot and the tour's
points, until no improving move is left. It costs a few table look-ups per move, a
small fraction of the TSP over the union, which searches the same points from
scratch (and the union's exact solvers far more).

The re-optimised `Tour` keeps the covering points (so the coverage), the zone, the
levels, P and the parts' TSP fields of its input; only the order and the polyline
change. Its ``seconds["merge"]`` adds the search to the merge that produced the input.
When the search finds nothing shorter on the table, the input's order is kept.

Examples
--------
>>> import numpy as np
>>> from dicpp.planning.tour import PointTable, tour_from_sequence
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
>>> table = PointTable.build(env, [[1, 0, 2], [1, 2, 0], [1, 2, 2]])
>>> crossed = tour_from_sequence(table, [2, 1, 3], zone="a+b")   # (2,0), (0,2), (2,2)
>>> better = reoptimise(crossed, table)   # the diagonal (2,0)-(0,2) is gone
>>> better.points[:, 1:].tolist(), better.zone, round(crossed.cost, 4), round(better.cost, 4)
([[2, 0], [2, 2], [0, 2]], 'a+b', 10.0645, 8.4721)
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from dicpp.errors import MergeInputError
from dicpp.planning.tour import PointTable, Tour, tour_from_sequence
from dicpp.tsp import local_search
from dicpp.tsp.heuristic import LOCAL_SEARCH_ROUNDS

__all__ = ["reoptimise"]


def reoptimise(
    tour: Tour,
    table: PointTable,
    *,
    or3opt: bool = False,
    max_rounds: int = LOCAL_SEARCH_ROUNDS,
) -> Tour:
    """``tour`` with its covering points reordered by a local search to a local optimum.

    Parameters
    ----------
    tour : Tour
        Typically a merged tour; every covering point must be a row of ``table``.
    table : PointTable
        The Theta* table the tour was built on (its paths give the new polyline).
    or3opt : bool
        Also try segment insertions of any length (`dicpp.tsp.local_search`). Off
        for ``merge1_opt`` / ``merge2_opt``: on the thesis maps it reaches another
        local optimum, shorter on some maps and longer on others, at about the same cost.
    max_rounds : int
        Most descent rounds (a count; the thesis maps reach the optimum in a few).

    Returns
    -------
    Tour
        The same covering points, starting and ending at the depot, never longer
        than ``tour`` (its ``length`` on ``table``); ``seconds["merge"]`` grows by the
        time of this call. The other fields are ``tour``'s.

    Raises
    ------
    MergeInputError
        A covering point of ``tour`` is not in ``table``.
    TspInputError
        A bad ``max_rounds``.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 1, 6), bool), [0, 2], cell_m=2.0)
    >>> table = PointTable.build(env, [[1, 0, 2], [1, 0, 4]])
    >>> line = tour_from_sequence(table, [1, 2], seconds={"merge": 0.0})
    >>> same = reoptimise(line, table)   # out and back along a line: already optimal
    >>> same.points.tolist() == line.points.tolist(), same.seconds["merge"] >= 0.0
    (True, True)
    """
    t0 = time.perf_counter()
    try:
        rows = table.rows(tour.points)
    except KeyError as e:
        raise MergeInputError(f"tour (zone {tour.zone!r}): {e.args[0]}") from None
    nodes = np.concatenate([[0], rows]).astype(np.int64)
    res = local_search(
        table.D[np.ix_(nodes, nodes)], np.arange(len(nodes)), or3opt=or3opt,
        max_rounds=max_rounds,
    )  # fmt: skip
    seq = nodes[res.order[1:]]
    seconds = dict(tour.seconds)
    # The table is symmetric, yet the polyline length sums it in flight order: compare
    # the cycles exactly as the tours will measure them, and keep the input on a tie.
    if np.array_equal(seq, rows) or table.cycle_length(seq) >= table.cycle_length(rows):
        out = tour
    else:
        out = tour_from_sequence(
            table, seq, perception=tour.perception, zone=tour.zone, levels=tour.levels,
            tsp_solver=tour.tsp_solver, tsp_gap=tour.tsp_gap, tsp_optimal=tour.tsp_optimal,
            tsp_clock=tour.tsp_clock,
        )  # fmt: skip
    seconds["merge"] = seconds.get("merge", 0.0) + (time.perf_counter() - t0)
    # its local search's moves are not counted: the work is the base merge's
    return replace(out, seconds=seconds, work=dict(tour.work))
