"""Files dicpp writes for other tools: tour waypoints (CSV, JSON), result tables
(Parquet) and per-job MCAP logs for Foxglove.

- `dicpp.io.waypoints` -- one tour's waypoints as CSV or JSON, readable without dicpp;
- `dicpp.io.results` -- the result rows and waypoint tables of a campaign (Parquet),
  with `RowStatus` and `JobStatus` (``dicpp.io._tables`` checks rows against a schema);
- `dicpp.io.mcap_log` -- the per-job MCAP log: writer, readers and the Foxglove JSON
  schemas, which ship as data files in ``dicpp/io/mcap_log/schemas/``.

Every writer is atomic (a temp file in the target folder, then ``os.replace``), so
an interrupted run never leaves a half-written file in place of a good one.

Examples
--------
>>> from dicpp.io import ROW_COLUMNS, RowStatus
>>> [str(s) for s in RowStatus], ROW_COLUMNS[:3]
(['ok', 'infeasible', 'error', 'pruned'], ('row_key', 'campaign', 'job'))
"""

from dicpp.errors import McapLogError, ResultsFileError, WaypointFileError
from dicpp.io.mcap_log import (
    McapLog,
    McapTour,
    read_config,
    read_grids,
    read_logs,
    read_timings,
    read_tours,
)
from dicpp.io.results import (
    ROW_COLUMNS,
    ROW_SCHEMA,
    WAYPOINT_COLUMNS,
    WAYPOINT_SCHEMA,
    WORK_COLUMNS,
    JobStatus,
    RowStatus,
    read_rows,
    read_waypoints,
    rows_frame,
    tour_from_waypoints,
    tour_waypoints_frame,
    write_rows,
    write_waypoints,
)
from dicpp.io.waypoints import (
    COLUMNS,
    FRAME,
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
    # result tables (Parquet)
    "ROW_SCHEMA",
    "ROW_COLUMNS",
    "WAYPOINT_SCHEMA",
    "WAYPOINT_COLUMNS",
    "WORK_COLUMNS",
    "JobStatus",
    "ResultsFileError",
    "RowStatus",
    "rows_frame",
    "write_rows",
    "read_rows",
    "tour_waypoints_frame",
    "write_waypoints",
    "read_waypoints",
    "tour_from_waypoints",
    # MCAP logs
    "McapLog",
    "McapLogError",
    "McapTour",
    "read_tours",
    "read_grids",
    "read_logs",
    "read_timings",
    "read_config",
]
