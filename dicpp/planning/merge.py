"""Joining zone tours into one tour: Merge 1, Merge 2 and the TSP over the union.

Thesis §4.3 (Algorithms 5 and 6) and §5.3.5; beyond the thesis, `merge_zones` also
runs ``merge1_opt`` / ``merge2_opt``: the base merge, then `dicpp.planning.reopt.reoptimise`
(a local search on the merged order). Every function works on one
`~dicpp.planning.tour.PointTable` that holds the depot and the covering points of every tour
it is given, so the search loops read ``table.D`` only and never run Theta*; the
merged tour's polyline is then rebuilt from the table's stored Theta* paths by
`~dicpp.planning.tour.tour_from_sequence`, so it is as flyable as the parts.

Bookkeeping shared by every merged `~dicpp.planning.tour.Tour`:

- ``zone`` is ``f"{t1.zone}+{t2.zone}"`` in argument order (whatever order the
  merge chose), ``levels`` the sorted union of the parts' levels, ``perception``
  the parts' common P (they must agree);
- ``seconds`` is the key-wise sum of the parts' ``seconds`` plus ``"merge"``, the
  wall time of the merge call itself (`tsp_union` puts its solve under ``"tsp"``
  and only the rest under ``"merge"``);
- ``work`` is the parts' work (`dicpp.planning.options.add_work`: summed, the shared
  Theta* table's counts once) plus ``"merge_evaluations"``, the candidate joins the merge
  evaluated (Merge 1: its 2 orders; Merge 2: the ``(n + 1) x m x 2`` insertions of each
  role tried; the TSP over the union: none, its solve's work goes under ``tsp_*``);
- ``tsp_solver`` is ``"+".join`` of the parts' non-empty solver names, ``tsp_gap``
  the largest gap of the parts, ``tsp_clock`` whether any part's TSP was stopped by
  its clock, and ``tsp_optimal`` whether every part was proven
  optimal: these describe the parts' orders, the merge itself has no bound.
  `tsp_union` reports its own solve instead.

Examples
--------
>>> import numpy as np
>>> from dicpp.planning.tour import PointTable, tour_from_sequence
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 1, 6), bool), [0, 2], cell_m=2.0)
>>> table = PointTable.build(env, [[1, 0, 1], [1, 0, 2], [1, 0, 4], [1, 0, 5]])
>>> a = tour_from_sequence(table, table.rows([[1, 0, 1], [1, 0, 2]]), zone="a")
>>> b = tour_from_sequence(table, table.rows([[1, 0, 4], [1, 0, 5]]), zone="b")
>>> m = merge1(a, b, table)
>>> m.zone, m.points[:, 2].tolist(), round(m.cost, 6)
('a+b', [1, 2, 4, 5], 10.513233)
>>> round(merge2(a, b, table).cost, 6), round(tsp_union(a, b, table).cost, 6)
(10.513233, 10.513233)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from dicpp.errors import MergeInputError
from dicpp.planning.options import DEFAULT_OPTIONS, Method, PlanOptions, add_work, merge_method
from dicpp.planning.reopt import reoptimise
from dicpp.planning.tour import PointTable, Tour, tour_from_sequence
from dicpp.tsp import solve_tsp

__all__ = ["merge1", "merge2", "merge_zones", "merged_work", "tsp_union"]


# -- what the three merges share --------------------------------------------------------


def _rows(table: PointTable, tour: Tour, what: str) -> np.ndarray:
    try:
        return table.rows(tour.points)
    except KeyError as e:
        raise MergeInputError(f"{what} (zone {tour.zone!r}): {e.args[0]}") from None


def _check_parts(table: PointTable, tours: Sequence[Tour], names: Sequence[str]) -> list:
    """Table rows of every tour; no row may appear twice, P must agree."""
    rows = [_rows(table, t, n) for t, n in zip(tours, names, strict=True)]
    allrows = np.concatenate(rows) if rows else np.zeros(0, np.int64)
    uniq, counts = np.unique(allrows, return_counts=True)
    if (counts > 1).any():
        p = tuple(int(v) for v in table.dm.points[uniq[counts > 1][0]])
        raise MergeInputError(
            f"{', '.join(names)}: covering point {p} appears more than once in the tours"
        )
    perc = {float(t.perception) for t in tours}
    if len(perc) > 1:
        raise MergeInputError(
            f"{', '.join(names)}: perception costs differ ({sorted(perc)}), cannot merge"
        )
    return rows


def _sum_seconds(tours: Sequence[Tour]) -> dict[str, float]:
    out: dict[str, float] = {}
    for t in tours:
        for k, v in t.seconds.items():
            out[k] = out.get(k, 0.0) + float(v)
    return out


def _build(
    table: PointTable,
    seq: np.ndarray,
    parts: Sequence[Tour],
    t0: float,
    *,
    solve=None,
    evaluations: int = 0,
) -> Tour:
    """The merged `Tour` of rows ``seq``, with the bookkeeping of the module docstring."""
    seconds = _sum_seconds(parts)
    work = add_work(*(t.work for t in parts), {"merge_evaluations": int(evaluations)})
    if solve is None:
        solver = "+".join(t.tsp_solver for t in parts if t.tsp_solver)
        gap = max((float(t.tsp_gap) for t in parts), default=0.0)
        optimal = all(t.tsp_optimal for t in parts)
        clock = any(t.tsp_clock for t in parts)
        solve_s = 0.0
    else:
        solver, gap, optimal, solve_s = solve.solver, solve.gap, solve.optimal, solve.seconds
        clock = solve.stopped_by_clock
        seconds["tsp"] = seconds.get("tsp", 0.0) + solve_s
        work = add_work(work, {f"tsp_{k}": v for k, v in solve.work.items()})
    levels = sorted({int(k) for t in parts for k in t.levels})
    tour = tour_from_sequence(
        table,
        seq,
        perception=parts[0].perception if parts else 0.0,
        zone="+".join(t.zone for t in parts),
        levels=tuple(levels),
        seconds=seconds,
        tsp_solver=solver,
        tsp_gap=gap,
        tsp_optimal=optimal,
        tsp_clock=clock,
        work=work,
    )
    # timed after the polyline is built, so "merge" includes it
    seconds["merge"] = seconds.get("merge", 0.0) + (time.perf_counter() - t0 - solve_s)
    return replace(tour, seconds=seconds)


# -- Merge 1 ---------------------------------------------------------------------------


def merge1(t1: Tour, t2: Tour, table: PointTable) -> Tour:
    """Thesis Algorithm 5: fly one tour, then the other, each in its own order.

    Of ``d -> a1..an -> d`` and ``d -> b1..bm -> d`` the merged tour is either
    ``d -> a1..an -> b1..bm -> d`` or ``d -> b1..bm -> a1..an -> d``: the first tour
    loses its last edge, the second its first edge, and the new edge joins the last
    point of the first to the first point of the second. Neither tour is reversed.

    Which tour goes first: the thesis swaps the tours when
    ``lastEdge1 + firstEdge2 < firstEdge1 + lastEdge2``, i.e. it compares only the
    removed depot edges and ignores the new edge. Here both orders are evaluated in
    full on ``table.D``, ``c1 + c2 - removed + added`` (the two candidate new edges
    are ``D[an, b1]`` and ``D[bm, a1]``), and the cheaper is kept, ``t1`` first on a
    tie. This agrees with the thesis's test whenever the two candidate new edges have
    the same length, and is never worse otherwise.

    A tour with no points leaves the other unchanged (two empty tours give the
    empty tour depot -> depot).

    Parameters
    ----------
    t1, t2 : Tour
        Tours whose covering points are all rows of ``table`` (and disjoint).
    table : PointTable
        Distances and Theta* paths over the depot and both tours' points.

    Returns
    -------
    Tour
        See the module docstring for zone, levels, seconds and TSP fields.

    Raises
    ------
    MergeInputError
        A covering point is missing from ``table`` or is in both tours, or P differs.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 1, 6), bool), [0, 2], cell_m=2.0)
    >>> table = PointTable.build(env, [[1, 0, 4], [1, 0, 5], [1, 0, 1], [1, 0, 2]])
    >>> far = tour_from_sequence(table, [1, 2], zone="far")
    >>> near = tour_from_sequence(table, [3, 4], zone="near")
    >>> m = merge1(far, near, table)   # the near tour is flown first
    >>> m.zone, m.points[:, 2].tolist()
    ('far+near', [1, 2, 4, 5])
    """
    t0 = time.perf_counter()
    a, b = _check_parts(table, (t1, t2), ("t1", "t2"))
    ab, ba = np.concatenate([a, b]), np.concatenate([b, a])
    seq = ba if table.cycle_length(ba) < table.cycle_length(ab) else ab
    return _build(table, seq, (t1, t2), t0, evaluations=2)


# -- Merge 2 ---------------------------------------------------------------------------


def _insertion(D: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    """Best sequence and its cycle length with ``a`` external and ``b`` internal."""
    if len(b) == 0:
        seq = a.copy()
    else:
        e = np.concatenate([[0], a, [0]])
        e0, e1 = e[:-1], e[1:]  # external edge i is (e0[i], e1[i]), i = 0..n
        bj, bp = b, np.roll(b, 1)  # polygon edge j is (bp[j], bj[j]) = (b_{j-1}, b_j)
        removed = D[e0, e1][:, None] + D[bp, bj][None, :]
        s1 = D[e0[:, None], bj[None, :]] + D[bp[None, :], e1[:, None]]
        s2 = D[e0[:, None], bp[None, :]] + D[bj[None, :], e1[:, None]]
        delta = np.stack([s1, s2], axis=-1) - removed[:, :, None]
        # C order: external edge from the depot on, then polygon edge from the closing
        # one (b_m, b_1) on, then strategy 1 before 2; argmin keeps the first minimum
        i, j, s = np.unravel_index(int(np.argmin(delta)), delta.shape)
        path = np.concatenate([b[j:], b[:j]])  # b_j .. b_m b_1 .. b_{j-1}
        if s == 1:
            path = path[::-1]
        seq = np.concatenate([a[:i], path, a[i:]])
    s_ = np.concatenate([[0], seq, [0]])
    return seq.astype(np.int64), float(D[s_[:-1], s_[1:]].sum())


def _insertions(n_ext: int, n_int: int) -> int:
    """Candidates `_insertion` evaluates: every external edge x polygon edge x strategy."""
    return (n_ext + 1) * n_int * 2


def merge2(t_ext: Tour, t_int: Tour, table: PointTable, *, both_roles: bool = True) -> Tour:
    """Thesis Algorithm 6: open the internal tour into a loop and splice it in.

    The external tour ``d -> c1..cn -> d`` keeps the depot at both ends. The internal
    tour ``d -> b1..bm -> d`` loses its two depot edges and gains ``(bm, b1)``, so it
    becomes the closed polygon ``b1..bm``. For every external edge ``(c_i, c_i+1)``
    and every polygon edge ``(b_j-1, b_j)``, both edges are removed and the polygon is
    spliced in one of two ways:

    - strategy 1: ``c_i -> b_j, b_j+1, .., b_j-1 -> c_i+1`` (polygon in its own order);
    - strategy 2: ``c_i -> b_j-1, b_j-2, .., b_j -> c_i+1`` (polygon reversed).

    The cheapest of all ``(n + 1) x m x 2`` candidates is kept, evaluated in full on
    ``table.D`` with numpy (the thesis's pseudo-code picks the strategy from the
    returning edge alone; comparing the full change is the well-defined reading).

    Choices where the thesis is not explicit:

    - The external edges include the two at the depot, ``(d, c1)`` and ``(cn, d)``:
      the merged tour still starts and ends at the depot, and an external tour with
      one point (or none, edge ``(d, d)``) has somewhere to splice. Consequently the
      two orders Merge 1 considers are candidates here too, so Merge 2 is never
      costlier than Merge 1 on the same pair.
    - An internal tour with one point is a polygon with a single point (an edge of
      length 0): it is inserted into the best external edge. An empty internal tour
      leaves the external tour unchanged.
    - Ties go to the first candidate in the order: external edge from the depot on,
      polygon edge from the closing edge ``(bm, b1)`` on, strategy 1 before 2, and
      (with ``both_roles``) ``t_ext`` as external before ``t_int``.

    Parameters
    ----------
    t_ext, t_int : Tour
        External and internal tour (disjoint covering points, all rows of ``table``).
    table : PointTable
    both_roles : bool
        Also run with the roles swapped and keep the cheaper, as the thesis does "to
        search for the optimal solution". The thesis notes that for its A/B divisions
        one role suffices (the optimum always had the same tour external); pass False
        to run the given roles only.

    Returns
    -------
    Tour
        ``zone`` is ``f"{t_ext.zone}+{t_int.zone}"`` whichever role won.

    Raises
    ------
    MergeInputError
        A covering point is missing from ``table`` or is in both tours, or P differs.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 5), bool), [0, 2], cell_m=2.0)
    >>> pts = [[1, 0, 4], [1, 2, 4], [1, 0, 2], [1, 2, 2]]
    >>> table = PointTable.build(env, pts)
    >>> ext = tour_from_sequence(table, table.rows(pts[:2]))
    >>> inner = tour_from_sequence(table, table.rows(pts[2:]))
    >>> m = merge2(ext, inner, table, both_roles=False)
    >>> m.points.tolist()   # the polygon (0,2)-(2,2) spliced into edge (2,4) -> depot
    [[1, 0, 4], [1, 2, 4], [1, 2, 2], [1, 0, 2]]
    >>> round(m.cost, 4), round(merge1(ext, inner, table).cost, 4)
    (12.3592, 13.6471)
    """
    t0 = time.perf_counter()
    a, b = _check_parts(table, (t_ext, t_int), ("t_ext", "t_int"))
    D = table.D
    seq, cost = _insertion(D, a, b)
    evaluations = _insertions(len(a), len(b))
    if both_roles:
        seq2, cost2 = _insertion(D, b, a)
        evaluations += _insertions(len(b), len(a))
        if cost2 < cost:
            seq = seq2
    return _build(table, seq, (t_ext, t_int), t0, evaluations=evaluations)


# -- TSP over the union ----------------------------------------------------------------


def _union(tours, names, table, options: PlanOptions) -> Tour:
    t0 = time.perf_counter()
    rows = _check_parts(table, tours, names)
    nodes = np.concatenate([[0], *rows]).astype(np.int64)
    res = solve_tsp(table.D[np.ix_(nodes, nodes)], **options.tsp_kwargs())
    seq = nodes[np.asarray(res.order, dtype=np.int64)[1:]]
    return _build(table, seq, tours, t0, solve=res)


def tsp_union(
    t1: Tour,
    t2: Tour,
    table: PointTable,
    *,
    options: PlanOptions = DEFAULT_OPTIONS,
) -> Tour:
    """Thesis §5.3.5: one TSP over the depot and every covering point of both tours.

    The parts' orders are ignored; `dicpp.tsp.solve_tsp` orders the union on the
    sub-matrix of ``table.D`` (nodes: depot, ``t1``'s points, ``t2``'s points).

    Parameters
    ----------
    t1, t2 : Tour
    table : PointTable
    options : PlanOptions
        Its TSP engine, time limit and seed are passed to `dicpp.tsp.solve_tsp`
        (the perception cost comes from the tours).

    Returns
    -------
    Tour
        ``tsp_solver``, ``tsp_gap`` and ``tsp_optimal`` come from this solve;
        ``seconds["tsp"]`` adds its time to the parts', ``seconds["merge"]`` is the
        rest of this call (sub-matrix, polyline).

    Raises
    ------
    MergeInputError
        A covering point is missing from ``table`` or is in both tours, or P differs.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 5), bool), [0, 2], cell_m=2.0)
    >>> table = PointTable.build(env, [[1, 0, 4], [1, 2, 4], [1, 0, 2], [1, 2, 2]])
    >>> u = tsp_union(tour_from_sequence(table, [1, 2]), tour_from_sequence(table, [3, 4]), table)
    >>> u.tsp_optimal, round(u.cost, 4)
    (True, 11.2361)
    """
    return _union((t1, t2), ("t1", "t2"), table, PlanOptions.check(options))


# -- more than two zones ---------------------------------------------------------------


def _depot_distance(table: PointTable, tour: Tour) -> float:
    rows = _rows(table, tour, f"tours (zone {tour.zone!r})")
    return float(table.D[0, rows].min()) if len(rows) else float("inf")


def merge_zones(
    tours: Sequence[Tour],
    table: PointTable,
    method: Method | str,
    *,
    options: PlanOptions = DEFAULT_OPTIONS,
    **kw,
) -> Tour:
    """Merge any number of zone tours two by two (thesis §4.3).

    Order: the tours are sorted by the distance (``table.D``) from the depot to their
    nearest covering point, nearest first; empty tours go last and ties keep the
    input order. The running result is merged with the next tour, ``merge(running,
    next)``, until one tour is left. A single tour is returned unchanged.

    For ``"tsp_union"`` the pairwise TSPs would only be thrown away, since the last
    one is over the union of every point anyway: one TSP is solved over all the tours'
    points (the same final point set), and the zone name follows the order above.

    For ``"merge1_opt"`` / ``"merge2_opt"`` the base merge runs as above and its final
    tour is re-optimised once (`dicpp.planning.reopt.reoptimise`); the running tours in
    between are the base merge's, so the points are merged exactly as by the base method.

    Parameters
    ----------
    tours : sequence of Tour
    table : PointTable
        Holds the depot and every tour's points.
    method : Method or {"merge1", "merge2", "tsp_union", "merge1_opt", "merge2_opt"}
    options : PlanOptions
        ``tsp_union``: the TSP engine, time limit and seed (as in `tsp_union`);
        unused by the other two.
    **kw
        ``merge2`` and ``merge2_opt``: ``both_roles``.

    Returns
    -------
    Tour

    Raises
    ------
    MergeInputError
        No tours, an unknown method or keyword, or the inputs of the merge itself.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.planning.tour import PointTable, tour_from_sequence
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 1, 7), bool), [0, 2], cell_m=2.0)
    >>> table = PointTable.build(env, [[1, 0, 6], [1, 0, 2], [1, 0, 4]])
    >>> parts = [tour_from_sequence(table, [r], zone=z) for r, z in [(1, "c"), (2, "a"), (3, "b")]]
    >>> merge_zones(parts, table, "merge1").zone
    'a+b+c'
    """
    method = merge_method(method, "method", MergeInputError)
    extra = sorted(set(kw) - ({"both_roles"} if method.base is Method.merge2 else set()))
    if extra:
        raise MergeInputError(f"{method}: unexpected keyword(s) {extra}")
    options = PlanOptions.check(options)
    tours = list(tours)
    if not tours:
        raise MergeInputError("tours: nothing to merge (empty list)")
    dist = [_depot_distance(table, t) for t in tours]
    order = sorted(range(len(tours)), key=lambda n: dist[n])  # stable: ties keep input order
    ordered = [tours[n] for n in order]
    if len(ordered) == 1:
        return ordered[0]  # nothing merged, so nothing to re-optimise either
    if method.reoptimised:
        return reoptimise(merge_zones(ordered, table, method.base, options=options, **kw), table)
    if method is Method.tsp_union:
        return _union(ordered, [f"tours[{n}]" for n in order], table, options)
    merge = merge1 if method is Method.merge1 else merge2
    out = ordered[0]
    for t in ordered[1:]:
        out = merge(out, t, table, **kw)
    return out


def merged_work(merged: Tour, parts: Sequence) -> dict[str, int]:
    """What the merge of ``parts`` (zone plans) itself did: its evaluations and, for the
    TSP over the union, that solve's ``tsp_*`` work (the merged tour's less the parts')."""
    out = {"merge_evaluations": int(merged.work.get("merge_evaluations", 0))}
    for k, v in merged.work.items():
        if k.startswith("tsp_"):
            out[k] = int(v) - sum(int(p.work.get(k, 0)) for p in parts)
    return out
