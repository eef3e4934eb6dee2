"""`make bench`: dicpp side by side with the literal thesis procedure and other solvers.

One run, same inputs, medians over a few repeats, ratios:

1. the literal thesis procedure against dicpp's `plan_configuration` on one
   configuration (`benchmarks.literal`);
2. dicpp's TSP (heuristic, certified) against OR-Tools routing (guided local search) and LKH
   (elkai) at equal budgets, and against the optimum where known, on the campaign's own
   union instances and on TSPLIB instances (`benchmarks.solvers`,
   `benchmarks.instances`);
3. Theta* against scipy's 26-connected Dijkstra on the same grid, and
4. the compiled sensing kernel against its plain-Python reference, and its rays from
   per-offset test lists against one walk per ray on the built-in maps, and those lists
   one viewpoint at a time against 64 at once on the built-in maps, a 100 x 100 tile of
   A and a generated dense city (`benchmarks.grid`).

Writes ``results/bench/README.md`` (the report) and ``results/bench/bench.json`` (every
figure, every tour compared), both atomically. The campaign instances are dumped once
into ``results/bench/instances/campaign.npz`` (``--redump`` plans them again).

``--quick`` runs every section on tiny inputs in seconds (`QUICK`: the small divided map
`benchmarks.instances.tiny_environment`, its own union instances dumped into
``instances/campaign.npz`` of the ``--out`` folder, berlin52, one repeat): the same code
and the same checks, not the benchmark's figures, so it needs ``--out`` (a folder of its
own, not results/bench). The test suite runs it.

Run: ``make bench`` or ``python -m benchmarks [--sections 1 2 3 4] [--quick --out DIR]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numba
import numpy as np

from dicpp._atomic import write_text_atomic
from dicpp.campaign.provenance import code_version, machine
from dicpp.world.builtin import load_builtin

from . import grid, instances, literal, report, solvers

OUT = instances.ROOT / "results" / "bench"
LIBRARIES = ("numpy", "scipy", "numba", "highspy", "gurobipy", "ortools", "elkai", "joblib")

#: The quick run's inputs: field of view of the tiny map, union instances kept, TSPLIB.
QUICK = {"fov": 60.0, "per": 3, "tsplib": ("berlin52",)}


def _ram_gib() -> float | None:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) / 2**20
    except OSError:
        pass
    return None


def machine_info() -> dict:
    """CPU, cores, RAM, Python, library versions, dicpp's version and load."""
    cores, cpu = machine()
    libs = {}
    for name in LIBRARIES:
        try:
            libs[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            libs[name] = "not installed"
    return {
        "cpu": cpu, "cores": cores, "ram_gib": _ram_gib(),
        "python": platform.python_version(), "platform": platform.platform(),
        "numba_threads": numba.get_num_threads(), "libraries": libs, **code_version(),
        "load_before": list(os.getloadavg()),
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
    }  # fmt: skip


def _map(name: str):
    """A built-in map, or ``tiny`` (`benchmarks.instances.tiny_environment`)."""
    return instances.tiny_environment() if name == "tiny" else load_builtin(name)


def section_literal(a) -> list[dict]:
    env = _map(a.literal_env)
    print(f"[1] literal vs dicpp on {env.name} {a.literal_fov:g} deg ...", flush=True)
    return [literal.literal_row(env, a.literal_fov, seed=a.seed, repeats=a.repeats,
                                literal_repeats=a.literal_repeats)]  # fmt: skip


def _tsp_instances(a) -> tuple[list[dict], list[dict]]:
    """(campaign, TSPLIB) instances: the dumped campaign's, or the tiny map's in quick."""
    if a.quick:
        dump = a.out / "instances" / "campaign.npz"
        campaign = instances.dump_campaign(dump, per=QUICK["per"], max_n=None,
                                           envs=[instances.tiny_environment()],
                                           fovs=[QUICK["fov"]])  # fmt: skip
        return campaign, instances.tsplib_instances(QUICK["tsplib"])
    return instances.campaign_instances(redump=a.redump), instances.tsplib_instances()


def section_tsp(a) -> dict:
    campaign, tsplib = _tsp_instances(a)
    solvers.solver_row("warm-up", solvers.warmup_matrix(), repeats=1)
    rows = {"campaign": [], "tsplib": []}
    for kind, insts in (("campaign", campaign), ("tsplib", tsplib)):
        for inst in insts:
            print(f"[2] TSP {inst['name']} (n = {len(inst['D'])}) ...", flush=True)
            rows[kind].append(solvers.solver_row(
                inst["name"], inst["D"], optimum=inst.get("optimum"),
                scale=1.0 if kind == "tsplib" else a.scale, repeats=a.repeats,
            ))  # fmt: skip
    return rows


def section_grid(a) -> tuple[list[dict], list[dict], list[dict], list[dict]]:
    env = _map(a.grid_env)
    print(f"[3] Theta* vs scipy Dijkstra on {env.name} ...", flush=True)
    theta = [grid.thetastar_row(env, 3 if a.quick else a.sources, a.repeats, a.seed)]
    small = env if a.quick else grid.crop(env, a.sensing_size, a.sensing_size)
    print(f"[4] sensing kernel vs reference on {small.name} ...", flush=True)
    sensing = [grid.sensing_row(small, 60.0, (1, 2), a.repeats)]
    lists = []
    for name in ["tiny"] if a.quick else a.sensing_maps:
        for alpha in (85.0, 60.0):
            print(f"[4] sensing test lists vs walks on {name} at {alpha:g} deg ...", flush=True)
            lists.append(grid.walk_row(_map(name), alpha, a.repeats))
    words = []
    if a.quick:
        big = [grid.city_map(24)]
    else:
        from studies.scale import scaled_map

        big = [_map(n) for n in a.sensing_maps] + [scaled_map(100), grid.city_map(100)]
    for env in big:
        for alpha in (85.0, 60.0):
            print(f"[4] sensing lists one vs 64 viewpoints at once on {env.name} at "
                  f"{alpha:g} deg ...", flush=True)  # fmt: skip
            words.append(grid.words_row(env, alpha, a.repeats))
    return theta, sensing, lists, words


def parse(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    ap.add_argument("--sections", type=int, nargs="*", default=[1, 2, 3, 4])
    ap.add_argument("--repeats", type=int, default=3, help="timed repeats (median)")
    ap.add_argument("--literal-repeats", type=int, default=1)
    ap.add_argument("--literal-env", default="B", help="a built-in map, or tiny")
    ap.add_argument("--literal-fov", type=float, default=85.0)
    ap.add_argument("--grid-env", default="B", help="a built-in map, or tiny")
    ap.add_argument("--sources", type=int, default=8, help="section 3 search sources")
    ap.add_argument("--sensing-size", type=int, default=16, help="section 4 map side, cells")
    ap.add_argument("--sensing-maps", nargs="*", default=["A", "B", "C"],
                    help="section 4 built-in maps of the test lists against the walks")
    ap.add_argument("--scale", type=float, default=1000.0, help="integer scale of campaign D")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--redump", action="store_true", help="re-plan the campaign instances")
    ap.add_argument("--quick", action="store_true",
                    help="every section on tiny inputs, in seconds (needs --out)")
    ap.add_argument("--out", type=Path, default=None, help=f"report folder (default {OUT})")
    a = ap.parse_args(argv)
    if a.quick and a.out is None:
        ap.error("--quick needs --out DIR: its figures are not the benchmark's, and "
                 "results/bench holds the full run's")
    if a.out is None:
        a.out = OUT
    if a.quick:  # recorded as such in bench.json's arguments
        a.repeats = a.literal_repeats = 1
        a.literal_env = a.grid_env = "tiny"
        a.literal_fov = QUICK["fov"]
    return a


def main(argv=None) -> int:
    """Run the sections asked for and write the report and bench.json into ``--out``."""
    a = parse(argv)
    t0 = time.perf_counter()
    data: dict = {"machine": machine_info(), "args": {k: str(v) for k, v in vars(a).items()}}
    data["section_seconds"] = {}

    def timed(key, fn):
        t = time.perf_counter()
        out = fn(a)
        data["section_seconds"][key] = time.perf_counter() - t
        return out

    if 1 in a.sections:
        data["literal"] = timed("literal", section_literal)
    if 2 in a.sections:
        data["tsp"] = timed("tsp", section_tsp)
    if 3 in a.sections or 4 in a.sections:
        (data["thetastar"], data["sensing"], data["sensing_lists"],
         data["sensing_words"]) = timed("grid", section_grid)  # fmt: skip
    data["machine"]["load_after"] = list(os.getloadavg())
    try:  # known only once a parallel kernel has run
        data["machine"]["numba_threading_layer"] = numba.threading_layer()
    except ValueError:
        data["machine"]["numba_threading_layer"] = "unknown"
    data["seconds"] = time.perf_counter() - t0
    a.out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(a.out / "bench.json", to_json(data) + "\n")
    text = report.render(data)
    write_text_atomic(a.out / "README.md", text)
    print(text)
    print(f"wrote {a.out / 'README.md'} and bench.json in {data['seconds']:.0f} s")
    return 0


def _plain(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def to_json(data, indent: int = 1, _depth: int = 0) -> str:
    """``data`` as indented JSON, with each list of plain values (a tour, a row of costs)
    on one line, so that the tours the report compares do not take a line per node.

    Examples
    --------
    >>> print(to_json({"order": [0, 2, 1], "cost": np.float64(3.5)}))
    {
     "order": [0, 2, 1],
     "cost": 3.5
    }
    """
    pad, inner = " " * (indent * _depth), " " * (indent * (_depth + 1))
    if isinstance(data, np.ndarray):
        data = data.tolist()
    if isinstance(data, dict) and data:
        items = [f"{inner}{json.dumps(str(k))}: {to_json(v, indent, _depth + 1)}"
                 for k, v in data.items()]  # fmt: skip
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(data, list | tuple) and any(isinstance(v, dict | list | tuple) for v in data):
        items = [inner + to_json(v, indent, _depth + 1) for v in data]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(data, default=_plain)


if __name__ == "__main__":
    raise SystemExit(main())
