"""dicpp campaign runner (Hydra entry point).

    python run.py env=B fov=85 merge=2                 one job: prints its table and paths
    python run.py -m env=A,B fov=60,85 merge=1,2       a sweep, two jobs at a time (joblib)
    python run.py -m campaign=thesis                   the thesis campaign (24 jobs)
    python run.py -m campaign=smoke                    two one-pair jobs, seconds
    python run.py env=custom env.path=DIR merge=whole_map heights.two=3

Configuration: conf/ (groups env, fov, merge, heights, tsp, campaign, paths; schema
dicpp.campaign.config.JobConfig; conf/hydra/default.yaml names the job and its
folders). Results: results/runs/<campaign>/<job>/, or under ``paths.results_dir=DIR``
(README, "Running campaigns"). The library logs through loggers under ``dicpp``;
Hydra's job logging (conf/hydra/default.yaml) sends their INFO records to the
console and to ``<job>/run.log``.
"""

from __future__ import annotations

import os
import re
import sys

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from dicpp.campaign.config import EnvConfig, JobConfig, job_name
from dicpp.campaign.job import JobOutcome, run_job
from dicpp.errors import DicppError

#: Config groups whose option names are numbers (fov/60.yaml, merge/1.yaml).
NUMERIC_GROUPS = ("fov", "merge")
_NUMBER = re.compile(r"[0-9][0-9.]*")


def quote_group_numbers(overrides: list[str]) -> list[str]:
    """Quote numeric option names of `NUMERIC_GROUPS`: ``fov=60,85`` -> ``fov='60','85'``.

    Hydra parses an unquoted ``85`` as an int and refuses an int as a config group
    choice, so ``fov=85`` and ``merge=2`` only work quoted; this lets users type them
    plainly. Anything already quoted or using sweep functions is left alone.
    """
    out = []
    for arg in overrides:
        key, sep, value = arg.partition("=")
        if sep and key in NUMERIC_GROUPS and not set(value) & set("'\"()[]{} "):
            value = ",".join(f"'{v}'" if _NUMBER.fullmatch(v) else v for v in value.split(","))
            arg = f"{key}={value}"
        out.append(arg)
    return out


def _basename(path) -> str:
    return os.path.basename(os.path.normpath(str(path)))


def register_configs() -> None:
    """Register the schema (`dicpp.campaign.config.JobConfig`) and the resolvers conf/ uses.

    Safe to call more than once.
    """
    # env.name and env.path have no default in the schema: the env group sets both
    # (a custom map's path is mandatory, a "???" in a group file would not override one).
    schema = JobConfig(env=EnvConfig(name=MISSING, path=MISSING))
    ConfigStore.instance().store(name="dicpp_schema", node=schema)
    if not OmegaConf.has_resolver("dicpp_job"):
        OmegaConf.register_new_resolver("dicpp_job", job_name)
    if not OmegaConf.has_resolver("dicpp_basename"):
        OmegaConf.register_new_resolver("dicpp_basename", _basename)


register_configs()


def _report(out: JobOutcome, multirun: bool) -> None:
    if multirun:
        print(out.summary(), flush=True)
        return
    lines = [out.table, ""]
    st = out.stage_seconds
    if st:
        lines.append(
            "stage seconds: " + ", ".join(f"{k} {v:.2f}" for k, v in st.items())
            + (" (as recorded when computed)" if out.status == "skipped" else "")
        )
    lines.append(out.summary())
    for name, path in out.paths.items():
        lines.append(f"  {name:9s} {path}")
    print("\n".join(lines), flush=True)


def config_error_line(e: OmegaConfBaseException) -> str:
    """One ``error:`` line for a configuration OmegaConf refused, naming the key when known.

    A missing mandatory value says only "Missing mandatory value: path"; the dotted
    ``full_key`` (``env.path``) tells the user which group it belongs to.
    """
    first = (str(e).splitlines() or [type(e).__name__])[0]
    key = getattr(e, "full_key", None)
    return f"error: {key}: {first}" if key else f"error: {first}"


@hydra.main(version_base="1.3", config_path="conf", config_name="config")
def main(cfg: DictConfig) -> None:
    """Run the one job ``cfg`` describes into Hydra's output folder and report it.

    A configuration error exits with status 2, a planning error with 1; in a sweep
    both are raised instead, so Hydra marks the job failed and goes on.
    """
    hc = HydraConfig.get()
    multirun = hc.mode == RunMode.MULTIRUN
    try:
        job: JobConfig = OmegaConf.to_object(cfg)
    except OmegaConfBaseException as e:  # e.g. env=custom without env.path
        print(config_error_line(e), file=sys.stderr, flush=True)
        if multirun:
            raise
        sys.exit(2)
    try:
        job.check()
        out = run_job(job, hc.runtime.output_dir)
    except DicppError as e:
        print(f"error: {e}", file=sys.stderr, flush=True)
        if multirun:
            raise  # Hydra marks the job failed and reports it after the sweep
        sys.exit(1)
    _report(out, multirun)


if __name__ == "__main__":
    sys.argv[1:] = quote_group_numbers(sys.argv[1:])
    main()
