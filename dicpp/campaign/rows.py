"""The result rows of one job and the thesis grid they print as.

A job's planning step yields one `Cell` per (SingleHeight level, TwoHeights pair)
-- or per pair of the whole-map baseline, whose single level is -1 -- holding the
merged tour (None when a zone plan is infeasible) and the zone plans it came
from. `RowMaker` turns each cell and the outcome of its validation into one row
of the schema of `dicpp.io.results`; `grid_table` renders a job's rows as the
thesis grid (`dicpp.planning.grid.ThesisGrid`), with the pair labels of the
job's fixed level K. Every ``ok`` row carries its tour's estimated flight time
(``flight_s``, `dicpp.planning.flight`, with the job's ``flight`` speeds and hold).

Divisions into k zones
----------------------
A job whose division was searched for (``env.division=auto``, `dicpp.campaign.planned`)
may plan k = 2 .. 4 zones. Every row names its division (``division``), its number of
zones (``n_zones``) and the level h of each zone in the division's order
(``zone_levels``). ``single_level`` and ``two_level`` keep the thesis grid's meaning
for two zones: the level of the first axis of the plan (type-1 zones come first, as
`dicpp.planning.configuration.ConfigurationResult.zones` orders them) and of the
first type-2 axis after it (the last axis when no other zone is type 2);
``n_points_zone1`` / ``n_points_zone2`` count the points of those two zones. For
k > 2 these no longer tell rows apart, so the row key ends with the zone levels
(`RowMaker.key`), and `grid_table` lists the best height combinations instead of
the grid.

Examples
--------
>>> cell_label(4, 5), cell_label(-1, 1), cell_label(3, 3, K=2)
('Single h4 x h1,5', 'whole map h1', 'Single h3 x h2,3')
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pandas as pd

from dicpp.campaign.config import JobConfig, computing_suffix
from dicpp.campaign.provenance import code_version, machine
from dicpp.io.results import RowStatus
from dicpp.planning.flight import tour_flight_time
from dicpp.planning.grid import ThesisGrid, pair_label, single_label
from dicpp.planning.options import WORK_KEYS, Method, Stage, add_work
from dicpp.planning.pruning import PairOutcome, PairStatus, PrunedResult
from dicpp.planning.tour import Tour
from dicpp.planning.zones import ZonePlan
from dicpp.world.environment import Environment

__all__ = [
    "CLOCK_NOTE", "HYBRID_LABEL", "SWEEP_LABEL", "TOP_COMBINATIONS", "WHOLE_MAP", "Cell",
    "RowMaker", "axis_roles", "cell_label", "combination_table", "grid_table", "pruned_cells",
    "row_label",
]  # fmt: skip

#: The ``single_level`` of the whole-map baseline's rows (it has no type-1 zone).
WHOLE_MAP = -1

#: Height combinations `combination_table` lists (the best ones).
TOP_COMBINATIONS = 10

#: The message of a row whose tour a TSP safety-net clock (``tsp.time_limit``) decided.
CLOCK_NOTE = (
    "a TSP was stopped by its clock (tsp.time_limit): this tour may differ between runs"
)


@dataclass(frozen=True, eq=False)
class Cell:
    """One cell of a job's grid, planned but not yet validated.

    Attributes
    ----------
    single : int
        The SingleHeight level of the type-1 zone (`WHOLE_MAP` for the baseline).
    two : int
        The h of the TwoHeights pair (h, K).
    tour : Tour or None
        The merged (or whole-map) tour; None when a zone plan is infeasible.
    plans : tuple of ZonePlan
        (type-1 plan, type-2 plan), or (the whole-map plan,).
    merged : bool
        Whether the tour joins zone tours (a merge ran for it).
    coverage : float, optional
        Share of the map's free ground cells the tour sees, for a tour not planned to
        see them all (the survey sweep, `dicpp.planning.lawnmower`); None: a validated
        tour sees every one (1.0).
    pruned : PairOutcome, optional
        Set when a pruned search (``heights.prune``, `dicpp.planning.pruning`) skipped
        the cell: its bound, the best cost it could not beat, its covering points.
    zone_levels : tuple of int, optional
        The level h of every zone in the division's order, for a division searched for
        (module docstring); None: the thesis layout, from ``single`` and ``two``.
    division : str
        The name of a division searched for ("" for the map's own, or none).
    roles : (int, int)
        Where ``pruned.n_points`` holds the zones of ``single`` and ``two`` (``plans``
        is ordered so that they come first).
    counts_work : bool
        False for a planner whose stages are not all counted (the survey + Art Gallery
        hybrid): its row's ``work_*`` are <NA> rather than a partial count.
    """

    single: int
    two: int
    tour: Tour | None
    plans: tuple[ZonePlan, ...]
    merged: bool
    coverage: float | None = None
    pruned: PairOutcome | None = None
    zone_levels: tuple[int, ...] | None = None
    division: str = ""
    roles: tuple[int, int] = (0, 1)
    counts_work: bool = True


def pruned_cells(res: PrunedResult, keys, *, merged: bool) -> list[Cell]:
    """The cells of ``keys`` (tuples of levels, as ``res.pairs``) of a pruned search.

    ``merged=False`` for the whole-map baseline, whose keys are ``(h,)``.
    """
    cells = []
    for key in keys:
        o = res.pairs[tuple(key)]
        single, two = key if merged else (WHOLE_MAP, key[0])
        skipped = o if o.status is PairStatus.pruned else None
        cells.append(Cell(int(single), int(two), o.tour, o.plans, merged, pruned=skipped))
    return cells


def axis_roles(types: Sequence[int]) -> tuple[int, int]:
    """The axes whose levels are ``single_level`` and ``two_level`` (module docstring).

    >>> axis_roles((1, 2)), axis_roles((1, 1, 2, 2)), axis_roles((1, 1)), axis_roles((2, 2))
    ((0, 1), (0, 2), (0, 1), (0, 1))
    """
    later = [n for n, t in enumerate(types) if n > 0 and int(t) == 2]
    return 0, (later[0] if later else len(types) - 1)


#: The grid's row label of the survey sweep (`Method.lawnmower`), whose columns are levels.
SWEEP_LABEL = "survey grid"
#: The grid's row label of the survey completed by the Art Gallery (`Method.survey_hybrid`),
#: whose columns are the pairs (h, K): survey and Art Gallery at h, Art Gallery at K.
HYBRID_LABEL = "survey + AGP"


def row_label(single: int) -> str:
    """Label of a grid row: ``Single h3``, or ``whole map`` for the baseline."""
    return "whole map" if int(single) < 0 else single_label(single)


def cell_label(
    single: int, two: int, K: int = 1, *, sweep: bool = False, hybrid: bool = False
) -> str:
    """Where a cell is in the grid: ``Single h4 x h1,5``, ``whole map h1``.

    ``sweep``: a survey-sweep row, whose ``two`` is its one level (``survey grid h6``);
    ``hybrid``: a row of the survey completed by the Art Gallery (``survey + AGP h1,5``).

    >>> cell_label(-1, 6, sweep=True), cell_label(-1, 5, hybrid=True)
    ('survey grid h6', 'survey + AGP h1,5')
    """
    if sweep:
        return f"{SWEEP_LABEL} h{int(two)}"
    pair = pair_label(two, K)
    if hybrid:
        return f"{HYBRID_LABEL} {pair}"
    return f"whole map {pair}" if int(single) < 0 else f"{single_label(single)} x {pair}"


def _stage_dict(seconds: dict) -> dict[str, float]:
    return {s.value: float(seconds.get(s.value, 0.0)) for s in Stage}


def _summed_seconds(plans: Sequence[ZonePlan]) -> dict[str, float]:
    seconds: dict[str, float] = {}
    for p in plans:
        for s, v in p.seconds.items():
            seconds[s] = seconds.get(s, 0.0) + float(v)
    return seconds


def work_columns(work: dict) -> dict:
    """The ``work_*`` columns of a row from its work dict (`dicpp.planning.options.WORK_KEYS`).

    An empty dict (a planner that counts nothing: the scalable regime, the survey sweep)
    gives <NA> everywhere; otherwise a key absent is a stage that did no work (0).

    >>> work_columns({"tsp_moves": 7})["work_tsp_moves"], work_columns({})["work_tsp_moves"]
    (7, <NA>)
    """
    if not work:
        return {f"work_{k}": pd.NA for k in WORK_KEYS}
    return {f"work_{k}": int(work.get(k, 0)) for k in WORK_KEYS}


class RowMaker:
    """Builds the result rows of one job, cell by cell.

    Parameters
    ----------
    cfg : JobConfig
    env : Environment
        The planned map (its name and cell size enter the rows).
    cold : set of str
        The stages computed in this run (the ``cold_stages`` column).
    chash : str
        The configuration hash.

    Attributes
    ----------
    rows : list of dict
    tours : dict of str to Tour
        The tours of the ``ok`` rows, by row key.
    """

    def __init__(self, cfg: JobConfig, env: Environment, cold: set, chash: str) -> None:
        self.cfg, self.env, self.cold = cfg, env, cold
        cores, cpu = machine()
        ver = code_version()
        self.common = {
            "campaign": cfg.campaign.name,
            "job": cfg.job_name,
            "env": env.name,
            "alpha_deg": float(cfg.fov.alpha_deg),
            "method": cfg.merge.method.value,
            "seed": int(cfg.seed),
            "config_hash": chash,
            "dicpp_version": ver["dicpp_version"],
            "git_rev": ver["git_rev"],
            "machine_cores": cores,
            "machine_cpu": cpu,
        }
        self.flight = cfg.flight_options()  # the flight_s column's speeds and hold
        self.tours: dict[str, Tour] = {}
        self.rows: list[dict] = []

    def key(self, single: int, two: int, zone_levels: Sequence[int] | None = None) -> str:
        """The row key: ``env|alpha|method|single|two|seed``, then ``|<options>`` if any.

        ``<options>`` is the job name's suffix (`dicpp.campaign.config.computing_suffix`) for the
        settings that change what is computed (K, P, the TSP, the cover, pruning), e.g.
        ``agp_exact-pruned``: jobs of one map, FOV and method that compute different
        things (one campaign may hold several) never share a key, while a job that only
        selects pairs (``heights.single``/``two``) keys its rows as the full grid does.
        ``zone_levels`` (more than two zones) ends the key: ``...|auto|5,4,2``.
        """
        cfg = self.cfg
        method, alpha = cfg.merge.method.value, float(cfg.fov.alpha_deg)
        key = f"{self.env.name}|{alpha:g}|{method}|{single}|{two}|{int(cfg.seed)}"
        options = computing_suffix(cfg)
        key = f"{key}|{options}" if options else key
        if zone_levels is not None and len(zone_levels) > 2:
            key += "|" + ",".join(str(int(v)) for v in zone_levels)
        return key

    def _zones(self, cell: Cell) -> dict:
        """The ``n_zones``, ``zone_levels`` and ``division`` columns of ``cell``."""
        if cell.zone_levels is not None:
            levels = [int(v) for v in cell.zone_levels]
        elif not cell.merged:
            levels = [int(cell.two)]
        else:  # the map's own two zones: the type-1 zone has ``single``, the other ``two``
            div = self.env.division
            types = [] if div is None else [z.type for z in div]
            levels = [int(cell.single), int(cell.two)]
            if sorted(types) == [1, 2] and types[0] == 2:
                levels.reverse()
        name = cell.division or ("manual" if cell.merged else "none")
        return {"n_zones": len(levels), "zone_levels": ",".join(map(str, levels)),
                "division": name}  # fmt: skip

    def add(self, cell: Cell, error: str | None = None) -> None:
        """One row for ``cell``; ``error`` is why its tour failed validation (None: passed)."""
        key = self.key(cell.single, cell.two, cell.zone_levels)
        merged = cell.merged
        stages = [s.value for s in Stage if s.value in self.cold or (merged and s is Stage.merge)]
        n_zone = [p.tour.n_points if p.feasible else -1 for p in cell.plans]
        if cell.pruned is not None:
            n_zone = list(cell.pruned.n_points)  # what its tour would visit, zone by zone
            if cell.zone_levels is not None:  # k zones: those of single and two
                n_zone = [n_zone[r] for r in cell.roles]
        # the scalable regime's cell lists no zone plans (its zones are in scalable.json)
        n_zone = n_zone if cell.merged and len(n_zone) >= 2 else [-1, -1]
        row = {
            "row_key": key,
            **self.common,
            "single_level": int(cell.single),
            "two_level": int(cell.two),
            "n_points_zone1": int(n_zone[0]),
            "n_points_zone2": int(n_zone[1]),
            **self._zones(cell),
            "cold_stages": ",".join(stages),
        }
        if cell.pruned is not None:
            seconds = dict(cell.pruned.seconds)
            work = dict(cell.pruned.work)
            row.update(self._pruned(cell.pruned))
        elif cell.tour is None:
            seconds = _summed_seconds(cell.plans)
            work = add_work(*(p.work for p in cell.plans))
            row.update(self._infeasible(cell.plans))
        else:
            seconds = dict(cell.tour.seconds)
            work = dict(cell.tour.work)
            row.update(self._planned(cell.tour, error))
            if error is None and cell.coverage is not None:
                row["coverage"] = float(cell.coverage)  # the sweep's recounted share
            if error is None:
                self.tours[key] = cell.tour
        st = _stage_dict(seconds)
        row.update({f"sec_{s}": v for s, v in st.items()})
        row["sec_total"] = float(sum(st.values()))
        row.update(work_columns(work if cell.counts_work else {}))
        self.rows.append(row)

    @staticmethod
    def _infeasible(plans: Sequence[ZonePlan]) -> dict:
        nan = float("nan")
        reasons = [f"{p.zone} levels {p.levels}: {p.reason}" for p in plans if not p.feasible]
        return dict(
            cost=nan, cost_m=nan, length=nan, flight_s=nan, coverage=nan, feasible=False,
            n_points=-1,
            tsp_solver="", tsp_gap=nan, tsp_optimal=False, status=RowStatus.infeasible.value,
            message="; ".join(reasons) or "no tour",
        )  # fmt: skip

    @staticmethod
    def _pruned(outcome: PairOutcome) -> dict:
        """A cell its bound ruled out: feasible (its covering sets see every cell), no tour."""
        nan = float("nan")
        return dict(
            cost=nan, cost_m=nan, length=nan, flight_s=nan, coverage=nan, feasible=True,
            n_points=int(sum(outcome.n_points)), tsp_solver="", tsp_gap=nan, tsp_optimal=False,
            status=RowStatus.pruned.value, message=outcome.message(),
        )  # fmt: skip

    def _planned(self, tour: Tour, error: str | None) -> dict:
        nan = float("nan")
        out = dict(
            n_points=tour.n_points, feasible=True, tsp_solver=tour.tsp_solver,
            tsp_gap=float(tour.tsp_gap), tsp_optimal=bool(tour.tsp_optimal),
        )  # fmt: skip
        if error is not None:
            out.update(cost=nan, cost_m=nan, length=nan, flight_s=nan, coverage=nan,
                       status=RowStatus.error.value,
                       message=f"validation failed: {error}")  # fmt: skip
        else:
            out.update(
                cost=float(tour.cost), cost_m=float(tour.cost) * float(self.env.cell_m),
                length=float(tour.length),
                flight_s=tour_flight_time(self.env, tour, self.flight).seconds,
                coverage=1.0,  # validate() passed: every required ground cell is seen
                status=RowStatus.ok.value,
                message=CLOCK_NOTE if tour.tsp_clock else "",
            )  # fmt: skip
        return out


def grid_table(
    rows: pd.DataFrame, title: str = "", K: int = 1, *, sweep: bool | None = None
) -> str:
    """The thesis grid of one job's rows: SingleHeight rows x TwoHeights columns.

    Costs in cell units; "—" infeasible, "ERR" failed validation, "pruned" ruled out by
    its lower bound (``heights.prune``), ``*`` the minimum.
    The whole-map baseline is one row. ``K`` is the job's fixed level, for the
    column labels (pair (h, K): ``hK`` when h == K, else ``hmin,max``). ``sweep``:
    the rows of the survey sweep, one row whose columns are single levels (``h6``);
    None: when every row's ``method`` is ``lawnmower``.

    Examples
    --------
    >>> df = pd.DataFrame({"single_level": [1, 1, 2, 2], "two_level": [1, 2, 1, 2],
    ...                    "cost": [9.0, 7.5, float("nan"), 8.0],
    ...                    "status": ["ok", "ok", "infeasible", "ok"]})
    >>> print(grid_table(df))
                   h1    h1,2
    Single h1    9.00    7.50*
    Single h2       —    8.00
    >>> print(grid_table(df, K=2).splitlines()[0])
                 h1,2      h2
    """
    if "n_zones" in rows and len(rows) and int(rows["n_zones"].max()) > 2:
        return combination_table(rows, title)
    methods = rows["method"] if "method" in rows else pd.Series([], dtype=object)
    if sweep is None:
        sweep = len(methods) > 0 and bool((methods == Method.lawnmower).all())
    hybrid = len(methods) > 0 and bool((methods == Method.survey_hybrid).all())
    label = (lambda s: HYBRID_LABEL) if hybrid else row_label
    singles = sorted(int(v) for v in rows["single_level"].unique())
    twos = sorted(int(v) for v in rows["two_level"].unique())
    cells: dict[tuple[int, int], float] = {}
    notes: dict[tuple[int, int], str] = {}
    for s, t, cost, status in zip(
        rows["single_level"], rows["two_level"], rows["cost"], rows["status"], strict=True
    ):
        key = (int(s), int(t))
        if status == RowStatus.ok:
            cells[key] = float(cost)
        elif status == RowStatus.pruned:
            notes[key] = "pruned"
        elif status != RowStatus.infeasible:
            notes[key] = "ERR"
    grid = ThesisGrid.from_cells(
        title, singles, twos, cells,
        row_label=(lambda s: SWEEP_LABEL) if sweep else label,
        col_label=(lambda t: f"h{int(t)}") if sweep else (lambda t: pair_label(t, K)),
        notes=notes,
    )  # fmt: skip
    text = grid.text(digits=2)
    return f"{title}\n{text}" if title else text



def combination_table(rows: pd.DataFrame, title: str = "", top: int = TOP_COMBINATIONS) -> str:
    """The ``top`` best height combinations of a job over k zones, then what the others were.

    One line per ``ok`` row, cheapest first (ties: the lower levels): its rank, the level
    h of each zone in the division's order (``zone_levels``) and its cost, ``*`` the
    minimum; a last line counts the rows not listed by status.

    Examples
    --------
    >>> df = pd.DataFrame({"zone_levels": ["1,1,1", "2,1,1", "1,2,1"], "division": "d",
    ...                    "n_zones": 3, "cost": [9.0, 7.5, float("nan")],
    ...                    "status": ["ok", "ok", "pruned"]})
    >>> print(combination_table(df, top=1))
    division d (3 zones), levels h per zone
     rank  levels      cost
        1  2,1,1       7.50*
    not listed: 1 ok, 1 pruned
    """
    ok = rows[rows["status"] == RowStatus.ok].copy()
    ok["_levels"] = [tuple(int(v) for v in str(z).split(",")) for z in ok["zone_levels"]]
    ok = ok.sort_values(["cost", "_levels"], kind="stable")
    names = sorted({str(d) for d in rows["division"]})
    zones = sorted({int(n) for n in rows["n_zones"]})
    width = max([len("levels"), *(len(str(z)) for z in ok["zone_levels"])])
    lines = [f"division {', '.join(names)} ({'/'.join(map(str, zones))} zones), levels h per zone",
             f" rank  {'levels':<{width}}  {'cost':>8}"]  # fmt: skip
    for n, (levels, cost) in enumerate(zip(ok["zone_levels"], ok["cost"], strict=True)):
        if n >= top:
            break
        lines.append(f" {n + 1:>4}  {levels:<{width}}  {float(cost):>8.2f}{'*' if n == 0 else ''}")
    rest = {"ok": max(len(ok) - top, 0)}
    for status in rows["status"]:
        if status != RowStatus.ok:
            rest[str(status)] = rest.get(str(status), 0) + 1
    counts = [f"{v} {k}" for k, v in rest.items() if v]
    if counts:
        lines.append("not listed: " + ", ".join(counts))
    text = "\n".join(lines)
    return f"{title}\n{text}" if title else text
