"""The schema of one campaign job, as plain dataclasses (no configuration framework).

The Hydra app (`dicpp.cli.hydra_app`) registers these classes as Hydra structured
configs, so every field's name and type is checked when the configuration is
composed; `JobConfig.check` adds the checks a type cannot express (a custom map
needs a path, a level pair must exist).
The library itself only ever sees a `JobConfig`. The vocabularies are the shared
ones: ``merge.method`` is a `dicpp.planning.options.Method`, ``tsp.method`` a
`dicpp.tsp.TspMethod` (`StrEnum`s, which Hydra accepts as enum fields and which
equal their plain strings).

One job is one (environment, field of view, method) configuration over its height
pairs, or over the one pair that ``heights.single`` / ``heights.two`` select.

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
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from dicpp._validators import blank_as_none, check_alpha, check_finite, check_int, check_name
from dicpp.errors import ConfigError, InputError
from dicpp.io.missions import check_formats
from dicpp.planning.flight import FlightOptions
from dicpp.planning.options import AgpMethod, Method, PlanOptions
from dicpp.tsp import TspMethod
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
    "PathsConfig",
    "TspConfig",
    "TspMethod",
    "UNHASHED",
    "config_dict",
    "config_hash",
    "job_name",
]

BUILTIN_ENVS = ("A", "B", "C")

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

    name: str = "B"
    path: str | None = None
    geo: GeoConfig = field(default_factory=GeoConfig)
    division: str = "manual"


@dataclass
class FlightConfig:
    """The flight-time estimate's speeds (m/s) and hold per photo (s): `FlightOptions`."""

    speed_m_s: float = 5.0
    climb_m_s: float = 3.0
    descent_m_s: float = 1.5
    hold_s: float = 1.0


@dataclass
class FovConfig:
    """Half apex angle of the camera cone, degrees (thesis: 60 or 85)."""

    alpha_deg: float = 60.0


@dataclass
class MergeConfig:
    """How the job plans the map (`dicpp.planning.options.Method`)."""

    method: Method = Method.merge2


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

    single: int | None = None
    two: int | None = None
    K: int = 1
    prune: bool = False


@dataclass
class AgpConfig:
    """How the Art Gallery step chooses covering points (`dicpp.planning.options.AgpMethod`).

    ``node_limit`` bounds the ``exact`` set cover's branch and bound (a count, so the
    result repeats); the other methods ignore it.
    """

    method: AgpMethod = AgpMethod.greedy
    node_limit: int = 10_000


@dataclass
class TspConfig:
    """TSP engine, and an optional wall-clock safety net per solve, seconds.

    ``time_limit`` None (the default) reads no clock: every solve stops on its
    iteration, node and round counts (`dicpp.tsp.TspSettings`), so a job's results are
    a function of its configuration alone. A limit that fires is flagged in the row's
    TSP status.
    """

    method: TspMethod = TspMethod.auto
    time_limit: float | None = None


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
    of the job is written in (`dicpp.io.missions.FORMATS`: plan, wpl, kml, kmz, geojson).
    """

    env: EnvConfig = field(default_factory=EnvConfig)
    fov: FovConfig = field(default_factory=FovConfig)
    merge: MergeConfig = field(default_factory=MergeConfig)
    heights: HeightsConfig = field(default_factory=HeightsConfig)
    tsp: TspConfig = field(default_factory=TspConfig)
    agp: AgpConfig = field(default_factory=AgpConfig)
    campaign: CampaignConfig = field(default_factory=CampaignConfig)
    seed: int = 0
    force: bool = False
    perception: float = 0.0
    cache_dir: str | None = None
    paths: PathsConfig = field(default_factory=PathsConfig)
    flight: FlightConfig = field(default_factory=FlightConfig)
    export: list[str] = field(default_factory=list)

    @property
    def job_name(self) -> str:
        """The job's folder name (`job_name`), with a suffix for each non-default setting."""
        h, t = self.heights, self.tsp
        return job_name(
            self.env.name, self.fov.alpha_deg, self.merge.method, h.single, h.two,
            seed=self.seed, K=h.K, perception=self.perception, tsp_method=t.method,
            time_limit=t.time_limit, agp=self.agp.method, agp_node_limit=self.agp.node_limit,
            prune=h.prune, division=self.env.division,
        )

    def plan_options(self) -> PlanOptions:
        """The planners' options of this job (K, P, TSP method and limit, seed)."""
        return PlanOptions(
            K=self.heights.K,
            perception=self.perception,
            tsp_method=self.tsp.method,
            tsp_time_limit=self.tsp.time_limit,
            seed=self.seed,
            agp=self.agp.method,
            agp_node_limit=self.agp.node_limit,
        )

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
                f"env.name: {e.name!r} is not a built-in map {BUILTIN_ENVS}; "
                "use env=custom env.path=DIR for a map folder"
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
        check_finite(self.perception, "perception", ConfigError, at_least=0)
        check_int(self.agp.node_limit, 1, "agp.node_limit", ConfigError)


