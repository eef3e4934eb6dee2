"""How planning time and memory grow with the map: N x N x 6 maps, Merge 2 over all pairs.

    python studies/scale.py                      # sizes 50 75 100 150 200, 60 and 85 deg
    python studies/scale.py --sizes 50 100 --fovs 85 --timeout 300
    python studies/scale.py --keep --sizes 200      # add sizes to the stored runs
    python studies/scale.py --keep                  # rewrite the report from them

Each map is built from environment A: its west zone (type 1) tiled over the west half
of an N x N grid and its east zone (type 2, the sheds) over the east half, so the
density of buildings, roofs and covering points stays that of the thesis map while
the area grows (N = 200 is 9.5 times A's area), with no downsampling. Each
(N, FOV) plans `dicpp.planning.configuration.plan_configuration(env, fov, "merge2")`
in a child process of its own, which reports its wall time, the Theta* table size and
its peak resident memory (``ru_maxrss``); a child still running at ``--timeout``
seconds is stopped, and the report says so. The growth exponent b of
``time = a * cells ** b`` (and of memory) is fitted by least squares on the logs of
the sizes that finished. Each size of ``--predict`` that did not finish (by default
200 and 400, the range the project's scale goal spans) gets a prediction from those
fits, beside what rules it out: the extrapolated time and peak memory against the goal
(2 minutes, 8 GiB), and the table's points, whose per-pair arrays alone take a fixed
number of bytes a pair (`table_bytes_per_pair`, read off a real table). ``--keep`` with
no size left to run rewrites the report from the stored runs; every run names the
machine it ran on. Writes ``results/bench/scale.json`` and ``scale.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import resource
import sys
import time
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "results" / "bench"

#: The project's scale goal for one configuration: wall seconds and peak memory.
GOAL_SECONDS = 120.0
GOAL_GIB = 8.0


from dicpp.world.generate import scaled_map  # noqa: E402  (re-exported: one owner)


def _child(n: int, fov: float, queue) -> None:
    import logging

    from dicpp.planning.configuration import plan_configuration
    from dicpp.planning.context import planning_context

    logging.basicConfig(level=logging.INFO, format=f"[N={n} {fov:g} deg] %(message)s",
                        stream=sys.stderr)
    env = scaled_map(n)
    t0 = time.perf_counter()
    ctx = planning_context(env, fov)
    res = plan_configuration(env, fov, "merge2", ctx=ctx)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20  # KiB -> GiB
    best = None if res.best is None else float(res.best[1])
    queue.put({"n": n, "fov": fov, "seconds": wall, "peak_gib": peak, "best_cost": best,
               "table_points": int(len(ctx.table.dm.points))})


def run_one(n: int, fov: float, timeout: float) -> dict:
    """Plan one (n, fov) in a child process; its measurements, or why it stopped."""
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(n, fov, queue))
    t0 = time.perf_counter()
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return {"n": n, "fov": fov, "stopped": f"still running after {timeout:g} s (timeout)",
                "seconds": time.perf_counter() - t0}
    if proc.exitcode != 0 or queue.empty():
        return {"n": n, "fov": fov, "stopped": f"child failed (exit code {proc.exitcode})"}
    return queue.get()


def fit_growth(cells: list[float], values: list[float]) -> tuple[float, float] | None:
    """(a, b) of ``value = a * cells ** b`` by least squares on the logs (None below 2 sizes).

    Examples
    --------
    >>> a, b = fit_growth([100, 400, 1600], [1.0, 4.0, 16.0])
    >>> round(a, 6), round(b, 6)
    (0.01, 1.0)
    """
    if len(cells) < 2:
        return None
    b, log_a = np.polyfit(np.log(cells), np.log(values), 1)
    return float(math.exp(log_a)), float(b)


def _report(results: list[dict], fovs: list[float], predict, *, per_pair: int) -> str:
    lines = ["# Scale: N x N x 6 maps from A, Merge 2 over all pairs", ""]
    lines += ["| N | FOV | wall s | peak GiB | Theta* table points | best cost |",
              "|---:|---:|---:|---:|---:|---:|"]
    for r in results:
        if "stopped" in r:
            lines.append(f"| {r['n']} | {r['fov']:g} | {r['stopped']} | | | |")
        else:
            lines.append(f"| {r['n']} | {r['fov']:g} | {r['seconds']:.1f} | "
                         f"{r['peak_gib']:.2f} | {r['table_points']} | {r['best_cost']:.1f} |")
    lines += ["", "Growth fitted on the sizes that finished (cells = N^2):", ""]
    for fov in fovs:
        done = _finished(results, fov)
        cells = [r["n"] ** 2 for r in done]
        time_fit = fit_growth(cells, [r["seconds"] for r in done])
        memory_fit = fit_growth(cells, [r["peak_gib"] for r in done])
        if time_fit is None:
            lines.append(f"- {fov:g} deg: fewer than two sizes finished")
            continue
        (_, bt), (_, bm) = time_fit, memory_fit
        lines.append(f"- {fov:g} deg: time ~ cells^{bt:.2f}, memory ~ cells^{bm:.2f}")
    predicted = [line for fov in fovs
                 for line in _predictions(results, fov, predict, per_pair=per_pair)]
    if predicted:
        lines += ["", "Predicted from those fits for the sizes that did not finish "
                  f"(goal: under {GOAL_SECONDS:g} s and {GOAL_GIB:g} GiB):", "", *predicted]
    machines = sorted({r["machine"] for r in results if "machine" in r})
    lines += ["", f"Machine: {'; '.join(machines) or 'unknown'}."]
    return "\n".join(lines) + "\n"


def table_bytes_per_pair() -> int:
    """Bytes the Theta* table keeps for each ordered pair of its points, read off a real one.

    Its per-pair arrays (`dicpp.geometry.DistanceMatrix`: distances, path pointers and
    flags) grow with the square of its points; the paths themselves grow with their
    lengths and are not counted, so this is a floor.

    Examples
    --------
    >>> table_bytes_per_pair() >= 8      # at least the float64 distance of every pair
    True
    """
    import dataclasses

    from dicpp.geometry import distance_matrix
    from dicpp.world import Environment

    env = Environment(np.zeros((2, 4, 4), bool), [0, 2], cell_m=2.0)
    dm = distance_matrix(env, [[0, 0, 0], [0, 3, 3], [1, 0, 3], [1, 3, 0]])
    n2 = len(dm.points) ** 2
    arrays = [getattr(dm, f.name) for f in dataclasses.fields(dm)]
    return sum(x.nbytes // n2 for x in arrays if isinstance(x, np.ndarray) and x.size >= n2)


def predict_size(done: list[dict], n: int, *, per_pair: int) -> dict | None:
    """Time, peak memory and table points of an n x n map, fitted on the runs ``done``.

    ``pairs_gib`` is what the table keeps for its pairs alone (``per_pair`` bytes each,
    `table_bytes_per_pair`): memory no run of that size can do without, so ``peak_gib``
    is never below it. None when fewer than two runs finished or a value is not positive.

    Examples
    --------
    >>> runs = [{"n": 50, "seconds": 1.0, "peak_gib": 1.0, "table_points": 100},
    ...         {"n": 100, "seconds": 16.0, "peak_gib": 4.0, "table_points": 400}]
    >>> p = predict_size(runs, 200, per_pair=8)
    >>> round(p["seconds"]), round(p["peak_gib"]), round(p["table_points"])
    (256, 16, 1600)
    >>> round(p["pairs_gib"] * 2**30 / 8)   # 1600 x 1600 pairs of 8 bytes
    2560000
    """
    cells = [r["n"] ** 2 for r in done]
    values = [[r[k] for r in done] for k in ("seconds", "peak_gib", "table_points")]
    if any(not all(v > 0 and math.isfinite(v) for v in vs) for vs in values):
        return None  # a log fit needs positive values
    fits = [fit_growth(cells, vs) for vs in values]
    if any(f is None for f in fits):
        return None
    seconds, peak, points = (a * (n * n) ** b for a, b in fits)
    pairs = points * points * per_pair / 2**30
    return {"n": n, "seconds": seconds, "fitted_peak_gib": peak, "peak_gib": max(peak, pairs),
            "table_points": points, "pairs_gib": pairs}


def _finished(results: list[dict], fov: float) -> list[dict]:
    return [r for r in results if r["fov"] == fov and "stopped" not in r]


def _predictions(results: list[dict], fov: float, sizes, *, per_pair: int) -> list[str]:
    done = _finished(results, fov)
    finished = {r["n"] for r in done}
    out = []
    for n in sizes:
        p = None if n in finished else predict_size(done, n, per_pair=per_pair)
        if p is None:
            continue
        ran = next((r for r in results if r["fov"] == fov and r["n"] == n), None)
        how = "not run" if ran is None else f"stopped: {ran['stopped']}"
        # a stopped run that already took longer than the fit says the whole run would
        floored = ran is not None and ran.get("seconds", 0.0) > p["seconds"]
        if floored:
            p["seconds"] = ran["seconds"]
            seconds = f"over {p['seconds']:.0f} s (it ran that long; the fit says less)"
        else:
            seconds = f"about {p['seconds']:.0f} s"
        over = [f"{'at least ' if floored else ''}{p['seconds'] / GOAL_SECONDS:.0f}x the time goal"
                if p["seconds"] > GOAL_SECONDS else "",
                "over the memory goal" if p["peak_gib"] > GOAL_GIB else ""]
        verdict = ", ".join(v for v in over if v) or "within the goal"
        peak = (f"{p['peak_gib']:.1f} GiB at peak" if p["fitted_peak_gib"] >= p["pairs_gib"]
                else f"at least {p['peak_gib']:.1f} GiB at peak (the fit says "
                     f"{p['fitted_peak_gib']:.1f})")
        out.append(f"- N = {n}, {fov:g} deg ({how}): {seconds} and {peak}; a table of about "
                   f"{p['table_points']:.0f} points, whose per-pair arrays alone "
                   f"({per_pair} bytes a pair) take {p['pairs_gib']:.2f} GiB; {verdict}")
    return out


def _earlier_runs() -> list[dict]:
    path = OUT / "scale.json"
    if not path.exists():
        return []
    stored = json.loads(path.read_text())
    cores, cpu = stored.get("machine", [None, None])
    named = "unknown machine" if cpu is None else f"{cpu}, {cores} cores"
    # runs from before each run named its machine: the file's one machine
    return [{"machine": named, **r} for r in stored["runs"]]


def main(argv=None) -> int:
    from dicpp._atomic import write_text_atomic
    from dicpp.campaign.provenance import machine

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[50, 75, 100, 150, 200])
    p.add_argument("--fovs", type=float, nargs="+", default=[60.0, 85.0])
    p.add_argument("--timeout", type=float, default=600.0)
    p.add_argument("--predict", type=int, nargs="*", default=[200, 400],
                   help="sizes to predict from the fits when they did not finish")
    p.add_argument("--keep", action="store_true",
                   help="keep the runs already in results/bench/scale.json and run the "
                        "others, except sizes above one that stopped (run without --keep "
                        "to try those again)")
    args = p.parse_args(argv)
    results = _earlier_runs() if args.keep else []
    cores, cpu = machine()
    for fov in args.fovs:
        for n in sorted(args.sizes):
            same_fov = [r for r in results if r["fov"] == fov]
            if any(r["n"] == n for r in same_fov):
                continue
            if any("stopped" in r and r["n"] < n for r in same_fov):
                print(f"skipping N >= {n} at {fov:g} deg: a smaller size stopped", flush=True)
                break  # larger sizes only take longer
            r = {**run_one(n, fov, args.timeout), "machine": f"{cpu}, {cores} cores"}
            print(json.dumps(r), flush=True)
            results.append(r)
    results.sort(key=lambda r: (r["fov"], r["n"]))
    fovs = sorted({r["fov"] for r in results})
    OUT.mkdir(parents=True, exist_ok=True)
    # the runs first: a failure in the report loses no run, and a report is never newer
    # than the runs it was made from
    write_text_atomic(OUT / "scale.json", json.dumps({"runs": results}, indent=2))
    text = _report(results, fovs, args.predict, per_pair=table_bytes_per_pair())
    write_text_atomic(OUT / "scale.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
