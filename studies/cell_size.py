"""Cell-size sensitivity: the thesis maps planned with cells of 1, 2 and 3 m.

    python studies/cell_size.py                  # A, B, C x 60/85 deg x 1, 2, 3 m
    python studies/cell_size.py --sizes 1 --fovs 60 --envs A   # one run, to time it

The thesis does not give its cell size; dicpp assumes 2 m (``cell_m`` of the built-in
maps). The cell size sets every footprint radius in cells: level k sits at
z_k = heights_m[k] / cell_m cells, and its ground disc has radius z_k tan(alpha)
(`dicpp.geometry.sensing.ground_radius`). Here each map keeps its occupancy grid and
its heights in metres and only ``cell_m`` changes (``env.replace(cell_m=...)``: the
same map drawn at another scale, so a 1 m cell makes every building half as wide in
metres and every footprint twice as wide in cells). For each size the faithful
planner runs in-process -- the whole-map baseline (`whole_map_row`) and Merge 2 over
the map's own division (`plan_configuration`), every level, one shared context -- and
the best tours are validated on the whole map (coverage 1). The page gives the best
heights at each FOV, the costs in metres (cells x cell_m) and the verdict of the
thesis's finding 5 ("with 60 deg the best heights are high, with 85 deg low or
middle"), computed by `dicpp.report.findings.check_findings` on the Merge 2 bests, its
own rule (levels <= (L + 1) / 2 of 1..L are low or middle).

Writes ``results/bench/cell_size.json`` and ``cell_size.md``; the seconds are wall
seconds of this machine under the load the page names, the costs a function of the code.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"

#: The cell sizes studied, metres (2 is dicpp's default, the thesis gives none).
SIZES = (1.0, 2.0, 3.0)
FOVS = (60.0, 85.0)
ENVS = ("A", "B", "C")


def scaled(env_name: str, cell_m: float):
    """Built-in map ``env_name`` with its cell set to ``cell_m`` metres (grid, heights kept)."""
    from dicpp.world.builtin import load_builtin

    return load_builtin(env_name).replace(cell_m=float(cell_m))


def measure(env_name: str, fov: float, cell_m: float) -> dict:
    """The best whole-map and Merge 2 tours of one map, FOV and cell size, validated."""
    from dicpp.geometry.sensing import ground_radius
    from dicpp.planning.configuration import plan_configuration, whole_map_row
    from dicpp.planning.context import PlanningContext
    from dicpp.planning.tour import validate

    env = scaled(env_name, cell_m)
    t0 = time.perf_counter()
    ctx = PlanningContext(env, fov)
    whole = whole_map_row(env, fov, ctx=ctx.sibling())
    t_whole = time.perf_counter() - t0
    m2 = plan_configuration(env, fov, "merge2", ctx=ctx)
    seconds = time.perf_counter() - t0
    out = {"env": env_name, "fov": fov, "cell_m": cell_m, "levels": env.n_levels - 1,
           "radius_top": ground_radius(env, env.n_levels - 1, fov),
           "seconds": seconds, "seconds_whole_map": t_whole}  # fmt: skip
    if whole.best is not None:
        (h, k), cost = whole.best
        tour = whole.plans[h].tour
        validate(env, tour, env.free_ground, alpha_deg=fov)
        out["whole_map"] = {"cost": cost, "cost_m": cost * cell_m, "two_level": int(h),
                            "K": int(k), "n_points": int(tour.n_points)}  # fmt: skip
    if m2.best is not None:
        key, cost = m2.best
        tour = m2.tours[key]
        validate(env, tour, env.free_ground, alpha_deg=fov)
        out["merge2"] = {"cost": cost, "cost_m": cost * cell_m, "single_level": int(key[0]),
                         "two_level": int(key[1]), "n_points": int(tour.n_points)}  # fmt: skip
    return out


def finding5(runs: list[dict], cell_m: float):
    """Finding 5 (`dicpp.report.findings`) on the Merge 2 bests of one cell size."""
    import pandas as pd

    from dicpp.report.findings import check_findings

    rows = [{"env": r["env"], "alpha_deg": r["fov"], "method": "merge2",
             "cost": r["merge2"]["cost"], "single_level": r["merge2"]["single_level"],
             "two_level": r["merge2"]["two_level"], "seconds": r["seconds"],
             "n_points": r["merge2"]["n_points"]}
            for r in runs if r["cell_m"] == cell_m and "merge2" in r]  # fmt: skip
    if not rows:
        return None
    levels = {r["env"]: r["levels"] for r in runs if r["cell_m"] == cell_m}
    return check_findings(pd.DataFrame(rows), levels=levels)[4]


def _pair(h: int) -> str:
    from dicpp.planning.grid import pair_label

    return pair_label(h)


def render(data: dict) -> str:
    """``cell_size.md`` from the stored figures."""
    runs = data["runs"]
    sizes = sorted({r["cell_m"] for r in runs})
    lines = [
        "# Cell-size sensitivity",
        "",
        "Written by `studies/cell_size.py` (`make bench-cell-size`). The thesis does not "
        "give its cell size; dicpp assumes 2 m. Each thesis map keeps its occupancy grid "
        "and its heights in metres, and only `cell_m` changes: level k sits at "
        "z = h_k / cell_m cells and sees a ground disc of radius z tan(α) cells, so a "
        "1 m cell doubles every footprint radius in cells (four times the rays) and a "
        "3 m cell shrinks it to two thirds. The faithful planner plans the whole map "
        "and Merge 2 over the map's own division at every level; the best tours are "
        "validated (coverage 1). Costs in metres (cells × cell_m); levels h1..hL.",
        "",
        "| cell | map | FOV | top radius (cells) | whole map: best | cost (m) | "
        "Merge 2: best | cost (m) | seconds |",
        "|---:|---|---:|---:|---|---:|---|---:|---:|",
    ]
    for r in sorted(runs, key=lambda r: (r["cell_m"], r["env"], r["fov"])):
        w, m = r.get("whole_map"), r.get("merge2")
        wl = "—" if w is None else f"whole map {_pair(w['two_level'])}"
        ml = "—" if m is None else f"Single h{m['single_level']} × {_pair(m['two_level'])}"
        lines.append(
            f"| {r['cell_m']:g} m | {r['env']} | {r['fov']:g}° | {r['radius_top']:.1f} | {wl} | "
            f"{'—' if w is None else format(w['cost_m'], '.1f')} | {ml} | "
            f"{'—' if m is None else format(m['cost_m'], '.1f')} | {r['seconds']:.1f} |"
        )
    lines += ["", "## The thesis's height finding (finding 5) per cell size", "",
              "The verdict of `dicpp.report.findings` (its rule: with 60° both heights "
              "of the best Merge 2 tour are high, above (L + 1) / 2 of h1..hL; with 85° "
              "both are low or middle, at most (L + 1) / 2):", ""]
    for c in sizes:
        f = finding5(runs, c)
        if f is None:
            continue
        lines.append(f"- **{c:g} m**: {f.verdict}. " + "; ".join(f.evidence) + ".")
        at85 = [e for e in f.evidence if "85°" in e]
        held = sum(e.startswith("✓") for e in at85)
        lines.append(f"  At 85° alone: {held} of {len(at85)}.")
    found = [(c, f) for c in sizes if (f := finding5(runs, c)) is not None]
    at85 = {c: [e.startswith("✓") for e in f.evidence if "85°" in e] for c, f in found}
    holds = [c for c, ok in at85.items() if ok and all(ok)]
    lines += ["", "The thesis's 85° finding (the best heights low or middle on every map) "
              + ("holds with a cell of " + ", ".join(f"{c:g} m" for c in holds)
                 if holds else "holds with none of the cell sizes studied") + "; on "
              + ", ".join(f"{sum(ok)} of {len(ok)} maps at {c:g} m" for c, ok in at85.items())
              + "."]
    skipped = data.get("skipped") or []
    if skipped:
        lines += ["", "Not run: " + "; ".join(skipped) + "."]
    if "wall_seconds" in data:
        lines += ["", f"The study took {data['wall_seconds'] / 60:.1f} minutes of wall time "
                  f"({data['cpu_seconds'] / 60:.1f} of CPU in its process)."]
    lines += [
        "",
        "The downsampling rule (`dicpp.world.downsampling`, the map folders' "
        "`downsample:`): a factor f merges f × f source cells into one, and the built "
        "map's cell is the source's `cell_m` × f (docs/maps.md); the built-in maps are "
        "not downsampled, their 2 m is the assumption this page varies.",
        "",
        f"Machine: {data['machine']}; load average (1, 5, 15 min) {data['load']} the run "
        f"(other jobs shared the cores: the seconds are this run's, the costs the code's).",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(ROOT))
    from dicpp._atomic import write_text_atomic
    from dicpp.campaign.provenance import machine

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=list(SIZES))
    ap.add_argument("--fovs", type=float, nargs="+", default=list(FOVS))
    ap.add_argument("--envs", nargs="+", default=list(ENVS))
    ap.add_argument("--skip", nargs="*", default=[],
                    help="size:fov pairs not run (e.g. 1:60), named on the page")
    ap.add_argument("--no-write", action="store_true", help="print only (timing a run)")
    ap.add_argument("--render", action="store_true",
                    help="rewrite the page from the stored cell_size.json, planning nothing")
    args = ap.parse_args(argv)
    if args.render:
        data = json.loads((OUT / "cell_size.json").read_text(encoding="utf-8"))
        write_text_atomic(OUT / "cell_size.md", render(data))
        return 0
    skip = {tuple(float(v) for v in s.split(":")) for s in args.skip}
    cores, cpu = machine()
    load = " / ".join(f"{v:.2f}" for v in os.getloadavg())
    t0, c0 = time.perf_counter(), time.process_time()
    runs = []
    for c in args.sizes:
        for env_name in args.envs:
            for fov in args.fovs:
                if (c, fov) in skip:
                    continue
                runs.append(measure(env_name, fov, c))
                print(json.dumps(runs[-1]), flush=True)
    skipped = [f"{c:g} m at {f:g}° (see the Makefile comment: too slow here)"
               for c, f in sorted(skip)]
    after = " / ".join(f"{v:.2f}" for v in os.getloadavg())
    data = {"machine": f"{cpu}, {cores} cores", "load": f"{load} before, {after} after",
            "runs": runs, "skipped": skipped, "wall_seconds": time.perf_counter() - t0,
            "cpu_seconds": time.process_time() - c0}  # fmt: skip
    text = render(data)
    if not args.no_write:
        OUT.mkdir(parents=True, exist_ok=True)
        write_text_atomic(OUT / "cell_size.json", json.dumps(data, indent=2) + "\n")
        write_text_atomic(OUT / "cell_size.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
