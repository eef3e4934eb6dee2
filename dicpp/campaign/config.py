"""The schema of one campaign job, as plain dataclasses (no configuration framework).

`dicpp.cli.hydra_app` registers these classes as Hydra structured configs, so every
field's name and type is checked when the configuration is composed; `JobConfig.check`
adds the checks a type cannot express (a custom map needs a path, a level pair must
exist).

Every option is defined once, here: its field's default (the planners' options take
theirs from `dicpp.planning.options.PlanOptions`) and its metadata (`option`) say
whether and how it names the job (`NamePart`), whether it enters the hash, whether it
is left out of the hash at its default (the back-compatibility of stored results), and
which `PlanOptions` field it feeds. `job_name`, `config_hash`, `JobConfig.plan_options`
and the ``dicpp_job`` resolver of conf/ all read that metadata.

The library itself only ever sees a `JobConfig`. The vocabularies are the shared
ones: ``merge.method`` is a `dicpp.planning.options.Method`, ``tsp.method`` a
`dicpp.tsp.TspMethod` (`StrEnum`s, which Hydra accepts as enum fields and which
equal their plain strings).

One job is one (environment, field of view, method) configuration over its height
pairs, or over the one pair that ``heights.single`` / ``heights.two`` select.

(The module passes 500 lines: it is the one place every option is defined, each with
its default, its checks and its naming metadata; split, an option would again live in
several files.)

Examples
--------
>>> cfg = JobConfig(env=EnvConfig(name="B"), fov=FovConfig(alpha_deg=85.0),
...                 merge=MergeConfig(method=Method.merge2))
>>> cfg.job_name
'B-fov85-merge2'
>>> JobConfig(seed=1, tsp=TspConfig(TspMethod.highs, 30.0)).job_name
'B-fov60-merge2-tsp_highs-tl30-seed1'
>>> len(config_hash(cfg)), config_hash(cfg) == config_hash(JobConfig(**vars(cfg)))
(16, True)
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from dicpp._validators import blank_as_none, check_alpha, check_finite, check_int, check_name
from dicpp.errors import ConfigError, InputError
from dicpp.io.missions import check_formats
from dicpp.planning.flight import FlightOptions
from dicpp.planning.options import SCALABLE_METHODS, AgpMethod, Method, PlanOptions, Regime
from dicpp.tsp import TspMethod
from dicpp.world.family import NAMED_MAPS
from dicpp.world.georef import GeoOrigin, override_origin

__all__ = [
    "AgpConfig",
    "BUILTIN_ENVS",
    "DIVISIONS",
    "CampaignConfig",
    "EnvConfig",
    "FlightConfig",
    "FovConfig",
    "GeoConfig",
    "HeightsConfig",
    "JobConfig",
    "MergeConfig",
    "NAME_DEFAULTS",
    "NAME_PARTS",
    "NamePart",
    "PathsConfig",
    "Regime",
    "ScalableConfig",
    "TspConfig",
    "TspMethod",
    "UNHASHED",
    "config_dict",
    "config_hash",
    "job_name",
    "job_name_from",
    "computing_suffix",
    "option",
]


def _plain(v: Any) -> str:
    return v.value if isinstance(v, Enum) else str(v)


def _num(x) -> str:
    # shortest text that reads back as the same float, so two values never share a name
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


@dataclass(frozen=True)
class NamePart:
    """How an option names the job (`job_name`): its text, its place, its keyword.

    ``text`` spells the value (``-K2``); ``order`` places the part among the others;
    ``arg`` is the keyword `job_name` takes it by. A part is written when the value
    differs from the field's default, or ``always``, and only if ``when`` (given the
    values of every named option by dotted path) holds.
    """

    order: int
    arg: str
    text: Callable[[Any], str]
    always: bool = False
    when: Callable[[Mapping[str, Any]], bool] | None = None


def option(default: Any = dataclasses.MISSING, *, factory: Callable[[], Any] | None = None,
           plan: str | None = None, name: NamePart | None = None, hash: bool = True,
           hash_omit_default: bool = False) -> Any:  # fmt: skip
    """A schema field and its metadata (the one definition of an option).

    Parameters
    ----------
    default, factory
        The default value, or a function making it (a section, a list). Without
        either, a ``plan`` field takes `PlanOptions`' default.
    plan
        The `PlanOptions` field the option feeds (`JobConfig.plan_options`).
    name
        How it names the job (`NamePart`); None: it does not.
    hash
        False: it changes how or where a job runs, not what it computes, and stays
        out of `config_hash` (`UNHASHED`).
    hash_omit_default
        True: left out of the hashed data while it equals its default. The options
        added after results were first stored carry it, so that those results' hashes
        did not move when the option appeared.

    Examples
    --------
    >>> @dataclass
    ... class Demo:
    ...     K: int = option(plan="K", name=NamePart(5, "K", lambda v: f"-K{v}"))
    >>> Demo().K, dataclasses.fields(Demo)[0].metadata["plan"]
    (1, 'K')
    """
    meta = {"plan": plan, "name": name, "hash": hash, "hash_omit_default": hash_omit_default}
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    if default is dataclasses.MISSING and plan is not None:
        default = _PLAN_DEFAULTS[plan]
    return field(default=default, metadata=meta)


#: `PlanOptions`' defaults (written there, once), which the schema's ``plan`` fields take.
_PLAN_DEFAULTS = {f.name: f.default for f in dataclasses.fields(PlanOptions)}
#: Likewise `FlightOptions`' defaults, which `FlightConfig` takes.
_FLIGHT_DEFAULTS = {f.name: f.default for f in dataclasses.fields(FlightOptions)}


def _has_type1_zone(values: Mapping[str, Any]) -> bool:
    # whole_map and lawnmower plan no SingleHeight zone: heights.single names nothing
    return Method(_plain(values["merge.method"])).merges


#: The maps a job names without ``env.path``: A, B, C and the evidence family F00..F29
#: (`dicpp.world.family.NAMED_MAPS`, the one list).
BUILTIN_ENVS = NAMED_MAPS

#: The values of ``env.division``: the map's own division, or one searched for.
DIVISIONS = ("manual", "auto")


@dataclass
class GeoConfig:
    """Overrides of the map's geodetic origin (`dicpp.world.georef`); None keeps the map's.

    A map without ``geo:`` in its map.yaml gets an origin when ``lat`` and ``lon`` are
    both given. Only the mission exports read it.
    """

    lat: float | None = None
    lon: float | None = None
    alt_amsl: float | None = None
    yaw_deg: float | None = None


@dataclass
class EnvConfig:
    """Which environment: a built-in map ("A", "B", "C") or a map folder (``path``).

    ``name`` labels the results; for a custom map it defaults to the folder's name.
    ``geo`` overrides the map's geodetic origin (``env.geo.lat=... env.geo.lon=...``).
    ``division``: ``manual`` (the map's own division) or ``auto`` (the division is
    searched for, `dicpp.planning.division.search_division`; a map whose map.yaml says
    ``zones: auto`` is searched either way).
    """

    name: str = option("B", name=NamePart(0, "env", str, always=True))
    path: str | None = None
    geo: GeoConfig = option(factory=GeoConfig, hash_omit_default=True)
    division: str = option("manual", hash_omit_default=True,
                           name=NamePart(12, "division", lambda v: f"-{v}"))  # fmt: skip


@dataclass
class FlightConfig:
    """The flight-time estimate's speeds (m/s) and hold per photo (s): `FlightOptions`.

    The defaults are `FlightOptions`' (written there, once).
    """

    speed_m_s: float = _FLIGHT_DEFAULTS["speed_m_s"]
    climb_m_s: float = _FLIGHT_DEFAULTS["climb_m_s"]
    descent_m_s: float = _FLIGHT_DEFAULTS["descent_m_s"]
    hold_s: float = _FLIGHT_DEFAULTS["hold_s"]


@dataclass
class FovConfig:
    """Half apex angle of the camera cone, degrees (thesis: 60 or 85)."""

    alpha_deg: float = option(60.0, name=NamePart(1, "alpha_deg", lambda v: f"-fov{float(v):g}",
                                                  always=True))  # fmt: skip


@dataclass
class MergeConfig:
    """How the job plans the map (`dicpp.planning.options.Method`)."""

    method: Method = option(Method.merge2, name=NamePart(2, "method", lambda v: f"-{_plain(v)}",
                                                         always=True))  # fmt: skip


@dataclass
class HeightsConfig:
    """Which height pairs to plan.

    ``single``: the SingleHeight level of the type-1 zone (None: every flight level);
    ``two``: the h of the TwoHeights pair (h, K) of the type-2 zone (None: every
    level; h == K is "h1"). ``K`` is TwoHeights' fixed level (thesis: 1).
    The whole-map baseline uses ``two`` only. ``prune`` skips the pairs whose certified
    lower bound shows they cannot beat the best pair found so far (the best is the
    exhaustive search's; a skipped pair's row has status ``pruned``).
    """

    single: int | None = option(None, name=NamePart(3, "single", lambda v: f"-s{int(v)}",
                                                    when=_has_type1_zone))  # fmt: skip
    two: int | None = option(None, name=NamePart(4, "two", lambda v: f"-t{int(v)}"))
    K: int = option(plan="K", name=NamePart(5, "K", lambda v: f"-K{int(v)}"))
    prune: bool = option(False, hash_omit_default=True,
                         name=NamePart(11, "prune", lambda v: "-pruned"))  # fmt: skip


@dataclass
class AgpConfig:
    """How the Art Gallery step chooses covering points (`dicpp.planning.options.AgpMethod`).

    ``node_limit`` bounds the ``exact`` set cover's branch and bound (a count, so the
    result repeats); the other methods ignore it.
    """

    method: AgpMethod = option(plan="agp", name=NamePart(9, "agp", lambda v: f"-agp_{_plain(v)}"))
    node_limit: int = option(plan="agp_node_limit", name=NamePart(
        10, "agp_node_limit", lambda v: f"-nl{int(v)}",
        when=lambda values: _plain(values["agp.method"]) == AgpMethod.exact))


@dataclass
class TspConfig:
    """TSP engine, and an optional wall-clock safety net per solve, seconds.

    ``time_limit`` None (the default) reads no clock: every solve stops on its
    iteration, node and round counts (`dicpp.tsp.TspSettings`), so a job's results are
    a function of its configuration alone. A limit that fires is flagged in the row's
    TSP status.
    """

    method: TspMethod = option(plan="tsp_method",
                               name=NamePart(7, "tsp_method", lambda v: f"-tsp_{_plain(v)}"))
    time_limit: float | None = option(plan="tsp_time_limit",
                                      name=NamePart(8, "time_limit", lambda v: f"-tl{_num(v)}"))


@dataclass
class ScalableConfig:
    """The scalable regime's settings (`dicpp.planning.scalable`).

    ``zone_cells``: the largest bounding box of a zone, cells (None: the planner's
    default, `dicpp.planning.scalable.ZONE_CELLS`); ``n_jobs``: zones planned at once
    (joblib's count: -1 every core); ``scheduler``: the address of a ``dask.distributed``
    scheduler (``tcp://host:8786``, e.g. one dask-jobqueue started on SLURM) to plan the
    zones on, through joblib's Dask backend (the ``cluster`` extra). The last two change
    where and how fast, not what is planned.
    """

    zone_cells: int | None = option(None, name=NamePart(14, "zone_cells",
                                                        lambda v: f"-zc{int(v)}"))  # fmt: skip
    n_jobs: int = option(-1, hash=False)
    scheduler: str | None = option(None, hash=False)


@dataclass
class CampaignConfig:
    """Name of the campaign: results go to ``<paths.runs_dir>/<name>/<job>``."""

    name: str = "default"


@dataclass
class PathsConfig:
    """Where a run writes (conf/paths/); a relative path starts at the working directory.

    ``results_dir`` holds all of it; ``runs_dir`` the ``<campaign>/<job>`` folders
    (Hydra's run and sweep folders); ``cache_dir`` the stage cache (conf/ takes
    ``$DICPP_CACHE`` when set). Planning reads none of them and they do not enter the
    config hash: conf/ interpolates them into Hydra's folders and `JobConfig.cache_dir`.
    """

    results_dir: str = "results"
    runs_dir: str = "results/runs"
    cache_dir: str = "results/cache"


@dataclass
class JobConfig:
    """Everything one job depends on.

    ``seed`` drives every random choice; ``force`` recomputes a job whose results are
    up to date (it does not enter the config hash); ``perception`` is the cost P per
    covering point (thesis eq. 3.1); ``cache_dir`` overrides the stage cache folder
    (None, empty or blank: ``$DICPP_CACHE``, else ``results/cache``; conf/ sets
    ``paths.cache_dir``);
    ``paths`` are the run's folders (`PathsConfig`); ``flight`` the flight-time
    estimate's speeds (`FlightConfig`); ``export`` the mission formats the best tour
    of the job is written in (`dicpp.io.missions.FORMATS`; not hashed: a finished job
    asked for other formats writes its stored tour in them, planning nothing).
    ``repeats`` (>= 1) plans the grid that many times cold, each time in fresh planning
    contexts without reading the stage cache, checks that every repeat gives the same
    rows, and reports the median seconds of each stage (`dicpp.campaign.job.run_job`);
    above 1 it names the job (``-rep3``) and enters the hash.
    """

    env: EnvConfig = field(default_factory=EnvConfig)
    fov: FovConfig = field(default_factory=FovConfig)
    merge: MergeConfig = field(default_factory=MergeConfig)
    heights: HeightsConfig = field(default_factory=HeightsConfig)
    tsp: TspConfig = field(default_factory=TspConfig)
    # beyond the thesis (hashed only away from their defaults, like every option
    # added after results were stored)
    agp: AgpConfig = option(factory=AgpConfig, hash_omit_default=True)
    campaign: CampaignConfig = field(default_factory=CampaignConfig)
    seed: int = option(plan="seed", name=NamePart(15, "seed", lambda v: f"-seed{int(v)}"))
    force: bool = option(False, hash=False)
    perception: float = option(plan="perception",
                               name=NamePart(6, "perception", lambda v: f"-P{_num(v)}"))
    cache_dir: str | None = option(None, hash=False)
    paths: PathsConfig = option(factory=PathsConfig, hash=False)
    flight: FlightConfig = option(factory=FlightConfig, hash_omit_default=True)
    export: list[str] = option(factory=list, hash=False)  # which files, not what is planned
    # the scale issue's second regime (`dicpp.planning.regime`): ``auto`` picks faithful
    # on every map the faithful pipeline plans in its budget, so those results stay
    regime: Regime = option(Regime.auto, hash_omit_default=True,
                            name=NamePart(13, "regime", lambda v: f"-{_plain(v)}"))
    scalable: ScalableConfig = option(factory=ScalableConfig, hash_omit_default=True)
    # issue 25: plan the grid this many times cold and report the median stage seconds
    # (`dicpp.campaign.job`); it changes no result, so at 1 it is in neither the hash nor
    # the name, and a row's key leaves it out (`SELECTING`)
    repeats: int = option(1, hash_omit_default=True,
                          name=NamePart(16, "repeats", lambda v: f"-rep{int(v)}"))  # fmt: skip

    @property
    def job_name(self) -> str:
        """The job's folder name (`job_name`), with a suffix for each non-default setting."""
        return job_name_from({path: _get(self, path) for path, _, _ in NAME_PARTS})

    def plan_options(self) -> PlanOptions:
        """The planners' options of this job: every field whose metadata names a `PlanOptions` one.

        >>> JobConfig(seed=3).plan_options() == PlanOptions(seed=3)
        True
        """
        return PlanOptions(**{f.metadata["plan"]: _get(self, path)
                              for path, f in _leaves(JobConfig) if f.metadata.get("plan")})

    def flight_options(self) -> FlightOptions:
        """The flight-time estimate's options (`dicpp.planning.flight.FlightOptions`)."""
        try:
            return FlightOptions(**vars(self.flight))
        except InputError as e:
            raise ConfigError(str(e)) from None

    def _check_missions(self) -> None:
        """Export formats, flight options and geo overrides are usable (names the field)."""
        self.export = list(check_formats(self.export, "export", ConfigError))
        self.flight_options()
        given = {k: v for k, v in vars(self.env.geo).items() if v is not None}
        try:
            override_origin(GeoOrigin(0.0, 0.0), **given)
        except InputError as e:
            raise ConfigError(str(e)) from None

    def check(self) -> JobConfig:
        """Checks beyond the types; returns self.

        An empty or blank ``cache_dir`` counts as unset and becomes None (the rule of
        `dicpp.campaign.cache.cache_dir`, `dicpp._validators.blank_as_none`): it is what
        conf/ passes on when ``$DICPP_CACHE`` is set to an empty string.

        Raises
        ------
        ConfigError
            Naming the field at fault.
        """
        self._check_map()
        self.cache_dir = blank_as_none(self.cache_dir)
        self._check_numbers()
        self._check_missions()
        return self

    def _check_map(self) -> None:
        """The map exists: built in, or a folder; the names that become folder names are sane."""
        e = self.env
        check_name(e.name, "env.name", ConfigError, path_safe=True)
        check_name(self.campaign.name, "campaign.name", ConfigError, path_safe=True)
        if e.path is None and e.name not in BUILTIN_ENVS:
            raise ConfigError(
                f"env.name: {e.name!r} is not a built-in map (A, B, C or the family "
                f"F00..{BUILTIN_ENVS[-1]}); use env=custom env.path=DIR for a map folder"
            )
        if e.path is not None and not os.path.exists(e.path):
            raise ConfigError(f"env.path: {e.path!r} does not exist")
        if e.division not in DIVISIONS:
            raise ConfigError(f"env.division: must be one of {', '.join(DIVISIONS)}, "
                              f"got {e.division!r}")  # fmt: skip
        merging = {m.value for m in Method if m.merges}
        if e.division == "auto" and str(self.merge.method) not in merging:
            raise ConfigError(f"env.division: auto divides the map for a merge of zone tours, "
                              f"not for merge.method {self.merge.method}")  # fmt: skip
        if e.division == "auto" and (self.heights.single, self.heights.two) != (None, None):
            raise ConfigError("env.division: auto plans every height combination of the "
                              "division it finds; leave heights.single and heights.two unset")

    def _check_numbers(self) -> None:
        """Angle, levels, time limit, seed and P in range (written so nan and inf fail)."""
        check_alpha(self.fov.alpha_deg, "fov.alpha_deg", ConfigError)
        for name in ("single", "two", "K"):
            v = getattr(self.heights, name)
            if v is not None and v < 1:
                raise ConfigError(f"heights.{name}: flight levels start at 1, got {v}")
        if self.tsp.time_limit is not None:
            check_finite(self.tsp.time_limit, "tsp.time_limit", ConfigError, above=0)
        check_int(self.seed, 0, "seed", ConfigError)
        check_int(self.repeats, 1, "repeats", ConfigError)
        check_finite(self.perception, "perception", ConfigError, at_least=0)
        check_int(self.agp.node_limit, 1, "agp.node_limit", ConfigError)
        if self.scalable.zone_cells is not None:
            check_int(self.scalable.zone_cells, 16, "scalable.zone_cells", ConfigError)
        check_int(self.scalable.n_jobs, -64, "scalable.n_jobs", ConfigError)
        if self.scalable.n_jobs == 0:
            raise ConfigError("scalable.n_jobs: 0 plans nothing; -1 uses every core")
        if str(self.regime) == Regime.scalable and self.merge.method not in SCALABLE_METHODS:
            names = ", ".join(str(m) for m in SCALABLE_METHODS)
            raise ConfigError(f"regime: scalable merges zone cycles with {names}, "
                              f"not merge.method {self.merge.method}")


def _default(f: dataclasses.Field) -> Any:
    return f.default_factory() if f.default is dataclasses.MISSING else f.default


def _leaves(cls: type, prefix: str = "") -> Iterator[tuple[str, dataclasses.Field]]:
    """(dotted path, field) of every option of schema class ``cls`` (sections walked)."""
    for f in dataclasses.fields(cls):
        default = _default(f)
        if dataclasses.is_dataclass(default):
            yield from _leaves(type(default), f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", f


def _get(obj: Any, path: str) -> Any:
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


#: (dotted path, `NamePart`, default) of every option that names a job, in name order.
NAME_PARTS: tuple[tuple[str, NamePart, Any], ...] = tuple(sorted(
    ((path, f.metadata["name"], _default(f)) for path, f in _leaves(JobConfig)
     if f.metadata.get("name") is not None), key=lambda t: t[1].order))  # fmt: skip

#: The values `job_name` leaves out of the name (the schema's defaults), by keyword.
NAME_DEFAULTS = {part.arg: (None if d is None else _plain(d) if isinstance(d, Enum) else d)
                 for _, part, d in NAME_PARTS if not part.always}  # fmt: skip


def job_name_from(values: Mapping[str, Any]) -> str:
    """The job name of the named options' ``values``, by dotted path (`NAME_PARTS`).

    The one spelling of a name: `job_name`, `JobConfig.job_name` and the ``dicpp_job``
    resolver of conf/ (`dicpp.cli.hydra_app`, which reads the values of a composed
    configuration) all come here.

    >>> job_name_from({path: d for path, _, d in NAME_PARTS} | {"env.name": "A"})
    'A-fov60-merge2'
    """
    text = []
    for path, part, default in NAME_PARTS:
        v = values[path]
        if part.always or (v != default and (part.when is None or part.when(values))):
            text.append(part.text(v))
    return "".join(text)


#: The named options that only select which height pairs run, seed the run or repeat it
#: for its timings: they name a job's folder but not what one of its rows computes
#: (`computing_suffix`).
SELECTING = ("heights.single", "heights.two", "seed", "repeats")


def computing_suffix(cfg: JobConfig) -> str:
    """The job name's suffix of the options that change what a row computes.

    Every `NAME_PARTS` option but the map, angle and method the name starts with and
    the `SELECTING` ones (a job that selects pairs keys its rows as the full grid does):
    K, P, the TSP, the cover, pruning, the division.

    >>> computing_suffix(JobConfig(heights=HeightsConfig(single=3, K=2), seed=4))
    'K2'
    >>> computing_suffix(JobConfig())
    ''
    """
    values = {path: _get(cfg, path) for path, _, _ in NAME_PARTS}
    values |= {path: d for path, _, d in NAME_PARTS if path in SELECTING}
    head = {path: (values[path] if part.always else d) for path, part, d in NAME_PARTS}
    return job_name_from(values)[len(job_name_from(head)):].lstrip("-")


def job_name(env: str, alpha_deg: float, method, single=None, two=None, **options) -> str:
    """Folder name of a job: ``{env}-fov{alpha:g}-{method}`` and a suffix per non-default.

    Suffixes, in this order: ``-s{single}`` (not for ``whole_map`` or ``lawnmower``,
    which have no type-1 zone), ``-t{two}``,
    ``-K{K}``, ``-P{perception}``, ``-tsp_{tsp_method}``, ``-tl{time_limit}``,
    ``-agp_{agp}``, ``-nl{agp_node_limit}`` (``exact`` only), ``-pruned``,
    ``-{division}`` (``-auto``), ``-seed{seed}``, ``-rep{repeats}``; a value equal to its default in
    `NAME_DEFAULTS` adds nothing. So two jobs of one map name, campaign and field of
    view that compute different things do not share a folder. The keywords are the
    `NamePart` ``arg`` of each option (`NAME_PARTS`); `JobConfig.job_name` is the same
    name of a whole configuration.

    Examples
    --------
    >>> job_name("A", 60.0, "whole_map", None, 3)
    'A-fov60-whole_map-t3'
    >>> job_name("B", 85.0, "merge2", seed=1, K=2, perception=0.5, time_limit=5)
    'B-fov85-merge2-K2-P0.5-tl5-seed1'
    >>> job_name("C", 60.0, "tsp_union", agp="exact", agp_node_limit=500, prune=True)
    'C-fov60-tsp_union-agp_exact-nl500-pruned'
    >>> job_name("A", 85.0, "merge2", division="auto")
    'A-fov85-merge2-auto'
    """
    given = {"env": env, "alpha_deg": alpha_deg, "method": method, "single": single,
             "two": two, **options}  # fmt: skip
    unknown = set(given) - {part.arg for _, part, _ in NAME_PARTS}
    if unknown:
        raise TypeError(f"job_name: unknown option(s) {', '.join(sorted(unknown))}")
    return job_name_from({path: given.get(part.arg, d) for path, part, d in NAME_PARTS})


def _jsonable(v: Any) -> Any:
    if isinstance(v, Enum):
        return v.value
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    return v


def config_dict(cfg: JobConfig) -> dict:
    """The configuration as plain JSON-able data (enums by value)."""
    return _jsonable(dataclasses.asdict(cfg))


#: The fields that change how or where a job runs, not what it computes (not hashed).
UNHASHED = tuple(f.name for f in dataclasses.fields(JobConfig) if not f.metadata.get("hash", True))


def _hashed(obj: Any) -> dict:
    """The hashed data of schema value ``obj``: `config_dict` less what `option` leaves out."""
    out = {}
    for f in dataclasses.fields(obj):
        meta, v = f.metadata, getattr(obj, f.name)
        if not meta.get("hash", True):
            continue
        if meta.get("hash_omit_default") and _hashed_data(v) == _hashed_data(_default(f)):
            continue
        out[f.name] = _hashed(v) if dataclasses.is_dataclass(v) else _jsonable(v)
    return out


def _hashed_data(v: Any) -> Any:
    # a section compares by what it hashes: an unhashed field (``scalable.n_jobs``) set
    # away from its default does not bring the section into the hash
    return _hashed(v) if dataclasses.is_dataclass(v) else _jsonable(v)


def config_hash(cfg: JobConfig) -> str:
    """16 hex digits of SHA-256 over the configuration, without the `UNHASHED` fields.

    ``force``, ``cache_dir`` and ``paths`` change how or where a job runs, not what it
    computes, ``export`` only which files its stored tours become. The options marked
    ``hash_omit_default`` (`option`) are left out while they equal their defaults: the
    hashes of results stored before those options existed stay as they were
    (tests/campaign/test_config_compat.py holds them).
    """
    text = json.dumps(_hashed(cfg), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
