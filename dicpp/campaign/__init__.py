"""Campaign: the job configuration, the stage cache, the job runner and the result store.

The top library layer: it turns one validated configuration into planned, validated
and stored tours. Hydra stays outside (the app ``dicpp.cli.hydra_app``, which ``run.py``
runs, composes the configuration, configures the logging and calls `run_job`);
everything here is importable without it.
"""

from dicpp.campaign.cache import StageCache
from dicpp.campaign.config import JobConfig
from dicpp.campaign.job import JobOutcome, run_job
from dicpp.campaign.rows import grid_table
from dicpp.campaign.store import is_done, load_waypoints
from dicpp.campaign.store import load as load_results  # dicpp.world.load loads a map

__all__ = [
    "JobConfig",
    "JobOutcome",
    "StageCache",
    "grid_table",
    "is_done",
    "load_results",
    "load_waypoints",
    "run_job",
]
