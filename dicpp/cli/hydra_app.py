"""The Hydra app behind ``run.py`` and ``dicpp plan|campaign``: one job per configuration.

`run` composes the configuration of a ``conf/`` folder (the repository's, or the copy
shipped in the package) with the user's overrides and runs `task` on it, once or as a
sweep. Errors (README, "Troubleshooting"): whatever is refused -- an unknown option or
key, a value out of range, a bad map -- is one ``error:`` line on stderr and exit
status 2, and leaves nothing behind: `Preflight` (a Hydra callback) checks the
configuration of every job before Hydra creates a folder, and a job refused later (its
map) has what Hydra made for it taken back (`dicpp.cli._folders.FolderState`). A job
that fails while running exits 1. In a sweep the other jobs go on; the failures are
gathered in ``<sweep>/.dicpp-failed/`` and reported at the end, one line each, with
exit status 1. ``DICPP_DEBUG=1`` (or Hydra's ``HYDRA_FULL_ERROR=1``) shows full
tracebacks instead. Results (the job's table, its paths, a sweep's summary lines) are
printed on stdout; log lines go where Hydra's job logging sends them
(conf/hydra/job_logging/dicpp.yaml: stderr and ``<job>/run.log``), at the level
``DICPP_LOG_LEVEL`` names (`dicpp.cli._logs`: ``dicpp -q`` / ``-v`` set it).

`task` and `Preflight` live in this importable module (not in a ``__main__`` script) so
that the launchers' workers (joblib, submitit) unpickle the same task, and so that
``run.py`` and the installed ``dicpp`` command run a job the same way. Hydra is imported
inside the functions that use it, and `Preflight` implements Hydra's callback hooks
without subclassing its class: the module imports without the front end, like the
rest of the package.
"""

from __future__ import annotations

import copy
import itertools
import json
import logging
import os
import shutil
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dicpp._atomic import write_text_atomic
from dicpp.campaign.config import NAME_PARTS, EnvConfig, JobConfig, job_name_from
from dicpp.campaign.job import JobOutcome, run_job
from dicpp.cli._folders import FolderState
from dicpp.cli._lines import (
    EXIT_FAILED,
    EXIT_REFUSED,
    Refused,
    bracket_lists,
    config_error_line,
    debugging,
    hydra_error_line,
    one_line,
    quote_group_numbers,
)
from dicpp.cli._logs import apply_level
from dicpp.errors import DicppError, FileFormatError, InputError, refuse
from dicpp.world.family import family_names

if TYPE_CHECKING:  # for the annotations only: the module imports without OmegaConf
    from omegaconf import DictConfig

__all__ = ["FAILED_DIR", "Preflight", "register_configs", "run", "sweep_jobs", "task"]

logger = logging.getLogger("dicpp.run")

#: Hidden folder of a sweep where failed jobs leave their one line for the summary.
FAILED_DIR = ".dicpp-failed"


def _basename(path) -> str:
    return os.path.basename(os.path.normpath(str(path)))


def _job_name(*, _root_: DictConfig) -> str:
    """``${dicpp_job:}``: the job name of the configuration it is resolved in.

    OmegaConf hands a resolver that asks for ``_root_`` the whole configuration; only
    the options that name a job are read (`dicpp.campaign.config.NAME_PARTS`), so a
    value missing elsewhere (a custom map's ``env.path``) is left to the job's check,
    and an option added to the schema names jobs without any edit to conf/.
    """
    from omegaconf import OmegaConf

    return job_name_from({path: OmegaConf.select(_root_, path, throw_on_missing=True)
                          for path, _, _ in NAME_PARTS})  # fmt: skip


