"""Planning: Art Gallery covering points, zone tours, merges and the thesis grid.

The thesis's chapter 4 in code, on top of `dicpp.geometry` (who sees what, Theta*
distances) and `dicpp.tsp` (the order of the covering points).

Examples
--------
>>> from dicpp.world import load_builtin
>>> env = load_builtin("B")
>>> plan = single_height(env, "south", 5, 85.0, seed=0)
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
    plan_configuration,
    whole_map_row,
)
from dicpp.planning.merge import merge1, merge2, merge_zones, tsp_union
from dicpp.planning.tour import PointTable, Tour, tour_from_sequence, validate
from dicpp.planning.zones import (
    CoveringSet,
    PlanningContext,
    ZonePlan,
    single_height,
    two_heights,
    whole_map,
)

__all__ = [
    "ArtGalleryResult",
    "SetCoverResult",
    "art_gallery",
    "greedy_set_cover",
    "BaselineRow",
    "ConfigurationResult",
    "plan_configuration",
    "whole_map_row",
    "merge1",
    "merge2",
    "merge_zones",
    "tsp_union",
    "PointTable",
    "Tour",
    "tour_from_sequence",
    "validate",
    "CoveringSet",
    "PlanningContext",
    "ZonePlan",
    "single_height",
    "two_heights",
    "whole_map",
]
