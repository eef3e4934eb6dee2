"""TSP instances for `make bench`: the campaign's own union sub-matrices, and TSPLIB.

Campaign instances are the matrices the "TSP over the union" solves: for one pair of
zone tours (type-1 zone at level h, type-2 zone at pair (h', K)), the depot and both
tours' covering points, ``ctx.table.D[np.ix_(nodes, nodes)]`` with nodes as in
`dicpp.planning.merge` (depot row 0, then the first tour's rows, then the second's).
They are built through the campaign's own stage cache (a temporary one), and a
representative subset (``--per`` per environment x FOV, spanning the sizes n up to
``--max-n``) is kept
in ``results/bench/instances/campaign.npz``, so later runs read it instead of planning.

TSPLIB instances (``benchmarks/data/tsplib/``, see SOURCES.md there) are read by
`read_tsplib`, a small reader of the EUC_2D / ATT / GEO-free subset the vendored files
use (EUC_2D: nint of the Euclidean distance, TSPLIB95 documentation section 2.1).

Run alone: ``python -m benchmarks.instances [--redump]`` prints the instances.
"""

from __future__ import annotations

import argparse
import io
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dicpp._atomic import write_bytes_atomic

if TYPE_CHECKING:
    from dicpp.world import Environment

ROOT = Path(__file__).resolve().parents[1]
TSPLIB_DIR = Path(__file__).resolve().parent / "data" / "tsplib"
DUMP = ROOT / "results" / "bench" / "instances" / "campaign.npz"
ENVS = ("A", "B", "C")
FOVS = (60.0, 85.0)

#: Largest union kept in the dump: dicpp's ``auto`` runs its exact rounds up to 200 nodes
#: (`dicpp.tsp.TspSettings.exact_max_n`); the h1 x h1 unions at 60 deg (465-653 nodes) would
#: take most of the benchmark's five minutes on their own.
MAX_N = 200

#: Published optimal tour lengths (TSPLIB95 ``bestSolutions.txt``, proven optimal).
TSPLIB_OPTIMA = {"berlin52": 7542, "kroA100": 21282, "ch150": 6528, "a280": 2579}


# -- TSPLIB --------------------------------------------------------------------------------


def _sections(text: str) -> tuple[dict[str, str], dict[str, list[str]]]:
    """Header fields and the data lines of each ``*_SECTION`` of a TSPLIB file."""
    head: dict[str, str] = {}
    data: dict[str, list[str]] = {}
    current = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line == "EOF":
            continue
        if line.endswith("_SECTION"):
            current = data.setdefault(line, [])
        elif ":" in line and current is None:
            key, value = line.split(":", 1)
            head[key.strip()] = value.strip()
        elif current is not None:
            current.append(line)
    return head, data


def read_tsplib(path: str | Path) -> tuple[str, np.ndarray]:
    """(name, integer distance matrix) of a symmetric EUC_2D TSPLIB ``.tsp`` file.

    Examples
    --------
    >>> name, D = read_tsplib(TSPLIB_DIR / "berlin52.tsp")
    >>> name, D.shape, int(D[0, 1])        # nint(|(565, 575) - (25, 185)|) = 666
    ('berlin52', (52, 52), 666)
    """
    head, data = _sections(Path(path).read_text())
    kind = head.get("EDGE_WEIGHT_TYPE")
    if head.get("TYPE") != "TSP" or kind != "EUC_2D":
        raise ValueError(f"{path}: only symmetric EUC_2D instances are read, got {kind!r}")
    rows = [line.split() for line in data["NODE_COORD_SECTION"]]
    xy = np.array([[float(r[1]), float(r[2])] for r in rows])
    if len(xy) != int(head["DIMENSION"]):
        raise ValueError(f"{path}: DIMENSION {head['DIMENSION']} but {len(xy)} coordinates")
    D = np.floor(np.linalg.norm(xy[:, None] - xy[None], axis=-1) + 0.5)  # nint, section 2.1
    return head["NAME"], D.astype(np.int64)


def read_tour(path: str | Path) -> np.ndarray:
    """0-based node order of a TSPLIB ``.tour`` file (its TOUR_SECTION up to -1).

    Examples
    --------
    >>> _, D = read_tsplib(TSPLIB_DIR / "berlin52.tsp")
    >>> t = read_tour(TSPLIB_DIR / "berlin52.opt.tour")
    >>> int(D[t, np.roll(t, -1)].sum())
    7542
    """
    _, data = _sections(Path(path).read_text())
    nodes = [int(v) for line in data["TOUR_SECTION"] for v in line.split()]
    return np.array(nodes[: nodes.index(-1)] if -1 in nodes else nodes, dtype=np.int64) - 1


def tsplib_instances(names=tuple(TSPLIB_OPTIMA)) -> list[dict]:
    """The vendored TSPLIB instances: name, float matrix, published optimum."""
    out = []
    for name in names:
        _, D = read_tsplib(TSPLIB_DIR / f"{name}.tsp")
        out.append({"name": name, "D": D.astype(np.float64), "optimum": float(TSPLIB_OPTIMA[name])})
    return out