def register_configs() -> None:
    """Register the schema (`dicpp.campaign.config.JobConfig`) and the resolvers conf/ uses.

    Safe to call more than once.
    """
    from hydra.core.config_store import ConfigStore
    from omegaconf import MISSING, OmegaConf

    # env.name and env.path have no default in the schema: the env group sets both
    # (a custom map's path is mandatory, a "???" in a group file would not override one).
    schema = JobConfig(env=EnvConfig(name=MISSING, path=MISSING))
    store = ConfigStore.instance()
    store.store(name="dicpp_schema", node=schema)
    # the evidence family's members as choices of the env group (env=F07), beside the
    # files conf/env/A.yaml ...: generated maps, so their names come from the generator
    for name in family_names():
        store.store(group="env", name=name, node={"name": name, "path": None})
    if not OmegaConf.has_resolver("dicpp_job"):
        OmegaConf.register_new_resolver("dicpp_job", _job_name)
    if not OmegaConf.has_resolver("dicpp_basename"):
        OmegaConf.register_new_resolver("dicpp_basename", _basename)


try:
    # The launchers' workers unpickle `task` from this module and resolve the job's
    # name (conf/hydra: ${dicpp_job:...}) before calling it: the resolvers must exist
    # as soon as the module does. Without Hydra there is nothing to register.
    register_configs()
except ImportError:
    pass


def _job_of(config: DictConfig, check: bool = True) -> JobConfig:
    """The (checked) `JobConfig` of a composed config (with or without its ``hydra`` node)."""
    from omegaconf import OmegaConf, open_dict, read_write
    from omegaconf.errors import OmegaConfBaseException

    cfg = copy.deepcopy(config)
    if "hydra" in cfg:
        with read_write(cfg), open_dict(cfg):
            del cfg["hydra"]
    try:
        job: JobConfig = OmegaConf.to_object(cfg)
        return job.check() if check else job
    except OmegaConfBaseException as e:  # e.g. env=custom without env.path
        raise Refused(config_error_line(e)) from e
    except DicppError as e:
        raise Refused(f"error: {e}") from e


# -- the callback that checks every job before anything is created ---------------------


def sweep_jobs(config: DictConfig) -> list[list[str]]:
    """The overrides of every job of a multirun, in the order Hydra's basic sweeper runs them.

    The basic sweeper's rule (Hydra 1.3, ``hydra.sweeper.params``): the campaign's
    ``params`` first, then the command line's overrides; a key given again keeps its
    place and takes the later values (``campaign=beyond_agp_exact fov=60`` narrows the
    sweep); the jobs are the cartesian product in that order. Spelled with Hydra's
    public override parser, as the sweeper itself parses them, so that `Preflight`
    checks exactly the jobs the launcher will run (tests/campaign/test_conf_compose.py
    compares it with the sweeper's own expansion).
    """
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException
    from omegaconf import OmegaConf

    params = config.hydra.sweeper.get("params") or {}
    args = [f"{k}={v}" for k, v in params.items()]
    args += list(OmegaConf.to_container(config.hydra.overrides.task))
    loader = GlobalHydra.instance().config_loader()
    axes: dict[str, list[str]] = {}  # a key given again keeps its first place
    for ov in OverridesParser.create(config_loader=loader).parse_overrides(args):
        key = ov.get_key_element()
        if not ov.is_sweep_override():
            axes[key] = [f"{key}={ov.get_value_element_as_str()}"]
        elif ov.is_discrete_sweep():
            axes[key] = [f"{key}={v}" for v in ov.sweep_string_iterator()]
        else:  # what the basic sweeper says of range(...) over floats, interval(...)
            raise HydraException(f"BasicSweeper does not support sweep type : "
                                 f"{ov.value_type.name}")  # fmt: skip
    return [list(job) for job in itertools.product(*axes.values())]


