"""The scalable regime: zones of bounded size planned as independent environments.

See `dicpp.planning.scalable.plan` (the pipeline), `dicpp.planning.scalable.divide`
(the zones) and `dicpp.planning.scalable.zone` (one zone on its own voxels).
"""

from dicpp.planning.scalable.divide import ZONE_CELLS, divide
from dicpp.planning.scalable.zone import MARGIN, ZoneResult, ZoneTask, plan_zone, zone_task

__all__ = ["MARGIN", "ZONE_CELLS", "ZoneResult", "ZoneTask", "divide", "plan_zone", "zone_task"]
