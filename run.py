"""dicpp campaign runner (Hydra entry point).

    python run.py env=B fov=85 merge=2                 one job: prints its table and paths
    python run.py -m env=A,B fov=60,85 merge=1,2       a sweep, two jobs at a time (joblib)
    python run.py -m campaign=thesis                   the thesis campaign (24 jobs)
    python run.py -m campaign=smoke                    two one-pair jobs, seconds
    python run.py env=custom env.path=DIR merge=whole_map heights.two=3
    python run.py env=B fov=85 merge=2 export=plan,kml     and its best tour as mission files

Configuration: conf/ (groups env, fov, merge, heights, tsp, campaign, paths; schema
dicpp.campaign.config.JobConfig; conf/hydra/default.yaml names the job and its
folders). Results: results/runs/<campaign>/<job>/, or under ``paths.results_dir=DIR``
(README, "Running campaigns"). Results are printed on stdout. The library logs
through loggers under ``dicpp``; Hydra's job logging (conf/hydra/job_logging/dicpp.yaml)
sends their INFO records to stderr and to ``<job>/run.log`` (``DICPP_LOG_LEVEL=WARNING``
for warnings only; Hydra's ``hydra/job_logging=disabled`` for none).

The app itself is `dicpp.cli.hydra_app` (the installed ``dicpp plan`` and ``dicpp
campaign`` run the same one on the packaged copy of conf/): whatever it refuses is one
``error:`` line, exit status 2 and nothing left behind; a failed job exits 1 (README,
"Troubleshooting"). ``DICPP_DEBUG=1`` shows full tracebacks.
"""

import sys
from pathlib import Path

from dicpp.cli.hydra_app import run

if __name__ == "__main__":
    sys.exit(run(sys.argv[1:], Path(__file__).resolve().parent / "conf", prog=sys.argv[0]))
