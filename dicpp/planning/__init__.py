"""Planning: Art Gallery covering points, zone tours, merges and the thesis grid.

The thesis's chapter 4 in code, on top of `dicpp.geometry` (who sees what, Theta*
distances) and `dicpp.tsp` (the order of the covering points). Every planner takes
one `PlanOptions` (K, perception cost, TSP engine and time limit, seed) and an
optional shared `PlanningContext`; progress is logged on the modules' loggers
(``dicpp.planning.*``, INFO).

Examples
--------
>>> from dicpp.world import load_builtin
>>> env = load_builtin("B")
>>> plan = single_height(env, "south", 5, 85.0, options=PlanOptions(seed=0))
>>> plan.feasible, len(plan.tour.points) > 0
(True, True)
"""

from dicpp.planning.artgallery import (
    ArtGalleryResult,
    SetCoverResult,
    art_gallery,
    greedy_set_cover,
)
from dicpp.planning.configuration import (
    BaselineRow,
    ConfigurationResult,
    ZoneTours,
    plan_configuration,
    plan_zone_tours,
    whole_map_row,
)
from dicpp.planning.context import CoveringSet, PlanningContext, planning_context
from dicpp.planning.grid import ThesisGrid, pair_label, single_label
from dicpp.planning.merge import merge1, merge2, merge_zones, tsp_union
from dicpp.planning.options import (
    ALL_MERGES,
    DEFAULT_OPTIONS,
    MERGES,
    ZONE_STAGES,
    AgpMethod,
    Method,
    PlanOptions,
    Stage,
)
from dicpp.planning.tour import PointTable, Tour, tour_from_sequence, validate
from dicpp.planning.zones import ZonePlan, single_height, two_heights, whole_map

__all__ = [
    "ArtGalleryResult",
    "SetCoverResult",
    "art_gallery",
    "greedy_set_cover",
    "BaselineRow",
    "ConfigurationResult",
    "ZoneTours",
    "plan_configuration",
    "plan_zone_tours",
    "whole_map_row",
    "CoveringSet",
    "PlanningContext",
    "planning_context",
    "ThesisGrid",
    "pair_label",
    "single_label",
    "merge1",
    "merge2",
    "merge_zones",
    "tsp_union",
    "ALL_MERGES",
    "AgpMethod",
    "DEFAULT_OPTIONS",
    "MERGES",
    "ZONE_STAGES",
    "Method",
    "PlanOptions",
    "Stage",
    "PointTable",
    "Tour",
    "tour_from_sequence",
    "validate",
    "ZonePlan",
    "single_height",
    "two_heights",
    "whole_map",
]