class Preflight:
    """Hydra callback: refuse a bad configuration before Hydra creates any folder.

    It has every hook of ``hydra.experimental.callback.Callback`` (Hydra calls each
    hook of each callback by name); the hooks it does not need do nothing.

    A single run is checked in `on_run_start`, every job of a sweep in
    `on_multirun_start` (composed as the launcher will compose it). The folders'
    states are kept so that a job refused later (by its map) can be taken back, and
    `on_multirun_end` reports the failed jobs of a sweep.
    """

    def __init__(self) -> None:
        self.states: dict[str, FolderState] = {}
        self.sweep_state: FolderState | None = None

    def on_run_start(self, config, **kwargs: Any) -> None:
        _job_of(config)
        self.states[_abs(config.hydra.run.dir)] = FolderState.of(config.hydra.run.dir)
        _RUN_STATE[_abs(config.hydra.run.dir)] = self.states[_abs(config.hydra.run.dir)]

    def on_multirun_start(self, config, **kwargs: Any) -> None:
        from hydra.core.global_hydra import GlobalHydra
        from hydra.errors import HydraException
        from omegaconf.errors import OmegaConfBaseException

        loader = GlobalHydra.instance().config_loader()
        refused = []
        jobs = sweep_jobs(config)
        common = set.intersection(*(set(j) for j in jobs)) if len(jobs) > 1 else set()
        for overrides in jobs:
            try:
                job_cfg = loader.load_sweep_config(config, overrides)
                _job_of(job_cfg)
            except (Refused, HydraException, OmegaConfBaseException) as e:
                line = e.line if isinstance(e, Refused) else hydra_error_line(e)
                label = " ".join(o for o in overrides if o not in common) or " ".join(overrides)
                text = line.removeprefix("error: ")
                refused.append(text if text.startswith(f"{label}: ") else f"{label}: {text}")
                continue
            d = Path(job_cfg.hydra.sweep.dir) / str(job_cfg.hydra.sweep.subdir)
            self.states[_abs(d)] = FolderState.of(d)
        if refused:
            head = f"error: {len(refused)} of {len(jobs)} jobs refused, nothing was run"
            raise Refused("\n".join([head + ":", *(f"  {r}" for r in refused)]))
        sweep = Path(config.hydra.sweep.dir)
        self.sweep_state = FolderState.of(sweep)
        shutil.rmtree(sweep / FAILED_DIR, ignore_errors=True)  # a killed sweep's leftovers
        self.n_jobs = len(jobs)

    def on_multirun_end(self, config, **kwargs: Any) -> None:
        sweep = Path(config.hydra.sweep.dir)
        failed = _read_failures(sweep / FAILED_DIR)
        shutil.rmtree(sweep / FAILED_DIR, ignore_errors=True)
        for rec in failed:
            state = self.states.get(_abs(rec["dir"]))
            if rec["refused"] and state is not None:
                state.restore()
        if failed and len(failed) == self.n_jobs and self.sweep_state is not None:
            self._restore_sweep(sweep)
        if failed:
            head = f"error: {len(failed)} of {self.n_jobs} jobs failed"
            lines = [head + ":", *(f"  {r['line']}" for r in failed)]
            raise Refused("\n".join(lines), EXIT_FAILED)

    def on_run_end(self, config, **kwargs: Any) -> None:
        """Nothing to do: a single run reports itself (`task`)."""

    def on_job_start(self, config, **kwargs: Any) -> None:
        """Nothing to do: the job was checked before its folder existed."""

    def on_job_end(self, config, job_return, **kwargs: Any) -> None:
        """Nothing to do: failures are recorded by `task` itself."""

    def _restore_sweep(self, sweep: Path) -> None:
        """No job ran: the sweep folder goes back to what it was (multirun.yaml)."""
        st = self.sweep_state
        if not st.existed:
            (sweep / "multirun.yaml").unlink(missing_ok=True)
            for d in [sweep, *st.created]:
                try:
                    d.rmdir()
                except OSError:
                    break


#: Single runs: the state of the run folder, for `main` to put back on a refusal.
_RUN_STATE: dict[str, FolderState] = {}


def _abs(path) -> str:
    return os.path.abspath(str(path))


def _read_failures(folder: Path) -> list[dict]:
    out = []
    for f in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        try:
            out.append(json.loads(f.read_text(encoding="utf-8")))
        except (OSError, ValueError):
            out.append({"line": f"{f.stem}: failed (record unreadable)", "refused": False,
                        "dir": ""})  # fmt: skip
    return out


# -- the task ---------------------------------------------------------------------------


def _failure(e: BaseException, name: str, out_dir: str) -> tuple[str, bool]:
    """(one line, refused?) for an exception of job ``name``; a crash points at run.log."""
    if isinstance(e, Refused):
        return f"{name}: {e.line.removeprefix('error: ')}", True
    if isinstance(e, InputError | FileFormatError):
        return f"{name}: {e}", True
    if isinstance(e, DicppError):
        return f"{name}: {type(e).__name__}: {e}", False
    where = os.path.join(out_dir, "run.log")
    return f"{name}: crashed: {type(e).__name__}: {one_line(e)} (traceback in {where})", False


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