# -- the campaign's union instances --------------------------------------------------------


def tiny_environment() -> Environment:
    """A small divided map for the quick run: a house in the west, a roofed shed in the east.

    4 levels of 2 m over 10 x 14 cells of 2 m; the west zone (type 1) holds a solid
    building two levels high, the east zone (type 2) a roof at level 2 over free columns,
    so every stage of a divided plan (both zone algorithms, both merges) has work to do.

    Examples
    --------
    >>> env = tiny_environment()
    >>> env.occ.shape, [z.type for z in env.division]
    ((4, 10, 14), [1, 2])
    """
    from dicpp.world import Division, Environment, Zone

    occ = np.zeros((4, 10, 14), bool)
    occ[:2, 3:7, 2:5] = True  # the house, levels 0-1
    occ[2, 2:8, 9:13] = True  # the shed's roof at level 2, free beneath
    west = np.zeros((10, 14), bool)
    west[:, :7] = True
    div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, depot=(0, 0), name="tiny", division=div)


def union_instances(env: str | Environment, fov: float, cache: Path) -> list[dict]:
    """Every (type-1 level, type-2 level) union sub-matrix of one configuration.

    ``env`` is a built-in map's name or a divided `Environment`.
    """
    from dicpp.campaign.cache import StageCache
    from dicpp.planning.configuration import plan_zone_tours
    from dicpp.world.builtin import load_builtin

    env = load_builtin(env) if isinstance(env, str) else env
    ctx, _ = StageCache(cache).zone_stage(env, fov)
    zt = plan_zone_tours(ctx.env, fov, ctx=ctx)
    (z1, z2), table = zt.zones, ctx.table
    out = []
    for h1 in zt.levels:
        for h2 in zt.levels:
            p1, p2 = zt.plans[z1.name][h1], zt.plans[z2.name][h2]
            if not (p1.feasible and p2.feasible):
                continue
            nodes = np.concatenate([[0], table.rows(p1.tour.points), table.rows(p2.tour.points)])
            out.append({
                "name": f"{env.name}{fov:g}-h{h1}x{h2}",
                "D": np.array(table.D[np.ix_(nodes, nodes)], dtype=np.float64),
            })  # fmt: skip
    return out


def spanning(instances: list[dict], per: int, max_n: int | None = None) -> list[dict]:
    """``per`` instances spanning the sizes up to ``max_n``: smallest, largest, evenly between."""
    ranked = sorted(instances, key=lambda r: (len(r["D"]), r["name"]))
    ranked = [r for r in ranked if max_n is None or len(r["D"]) <= max_n]
    if len(ranked) <= per:
        return ranked
    picks = np.unique(np.round(np.linspace(0, len(ranked) - 1, per)).astype(int))
    return [ranked[i] for i in picks]


def dump_campaign(path: Path = DUMP, per: int = 3, max_n: int | None = MAX_N,
                  envs: Sequence[str | Environment] = ENVS, fovs=FOVS) -> list[dict]:
    """Plan ``envs`` (A/B/C) at ``fovs`` (60 and 85 deg) through a temporary stage cache;
    keep ``per`` each."""
    kept = []
    with tempfile.TemporaryDirectory(prefix="dicpp-bench-cache-") as tmp:
        for env in envs:
            for fov in fovs:
                name = env if isinstance(env, str) else env.name
                print(f"  dumping {name} {fov:g} deg union instances ...", flush=True)
                kept += spanning(union_instances(env, fov, Path(tmp)), per, max_n)
    arrays = {f"D_{i}": r["D"] for i, r in enumerate(kept)}
    arrays["names"] = np.array([r["name"] for r in kept])
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    write_bytes_atomic(path, buf.getvalue())
    return kept


def load_campaign(path: Path = DUMP) -> list[dict]:
    """The dumped campaign instances (name, matrix), in dump order."""
    with np.load(path) as z:
        names = [str(n) for n in z["names"]]
        return [{"name": n, "D": np.array(z[f"D_{i}"])} for i, n in enumerate(names)]


def campaign_instances(
    path: Path = DUMP, redump: bool = False, per: int = 3, max_n: int | None = MAX_N
) -> list[dict]:
    """The campaign instances: read from ``path``, dumped first when absent or asked."""
    if redump or not path.exists():
        return dump_campaign(path, per, max_n)
    return load_campaign(path)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.instances",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--redump", action="store_true", help="plan again and rewrite the dump")
    ap.add_argument("--per", type=int, default=3, help="instances kept per environment x FOV")
    ap.add_argument("--max-n", type=int, default=MAX_N, help="largest union kept (nodes)")
    a = ap.parse_args(argv)
    for r in campaign_instances(redump=a.redump, per=a.per, max_n=a.max_n):
        print(r["name"], len(r["D"]))
    for r in tsplib_instances():
        print(r["name"], len(r["D"]), r["optimum"])


if __name__ == "__main__":
    main()