def _plain(v: Any) -> str:
    return v.value if isinstance(v, Enum) else str(v)


def _num(x) -> str:
    # shortest text that reads back as the same float, so two values never share a name
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


#: The values `job_name` leaves out of the name (the configuration defaults).
NAME_DEFAULTS = {
    "seed": 0, "K": 1, "perception": 0.0, "tsp_method": "auto", "time_limit": None,
    "agp": "greedy", "agp_node_limit": 10_000, "prune": False, "division": "manual",
}  # fmt: skip


def job_name(
    env: str,
    alpha_deg: float,
    method,
    single=None,
    two=None,
    seed=0,
    K=1,
    perception=0.0,
    tsp_method="auto",
    time_limit=None,
    agp="greedy",
    agp_node_limit=10_000,
    prune=False,
    division="manual",
) -> str:
    """Folder name of a job: ``{env}-fov{alpha:g}-{method}`` and a suffix per non-default.

    Suffixes, in this order: ``-s{single}`` (not for ``whole_map`` or ``lawnmower``,
    which have no type-1 zone), ``-t{two}``,
    ``-K{K}``, ``-P{perception}``, ``-tsp_{tsp_method}``, ``-tl{time_limit}``,
    ``-agp_{agp}``, ``-nl{agp_node_limit}`` (``exact`` only), ``-pruned``,
    ``-{division}`` (``-auto``), ``-seed{seed}``; a value equal to its default in
    `NAME_DEFAULTS` adds nothing. So two jobs of one map name, campaign and field of
    view that compute different things do not share a folder. The arguments after
    ``two`` may be given positionally, as the ``dicpp_job`` resolver of conf/ does.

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
    name = f"{env}-fov{float(alpha_deg):g}-{_plain(method)}"
    if single is not None and _plain(method) not in ("whole_map", "lawnmower"):
        name += f"-s{int(single)}"
    if two is not None:
        name += f"-t{int(two)}"
    if int(K) != NAME_DEFAULTS["K"]:
        name += f"-K{int(K)}"
    if float(perception) != NAME_DEFAULTS["perception"]:
        name += f"-P{_num(perception)}"
    if _plain(tsp_method) != NAME_DEFAULTS["tsp_method"]:
        name += f"-tsp_{_plain(tsp_method)}"
    if time_limit is not None:
        name += f"-tl{_num(time_limit)}"
    if _plain(agp) != NAME_DEFAULTS["agp"]:
        name += f"-agp_{_plain(agp)}"
        if _plain(agp) == "exact" and int(agp_node_limit) != NAME_DEFAULTS["agp_node_limit"]:
            name += f"-nl{int(agp_node_limit)}"
    if str(prune).lower() == "true":  # the conf/ resolver passes its arguments as text
        name += "-pruned"
    if str(division) != NAME_DEFAULTS["division"]:
        name += f"-{division}"
    if int(seed) != NAME_DEFAULTS["seed"]:
        name += f"-seed{int(seed)}"
    return name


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
UNHASHED = ("force", "cache_dir", "paths")


def config_hash(cfg: JobConfig) -> str:
    """16 hex digits of SHA-256 over the configuration, without the `UNHASHED` fields.

    ``force``, ``cache_dir`` and ``paths`` change how or where a job runs, not what it
    computes.
    """
    d = config_dict(cfg)
    for name in UNHASHED:
        d.pop(name)
    # fields added for the mission exports leave the hash of a job that does not use
    # them as it was, so results stored before they existed stay up to date
    if not d["export"]:
        d.pop("export")
    if d["flight"] == config_dict(JobConfig())["flight"]:
        d.pop("flight")
    if all(v is None for v in d["env"]["geo"].values()):
        d["env"].pop("geo")
    # likewise the options beyond the thesis, at their defaults
    if d["agp"] == config_dict(JobConfig())["agp"]:
        d.pop("agp")
    if not d["heights"]["prune"]:
        d["heights"].pop("prune")
    if d["env"]["division"] == "manual":
        d["env"].pop("division")
    text = json.dumps(d, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
