"""The vocabulary of planning: methods, stages, and the options every planner takes.

`PlanOptions` is the one value that travels from a job's configuration through the
planners to the stage cache's keys, instead of five loose keyword arguments.
`Method` names the ways a job plans a map (the thesis's three merges of zone tours
and the undivided baseline, and beyond the thesis the re-optimised merges, the survey
grid and the survey grid completed to full coverage); `Stage` names the pipeline's timed stages, in
order (the ``sec_<stage>`` columns of the result rows). Both are `StrEnum`s, so a
member equals its plain string and is stored as one.

Examples
--------
>>> opts = PlanOptions(seed=3, tsp_method="highs")
>>> opts.tsp_method is TspMethod.highs, opts.replace(K=2).K
(True, 2)
>>> Method("merge2") == "merge2", [str(s) for s in Stage][:2]
(True, ['sensing', 'art_gallery'])
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from enum import Enum, StrEnum

from dicpp._validators import check_choice, check_finite, check_int
from dicpp.errors import InputError, PlanInputError
from dicpp.tsp import TspMethod


class Method(StrEnum):
    """How a job plans a map: merge the zone tours one of three ways, or not divide."""

    merge1 = "merge1"  # thesis Algorithm 5
    merge2 = "merge2"  # thesis Algorithm 6
    tsp_union = "tsp_union"  # one TSP over both zones' covering points (thesis 5.3.5)
    whole_map = "whole_map"  # TwoHeights on the undivided map, the baseline row
    # beyond the thesis (options beside the faithful methods, never replacements)
    merge1_opt = "merge1_opt"  # Merge 1, then a local search on the merged tour
    merge2_opt = "merge2_opt"  # Merge 2, then a local search on the merged tour
    lawnmower = "lawnmower"  # the survey grid of ground-station tools, judged by the same sensing
    # the survey grid at the map's own levels, completed by Art Gallery + TSP over the cells
    # it misses (Galceran et al.'s hybrid, `dicpp.planning.hybrid`): full coverage
    survey_hybrid = "survey_hybrid"

    @property
    def merges(self) -> bool:
        """True for the methods that join zone tours (the thesis's three and their ``_opt``)."""
        return self not in (Method.whole_map, Method.lawnmower, Method.survey_hybrid)

    @property
    def reoptimised(self) -> bool:
        """True for a merge whose merged tour is improved by a local search afterwards."""
        return self in (Method.merge1_opt, Method.merge2_opt)

    @property
    def base(self) -> Method:
        """The thesis method a method starts from (``merge2_opt`` -> ``merge2``; else itself)."""
        return {Method.merge1_opt: Method.merge1, Method.merge2_opt: Method.merge2}.get(self, self)


#: The thesis's methods that join zone tours, in its order (the tables of chapter 5).
MERGES = (Method.merge1, Method.merge2, Method.tsp_union)

#: Every method that joins zone tours: `MERGES` and their re-optimised variants.
ALL_MERGES = tuple(m for m in Method if m.merges)


class AgpMethod(StrEnum):
    """How the Art Gallery step chooses a zone's covering points (its set cover)."""

    greedy = "greedy"  # the thesis's greedy set cover (the default)
    reduced = "reduced"  # greedy, then redundant points removed and swaps that save a point
    exact = "exact"  # the set cover as an integer programme (fewest points, within a limit)


def merge_method(value, field: str = "merge", error: type[InputError] = PlanInputError) -> Method:
    """``value`` as one of `ALL_MERGES`, else ``error`` naming ``field`` and the choices.

    >>> merge_method("merge2") is Method.merge2, merge_method("merge2_opt").base
    (True, <Method.merge2: 'merge2'>)
    """
    return Method(check_choice(value, ALL_MERGES, field, error))


class Regime(StrEnum):
    """Which pipeline plans a job (`dicpp.planning.regime`).

    ``faithful`` is the thesis's pipeline (one Theta* table over every covering point
    of the map), bit for bit; ``scalable`` plans bounded zones as independent
    environments and merges their cycles with distances computed on demand
    (`dicpp.planning.scalable`: it computes documented, different things);
    ``auto`` picks ``faithful`` when its forecast fits the budget of
    `dicpp.planning.regime.choose_regime`, else ``scalable``.
    """

    faithful = "faithful"
    scalable = "scalable"
    auto = "auto"


#: The methods the scalable regime plans: it merges zone cycles with Merge 2 (and its
#: local search); the other merges need one table over every point of the map.
SCALABLE_METHODS = (Method.merge2, Method.merge2_opt)


class Stage(StrEnum):
    """The timed stages of planning, in pipeline order."""

    sensing = "sensing"
    art_gallery = "art_gallery"
    theta_star = "theta_star"
    tsp = "tsp"
    merge = "merge"


#: The deterministic work counts of each stage, beside its seconds: the same on every
#: machine, under load, for any worker count, and for a stage read from the cache (it
#: restores the counts of its computation). Keys of the ``work`` dicts are
#: ``<stage>_<what>`` (`WORK_KEYS`); the result rows' columns add ``work_``.
WORK = {
    Stage.sensing: ("rays",),
    Stage.art_gallery: ("gain_updates", "nodes"),
    Stage.theta_star: ("expansions", "los_tests"),
    Stage.tsp: ("moves", "lp_iterations", "mip_nodes"),
    Stage.merge: ("evaluations",),
}

#: Every work key, in stage order: ``sensing_rays`` .. ``merge_evaluations``.
WORK_KEYS = tuple(f"{s.value}_{w}" for s, whats in WORK.items() for w in whats)

#: The work keys taken once, not summed, when tours are joined: the zone plans of one
#: configuration share one Theta* table, so each carries the whole table's counts.
SHARED_WORK = tuple(f"{Stage.theta_star.value}_{w}" for w in WORK[Stage.theta_star])


def add_work(*parts: dict) -> dict[str, int]:
    """Key-wise sum of work dicts, `SHARED_WORK` keys taken once (their largest value).

    >>> add_work({"tsp_moves": 2, "theta_star_expansions": 9},
    ...          {"tsp_moves": 3, "theta_star_expansions": 9})
    {'tsp_moves': 5, 'theta_star_expansions': 9}
    """
    out: dict[str, int] = {}
    for part in parts:
        for k, v in part.items():
            v = int(v)
            out[k] = max(out.get(k, 0), v) if k in SHARED_WORK else out.get(k, 0) + v
    return out


def stage_work(work: dict) -> dict[str, dict[str, int]]:
    """A flat work dict regrouped by stage, as ``done.json``'s ``stage_work`` holds it.

    >>> stage_work({"sensing_rays": 4})["sensing"], stage_work({})["merge"]
    ({'rays': 4}, {'evaluations': 0})
    """
    return {s.value: {w: int(work.get(f"{s.value}_{w}", 0)) for w in whats}
            for s, whats in WORK.items()}  # fmt: skip


#: The exact set cover's branch-and-bound node limit when none is given: the one
#: place it is written (`PlanOptions`, the job schema, the Art Gallery functions and
#: the planning context all take it from here).
AGP_NODE_LIMIT = 10_000

#: The stages a zone tour goes through after sensing (what the zone-stage cache holds).
ZONE_STAGES = (Stage.art_gallery, Stage.theta_star, Stage.tsp)


@dataclass(frozen=True)
class PlanOptions:
    """The options every planner takes beside the map, the zone, the level and alpha.

    Parameters
    ----------
    K : int
        TwoHeights' fixed level (thesis: 1, the lowest flight level).
    perception : float
        Perception cost P per covering point (thesis eq. 3.1), >= 0.
    tsp_method : TspMethod or str
        The engine of every TSP solve (`dicpp.tsp.solve_tsp`'s ``method``).
    tsp_time_limit : float, optional
        Seconds per TSP solve (None: the engine's default).
    seed : int
        Drives every random choice (Art Gallery tie-breaks, the TSP), >= 0.
    agp : AgpMethod or str
        How the Art Gallery step chooses the covering points (thesis: ``greedy``).
    agp_node_limit : int
        Branch-and-bound nodes of the ``exact`` set cover before it returns its best
        cover and bound (a count, not a clock, so the result repeats), >= 1.
    """

    K: int = 1
    perception: float = 0.0
    tsp_method: TspMethod = TspMethod.local
    tsp_time_limit: float | None = None
    seed: int = 0
    agp: AgpMethod = AgpMethod.greedy
    agp_node_limit: int = AGP_NODE_LIMIT

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # frozen: normalise the fields once, here
        set_(self, "K", check_int(self.K, 1, "K", PlanInputError))
        set_(self, "seed", check_int(self.seed, 0, "seed", PlanInputError))
        set_(self, "perception", check_finite(self.perception, "perception", PlanInputError,
                                              at_least=0))  # fmt: skip
        method = check_choice(self.tsp_method, tuple(TspMethod), "tsp_method", PlanInputError)
        set_(self, "tsp_method", TspMethod(str(method)))
        if self.tsp_time_limit is not None:
            limit = check_finite(self.tsp_time_limit, "tsp_time_limit", PlanInputError, above=0)
            set_(self, "tsp_time_limit", limit)
        agp = check_choice(self.agp, tuple(AgpMethod), "agp", PlanInputError)
        set_(self, "agp", AgpMethod(str(agp)))
        set_(self, "agp_node_limit", check_int(self.agp_node_limit, 1, "agp_node_limit",
                                               PlanInputError))  # fmt: skip

    def replace(self, **changes) -> PlanOptions:
        """A copy with ``changes`` applied (and checked)."""
        return dataclasses.replace(self, **changes)

    def key(self, without: tuple[str, ...] = ()) -> tuple:
        """A hashable, plain-typed spelling of the options (cache keys, dict keys).

        One entry per field, in declaration order (an enum by its plain string), so a
        field added later is part of every key without anyone having to remember it.
        ``without`` leaves the named fields out (an option the keyed value does not
        depend on).

        >>> PlanOptions(seed=3, tsp_method="highs").key()
        (1, 0.0, 'highs', None, 3, 'greedy', 10000)
        >>> PlanOptions(K=2).key(without=("K",))
        (0.0, 'local', None, 0, 'greedy', 10000)
        """
        names = {f.name for f in dataclasses.fields(self)}
        if not set(without) <= names:
            raise PlanInputError(f"key: no option(s) {', '.join(sorted(set(without) - names))}")
        values = (getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in without)
        return tuple(v.value if isinstance(v, Enum) else v for v in values)

    def tsp_kwargs(self, seed: int | None = None) -> dict:
        """Keyword arguments of `dicpp.tsp.solve_tsp` (``seed`` overrides the options')."""
        return {
            "method": str(self.tsp_method),
            "time_limit": self.tsp_time_limit,
            "seed": self.seed if seed is None else int(seed),
        }

    @classmethod
    def check(cls, options, what: str = "options") -> PlanOptions:
        """``options`` itself when it is a `PlanOptions` (None: the defaults), else an error.

        >>> PlanOptions.check(None) == PlanOptions()
        True
        """
        if options is None:
            return DEFAULT_OPTIONS
        if not isinstance(options, PlanOptions):
            raise PlanInputError(f"{what}: expected a PlanOptions, got {type(options).__name__}")
        return options


#: The default settings (K = 1, P = 0, the ``local`` TSP regime, no time limit, seed 0):
#: every planner's default ``options`` (one frozen value, so it is safe to share).
DEFAULT_OPTIONS = PlanOptions()

__all__ = [
    "AGP_NODE_LIMIT",
    "SHARED_WORK",
    "WORK",
    "WORK_KEYS",
    "add_work",
    "stage_work",
    "ALL_MERGES",
    "AgpMethod",
    "DEFAULT_OPTIONS",
    "MERGES",
    "Method",
    "PlanOptions",
    "Regime",
    "SCALABLE_METHODS",
    "Stage",
    "TspMethod",
    "ZONE_STAGES",
    "merge_method",
]