def _log_to_files(line: str, e: BaseException) -> None:
    """``line`` and the traceback of ``e`` to the log files only (the job's run.log)."""
    rec = logger.makeRecord(
        logger.name, logging.ERROR, __file__, 0, line, (), (type(e), e, e.__traceback__)
    )
    for h in logging.getLogger().handlers:
        if isinstance(h, logging.FileHandler):
            h.handle(rec)


def _record_failure(hc, line: str, refused: bool) -> None:
    name = hc.job.name
    folder = Path(hc.sweep.dir) / FAILED_DIR
    record = {"line": line, "refused": refused, "dir": hc.runtime.output_dir}
    write_text_atomic(folder / f"{name}.json", json.dumps(record) + "\n")


def task(cfg) -> None:
    """Run the one job ``cfg`` describes into Hydra's output folder and report it.

    Single run: a refusal raises `Refused` (status 2) after taking back what Hydra
    made, a failure `Refused` with status 1. In a sweep the failure is recorded for
    `Preflight.on_multirun_end` and the job returns, so the others go on.
    """
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    hc = HydraConfig.get()
    multirun = hc.mode == RunMode.MULTIRUN
    out_dir = hc.runtime.output_dir
    try:
        apply_level()  # dicpp -q / -v, through hydra.job.env_set (dicpp.cli._logs)
        out = run_job(_job_of(cfg, check=False), out_dir)  # run_job checks it, once
    except Exception as e:
        line, refused = _failure(e, hc.job.name, out_dir)
        if not refused:
            _log_to_files(line, e)  # the traceback goes to run.log, not to the console
        if debugging():
            raise
        if multirun:
            print(f"error: {line}", file=sys.stderr, flush=True)
            _record_failure(hc, line, refused)
            return
        state = _RUN_STATE.get(_abs(out_dir))
        if refused and state is not None:
            state.restore()
        text = line.split(": ", 1)[1] if refused else line  # one job: no need to name it
        raise Refused(f"error: {text}", EXIT_REFUSED if refused else EXIT_FAILED) from e
    _report(out, multirun)


def run(overrides: list[str], conf_dir: str | os.PathLike, prog: str = "run.py") -> int:
    """Run `task` through Hydra on ``conf_dir`` with ``overrides``; returns the exit status.

    ``overrides`` are the command line's arguments (``-m`` for a sweep, Hydra's own
    flags, ``key=value``), typed as users type them (`quote_group_numbers`,
    `bracket_lists`); errors come out as one line (module docstring).
    """
    import hydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    register_configs()
    debug = debugging()
    # Hydra prints multi-line errors unless HYDRA_FULL_ERROR is set; set, it raises them
    # here, where they become one line (or, when debugging, the traceback).
    os.environ["DICPP_DEBUG"] = "1" if debug else "0"
    os.environ["HYDRA_FULL_ERROR"] = "1"
    app = hydra.main(version_base="1.3", config_path=os.fspath(Path(conf_dir).absolute()),
                     config_name="config")(task)
    # A `hydra.main` app reads its arguments from sys.argv (its supported way in).
    # They are rewritten on the way, and that cannot go: Hydra 1.3 refuses a number as
    # a config group's choice ("Config group override must be a string or a list. Got
    # int"), so the thesis's `fov=85 merge=2` would fail unquoted, and renaming the
    # options (fov=fov85) would change the users' command line; and `export=plan,kml`
    # is refused as ambiguous in one run and read as a sweep in a multirun, while it
    # means one list (`quote_group_numbers`, `bracket_lists`).
    saved = sys.argv
    sys.argv = [prog, *bracket_lists(quote_group_numbers(list(overrides)))]
    try:
        app()
    except Refused as e:
        if debug:
            raise
        return refuse(e.line, e.status)
    except (HydraException, OmegaConfBaseException) as e:
        if debug:
            raise
        return refuse(hydra_error_line(e))
    finally:
        sys.argv = saved
    return 0
