"""Files dicpp writes for other tools: tour waypoints (CSV, JSON).

Every writer is atomic (a temp file in the target folder, then ``os.replace``), so
an interrupted run never leaves a half-written file in place of a good one.
"""

from dicpp.io.waypoints import (
    COLUMNS,
    FRAME,
    WaypointFileError,
    read_waypoints_csv,
    read_waypoints_json,
    waypoint_rows,
    write_waypoints_csv,
    write_waypoints_json,
)

__all__ = [
    "COLUMNS",
    "FRAME",
    "WaypointFileError",
    "waypoint_rows",
    "write_waypoints_csv",
    "write_waypoints_json",
    "read_waypoints_csv",
    "read_waypoints_json",
]
