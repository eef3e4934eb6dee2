"""The scalable regime: zones of bounded size planned as independent environments.

`plan_scalable` (`dicpp.planning.scalable.plan`) is the pipeline; `divide_bounded`
(`dicpp.planning.scalable.divide`) the zones; `plan_zone`
(`dicpp.planning.scalable.zone`) one zone on its own voxels; the clean-up of cells no
zone saw is `dicpp.planning.scalable.cleanup`.
"""

from dicpp.planning.scalable.divide import ZONE_CELLS, divide_bounded
from dicpp.planning.scalable.plan import ScalableResult, ZonePlanSummary, plan_scalable
from dicpp.planning.scalable.zone import MARGIN, ZoneResult, ZoneTask, plan_zone, zone_task

__all__ = [
    "MARGIN",
    "ZONE_CELLS",
    "ScalableResult",
    "ZonePlanSummary",
    "ZoneResult",
    "ZoneTask",
    "divide_bounded",
    "plan_scalable",
    "plan_zone",
    "zone_task",
]
