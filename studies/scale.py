"""Divide et impera at scale: the whole map (faithful) against the divided plan (scalable).

    python studies/scale.py                                 # every family, size and FOV
    python studies/scale.py --families city --sizes 100 400 --fovs 60
    python studies/scale.py --keep --families city --sizes 600   # add runs to the stored ones
    python studies/scale.py --keep --families                    # rewrite the report only

Three map families (`family_map`), 6 levels 2 m apart:

- ``A``: N x N maps tiled from the thesis's map A (`dicpp.world.generate.scaled_map`:
  its type-1 west zone over the west half, its type-2 east zone over the east half),
  so the density of buildings, roofs and covering points stays A's while the area grows;
- ``city``: N x N generated cities of open, built and roofed blocks
  (`dicpp.world.generate.city`, seed 0, cells of 2 m);
- ``dsm``: a real surface model, a 481 x 420 m piece of the Dutch AHN at 1 m
  (``tests/data/ahn``), imported by ``python -m dicpp.world import geotiff`` (one size;
  ``--dsm-fovs``, 60 deg by default).

Every run is a child process of its own, which reports its wall time, its peak resident
memory (``ru_maxrss``) and what it planned; a child still running at its timeout is
stopped, and the report says so. Two regimes per (family, N, FOV):

- *faithful*: `dicpp.planning.configuration.plan_configuration` with Merge 2 over the
  map's two zones, today's pipeline; table points are its Theta* table's. It runs only
  where it is predicted to fit: up to ``--faithful-max`` (150) while fewer than two
  sizes of that family and FOV have finished, then where ``time = a * cells ** b``,
  fitted on the sizes that finished, predicts at most ``--budget`` seconds, and never
  above a size that stopped. Otherwise the row says "not run" and why.
- *scalable*: `dicpp.planning.scalable.plan_scalable` with ``n_jobs=2``; table points
  are its largest table's (``peak_table_points``). Its zones run in joblib's worker
  processes, so its peak is the parent's plus ``n_jobs`` times the largest worker's
  (each worker's ``ru_maxrss``, read once they are shut down): a bound on the memory in
  use at once.

The report (`render`) has a table per family, the cost and time ratios scalable /
faithful where both ran, the size from which dividing pays (the first where the scalable
time is below the faithful one, or the faithful pipeline cannot run), the growth
exponents, the faithful predictions for sizes that did not run (``--predict``), and the
issue's targets with pass or miss (`targets`). ``--keep`` keeps the stored runs and runs
only the missing ones; every run names its machine. Writes ``results/bench/scale.json``,
``scale.md`` and the chart ``scale.png`` (time against cells, log-log).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"

from dicpp.world.generate import scaled_map  # noqa: E402  (re-exported: one owner)

#: The project's former scale goal for one faithful configuration (the predictions' yardstick).
GOAL_SECONDS = 120.0
GOAL_GIB = 8.0

FAMILIES = ("A", "city", "dsm")
SIZES = (60, 100, 150, 200, 300, 400, 600, 1000)
#: The real surface model: 1 m cells; its ground is set at 4 m NAP (see its README).
DSM_PATH = ROOT / "tests" / "data" / "ahn" / "dsm_1m.tif"
DSM_GROUND_M = 4.0
N_JOBS = 2

#: The issue's targets: (name, family, N (None: the family's one size), FOV, seconds, GiB).
TARGETS = (
    ("400 x 400 x 6 city at 60 deg", "city", 400, 60.0, 300.0, 4.0),
    ("400 x 400 x 6 city at 85 deg", "city", 400, 85.0, 300.0, 4.0),
    ("1000 x 1000 x 6 city at 85 deg", "city", 1000, 85.0, 1800.0, 8.0),
    ("real DSM (>= 300 x 150 cells) at 60 deg", "dsm", None, 60.0, 300.0, None),
)
#: Quality: the scalable tour's cost within this factor of the faithful one's.
QUALITY = 1.03
QUALITY_SIZES = (100, 150)


def family_map(family: str, n: int | None):
    """The map of ``family`` at size ``n`` (module docstring; ``n`` unused for ``dsm``)."""
    if family == "A":
        return scaled_map(n)
    if family == "city":
        from dicpp.world.generate import city

        return city(n, n, seed=0, name=f"city{n}")
    if family == "dsm":
        from dicpp.world import load

        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "ahn"
            # through the command line, as a user imports a site
            subprocess.run([sys.executable, "-m", "dicpp.world", "import", "geotiff",
                            str(DSM_PATH), "--ground", f"{DSM_GROUND_M:g}",
                            "--unreachable", "obstacle", "--out", str(out)],
                           check=True, capture_output=True)  # fmt: skip
            return load(out)
    raise ValueError(f"unknown map family {family!r}; families are {FAMILIES}")


def _rss_gib(who) -> float:
    return resource.getrusage(who).ru_maxrss / 2**20  # KiB -> GiB


def _child(family: str, n: int | None, fov: float, regime: str, queue) -> None:
    import logging

    logging.basicConfig(level=logging.INFO, stream=sys.stderr,
                        format=f"[{family} {n} {fov:g} deg {regime}] %(message)s")
    env = family_map(family, n)
    rows, cols = env.shape
    t0 = time.perf_counter()
    if regime == "faithful":
        from dicpp.planning.configuration import plan_configuration
        from dicpp.planning.context import planning_context

        ctx = planning_context(env, fov)
        res = plan_configuration(env, fov, "merge2", ctx=ctx)
        wall = time.perf_counter() - t0
        out = {"peak_gib": _rss_gib(resource.RUSAGE_SELF),
               "cost": None if res.best is None else float(res.best[1]),
               "table_points": int(len(ctx.table.dm.points)),
               "zones": len(env.zones())}
    else:
        from joblib.externals.loky import get_reusable_executor

        from dicpp.planning.scalable import plan_scalable

        res = plan_scalable(env, fov, n_jobs=N_JOBS)
        wall = time.perf_counter() - t0
        get_reusable_executor().shutdown(wait=True)  # reaped: their ru_maxrss is counted
        main, worker = _rss_gib(resource.RUSAGE_SELF), _rss_gib(resource.RUSAGE_CHILDREN)
        out = {"peak_gib": main + N_JOBS * worker, "peak_main_gib": main,
               "peak_worker_gib": worker, "cost": float(res.cost),
               "table_points": int(res.peak_table_points), "zones": len(res.zones),
               "stage_seconds": {k: float(v) for k, v in res.seconds.items()},
               "work": {k: int(v) for k, v in res.work.items()}}
    queue.put({"family": family, "n": n, "rows": rows, "cols": cols, "cells": rows * cols,
               "fov": fov, "regime": regime, "seconds": wall, **out})


def run_one(family: str, n: int | None, fov: float, regime: str, timeout: float) -> dict:
    """Plan one (family, n, fov, regime) in a child process; its measurements, or why it stopped."""
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(family, n, fov, regime, queue))
    t0 = time.perf_counter()
    proc.start()
    proc.join(timeout)
    key = {"family": family, "n": n, "fov": fov, "regime": regime}
    if proc.is_alive():
        proc.kill()
        proc.join()
        return {**key, "stopped": f"still running after {timeout:g} s (timeout)",
                "seconds": time.perf_counter() - t0}
    if proc.exitcode != 0 or queue.empty():
        return {**key, "stopped": f"child failed (exit code {proc.exitcode})"}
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


def _finished(results: list[dict], fov: float, family: str = "A",
              regime: str = "faithful") -> list[dict]:
    """Finished runs of (family, regime) at ``fov`` (without the keys: A, faithful)."""
    return [r for r in results if r["fov"] == fov and r.get("family", "A") == family
            and r.get("regime", "faithful") == regime and _done(r)]


def _done(r: dict) -> bool:
    return "stopped" not in r and "not_run" not in r


def _predictions(results: list[dict], fov: float, sizes, *, per_pair: int,
                 family: str = "A") -> list[str]:
    done = _finished(results, fov, family)
    finished = {r["n"] for r in done}
    out = []
    for n in sizes:
        p = None if n in finished else predict_size(done, n, per_pair=per_pair)
        if p is None:
            continue
        ran = next((r for r in results if r["fov"] == fov and r["n"] == n
                    and r.get("family", "A") == family
                    and r.get("regime", "faithful") == "faithful" and "stopped" in r), None)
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


def normalise(r: dict) -> dict:
    """A stored run in today's form: runs from before the families were faithful tiles of A.

    Examples
    --------
    >>> r = normalise({"n": 50, "fov": 60.0, "seconds": 1.0, "best_cost": 9.5})
    >>> r["family"], r["regime"], r["cells"], r["cost"]
    ('A', 'faithful', 2500, 9.5)
    """
    out = {"family": "A", "regime": "faithful", **r}
    if "best_cost" in out:
        out.setdefault("cost", out.pop("best_cost"))
    n = out.get("n")
    if n is not None:
        out.setdefault("rows", n)
        out.setdefault("cols", n)
    if "rows" in out and "cols" in out:
        out.setdefault("cells", out["rows"] * out["cols"])
    return out


def faithful_decision(done: list[dict], n: int, stopped_below: bool, *, budget: float,
                      max_unfitted: int) -> str | None:
    """None to run the faithful pipeline at size ``n``, else why not (module docstring).

    ``done`` are the faithful runs of the same family and FOV that finished;
    ``stopped_below`` whether a smaller size of them stopped.

    Examples
    --------
    >>> runs = [{"n": 50, "seconds": 1.0, "peak_gib": 1.0, "table_points": 100},
    ...         {"n": 100, "seconds": 16.0, "peak_gib": 4.0, "table_points": 400}]
    >>> faithful_decision(runs[:1], 150, False, budget=600, max_unfitted=150) is None
    True
    >>> faithful_decision(runs, 200, False, budget=600, max_unfitted=150) is None  # 256 s
    True
    >>> faithful_decision(runs, 400, False, budget=600, max_unfitted=150)
    'not run: predicted 4096 s, over the 600 s budget'
    """
    if stopped_below:
        return "not run: a smaller size stopped"
    p = predict_size(done, n, per_pair=8) if len(done) >= 2 else None
    if p is None:
        return None if n <= max_unfitted else (
            f"not run: fewer than two sizes to fit, N > {max_unfitted}")
    if p["seconds"] <= budget:
        return None
    return f"not run: predicted {p['seconds']:.0f} s, over the {budget:g} s budget"


def _find(runs: list[dict], family: str, n, fov: float, regime: str) -> dict | None:
    for r in runs:
        if (r["family"], r["fov"], r["regime"]) == (family, fov, regime) and (
                n is None or r.get("n") == n):
            return r
    return None


def _state(r: dict | None) -> str:
    if r is None:
        return "not run"
    if "stopped" in r:
        return f"stopped: {r['stopped']}"
    if "not_run" in r:
        return r["not_run"]
    return ""


def targets(runs: list[dict]) -> list[tuple[str, str]]:
    """(target, verdict) of each of the issue's targets (`TARGETS`, `QUALITY`).

    A verdict is ``pass``, ``miss`` with the measured figures, or why the run is missing.

    Examples
    --------
    >>> runs = [normalise({"family": "city", "n": 400, "fov": 60.0, "regime": "scalable",
    ...                    "seconds": 250.0, "peak_gib": 4.5, "cost": 1.0})]
    >>> targets(runs)[0]
    ('400 x 400 x 6 city at 60 deg', 'miss: 250 s (at most 300 s), 4.50 GiB (at most 4 GiB)')
    >>> targets(runs)[1][1]
    'not run'
    """
    out = []
    for name, family, n, fov, seconds, gib in TARGETS:
        r = _find(runs, family, n, fov, "scalable")
        if r is not None and family == "dsm" and "rows" in r and min(r["rows"], r["cols"]) < 150:
            r = None  # too small to count
        if r is None or not _done(r):
            out.append((name, _state(r)))
            continue
        ok = r["seconds"] <= seconds and (gib is None or r["peak_gib"] <= gib)
        figures = f"{r['seconds']:.0f} s (at most {seconds:g} s)"
        if gib is not None:
            figures += f", {r['peak_gib']:.2f} GiB (at most {gib:g} GiB)"
        out.append((name, f"{'pass' if ok else 'miss'}: {figures}"))
    for family in ("A", "city"):
        for n in QUALITY_SIZES:
            for fov in sorted({r["fov"] for r in runs}):
                f = _find(runs, family, n, fov, "faithful")
                s = _find(runs, family, n, fov, "scalable")
                name = (f"quality: {family} {n} x {n} at {fov:g} deg, scalable within "
                        f"{100 * (QUALITY - 1):g} % of faithful")
                if f is None or s is None or not (_done(f) and _done(s)) or not f["cost"]:
                    if f is not None or s is not None:
                        out.append((name, "not both run"))
                    continue
                ratio = s["cost"] / f["cost"]
                out.append((name, f"{'pass' if ratio <= QUALITY else 'miss'}: "
                                  f"{100 * (ratio - 1):+.2f} %"))
    return out


def dividing_pays(runs: list[dict], family: str, fov: float) -> str:
    """From which size the divided plan pays, in words (module docstring).

    Examples
    --------
    >>> runs = [normalise(r) for r in (
    ...     {"family": "A", "n": 100, "fov": 60.0, "regime": "faithful", "seconds": 10.0},
    ...     {"family": "A", "n": 100, "fov": 60.0, "regime": "scalable", "seconds": 20.0},
    ...     {"family": "A", "n": 200, "fov": 60.0, "regime": "faithful", "not_run": "x"},
    ...     {"family": "A", "n": 200, "fov": 60.0, "regime": "scalable", "seconds": 50.0})]
    >>> dividing_pays(runs, "A", 60.0)
    'from N = 200 (the faithful pipeline: x)'
    """
    sizes = sorted({r["n"] for r in runs if r["family"] == family and r["fov"] == fov
                    and r.get("n") is not None})
    for n in sizes:
        s = _find(runs, family, n, fov, "scalable")
        f = _find(runs, family, n, fov, "faithful")
        if s is None or not _done(s):
            continue
        if f is None or not _done(f):
            return f"from N = {n} (the faithful pipeline: {_state(f)})"
        if s["seconds"] < f["seconds"]:
            return (f"from N = {n} (scalable {s['seconds']:.0f} s, faithful "
                    f"{f['seconds']:.0f} s)")
    return "not within the sizes run"


def _cell(r: dict | None, key: str, fmt: str) -> str:
    if r is None or not _done(r) or r.get(key) is None:
        return ""
    return format(r[key], fmt)


def _family_table(runs: list[dict], family: str) -> list[str]:
    lines = ["| N | cells | FOV | faithful s | GiB | cost | table points | scalable s | GiB | "
             "cost | peak table points | zones | cost ratio | time ratio |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    keys = sorted({(r["fov"], r.get("n") or 0) for r in runs if r["family"] == family})
    for fov, n in keys:
        f = _find(runs, family, n or None, fov, "faithful")
        s = _find(runs, family, n or None, fov, "scalable")
        any_r = f or s
        # a run stopped before it reported its map (the surface model) has no size
        shape = (any_r.get("rows"), any_r.get("cols"))
        label = str(n) if n else (f"{shape[0]} x {shape[1]}" if shape[0] else "(not reported)")
        cells = any_r.get("cells")
        ratio = time_ratio = ""
        if f is not None and s is not None and _done(f) and _done(s) and f["cost"]:
            ratio = f"{s['cost'] / f['cost']:.3f}"
            time_ratio = f"{s['seconds'] / f['seconds']:.2f}"
        faithful = ([_state(f), "", "", ""] if f is None or not _done(f) else
                    [_cell(f, "seconds", ".1f"), _cell(f, "peak_gib", ".2f"),
                     _cell(f, "cost", ".1f"), _cell(f, "table_points", ".0f")])
        scalable = ([_state(s), "", "", "", ""] if s is None or not _done(s) else
                    [_cell(s, "seconds", ".1f"), _cell(s, "peak_gib", ".2f"),
                     _cell(s, "cost", ".1f"), _cell(s, "table_points", ".0f"),
                     _cell(s, "zones", ".0f")])
        row = [label, "" if cells is None else str(cells), f"{fov:g}", *faithful, *scalable,
               ratio, time_ratio]
        lines.append("| " + " | ".join(row) + " |")
    return lines


def _growth(runs: list[dict], family: str, regime: str, fov: float) -> str | None:
    done = [r for r in runs if (r["family"], r["regime"], r["fov"]) == (family, regime, fov)
            and _done(r) and r.get("cells")]
    t = fit_growth([r["cells"] for r in done], [r["seconds"] for r in done])
    m = fit_growth([r["cells"] for r in done], [r["peak_gib"] for r in done])
    if t is None:
        return None
    return (f"- {family}, {regime}, {fov:g} deg: time ~ cells^{t[1]:.2f}, "
            f"memory ~ cells^{m[1]:.2f} ({len(done)} sizes)")


_TITLES = {"A": "Tiles of map A", "city": "Generated city (seed 0, 2 m cells)",
           "dsm": "Real surface model (AHN, 1 m cells)"}


def render(data: dict, predict=(200, 400), *, per_pair: int | None = None) -> str:
    """``scale.md`` from the stored figures (``scale.json``'s content)."""
    runs = [normalise(r) for r in data["runs"]]
    per_pair = table_bytes_per_pair() if per_pair is None else per_pair
    lines = ["# Scale: the whole map (faithful) against the divided plan (scalable)", "",
             "Written by `studies/scale.py` (`make bench-scale`). Faithful: Merge 2 over the "
             "map's two zones; scalable: `plan_scalable` with n_jobs = 2, its peak memory the "
             "parent's plus two workers'. Cost ratio and time ratio: scalable / faithful.", "",
             "![Wall time against cells, log-log](scale.png)", ""]
    fovs = sorted({r["fov"] for r in runs})
    for family in FAMILIES:
        if not any(r["family"] == family for r in runs):
            continue
        lines += [f"## {_TITLES[family]}", "", *_family_table(runs, family), ""]
        pays = [f"- {fov:g} deg: {dividing_pays(runs, family, fov)}" for fov in fovs
                if any(r["family"] == family and r["fov"] == fov for r in runs)]
        if family != "dsm":
            lines += ["Dividing pays:", "", *pays, ""]
    growth = [g for family in FAMILIES for regime in ("faithful", "scalable") for fov in fovs
              if (g := _growth(runs, family, regime, fov))]
    if growth:
        lines += ["## Growth", "", "Fitted on the sizes that finished:", "", *growth, ""]
    predicted = [line.replace("- N = ", f"- {family}, N = ", 1)
                 for family in ("A", "city") for fov in fovs
                 for line in _predictions(runs, fov, predict, per_pair=per_pair, family=family)]
    if predicted:
        lines += ["Faithful, predicted from those fits for sizes that did not finish "
                  f"(the former goal: under {GOAL_SECONDS:g} s and {GOAL_GIB:g} GiB):", "",
                  *predicted, ""]
    lines += ["## Targets (issue 24)", "", "| target | verdict |", "|---|---|",
              *[f"| {name} | {verdict} |" for name, verdict in targets(runs)], ""]
    machines = sorted({r["machine"] for r in runs if "machine" in r})
    lines += [f"Machine: {'; '.join(machines) or 'unknown'}."]
    return "\n".join(lines) + "\n"


def chart(runs: list[dict], path: Path) -> Path:
    """``scale.png``: wall time against cells, log-log, a line per (family, regime, FOV)."""
    from matplotlib.figure import Figure

    from dicpp.report.charts import CHART_SIZE, save_figure

    runs = [normalise(r) for r in runs]
    fig = Figure(figsize=CHART_SIZE)
    ax = fig.add_subplot()
    marker = {"A": "o", "city": "s", "dsm": "^"}
    colour = {60.0: "tab:blue", 85.0: "tab:orange"}
    for family in FAMILIES:
        for regime in ("faithful", "scalable"):
            for fov in sorted({r["fov"] for r in runs}):
                done = sorted((r["cells"], r["seconds"]) for r in runs if _done(r)
                              and (r["family"], r["regime"], r["fov"]) == (family, regime, fov))
                if not done:
                    continue
                x, y = zip(*done, strict=True)
                ax.plot(x, y, marker=marker[family], color=colour.get(fov, "0.3"),
                        linestyle="-" if regime == "faithful" else "--",
                        label=f"{family} {regime} {fov:g} deg")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cells")
    ax.set_ylabel("wall time, s")
    ax.grid(True, which="both", alpha=0.3)
    if ax.lines:
        ax.legend(fontsize=7, ncol=2)
    fig.subplots_adjust(left=0.1, right=0.97, top=0.96, bottom=0.12)
    return save_figure(fig, path, dpi=100)


def _key(r: dict) -> tuple:
    return (r["family"], r.get("n"), r["fov"], r["regime"])


def _earlier_runs() -> list[dict]:
    path = OUT / "scale.json"
    if not path.exists():
        return []
    stored = json.loads(path.read_text())
    cores, cpu = stored.get("machine", [None, None])
    named = "unknown machine" if cpu is None else f"{cpu}, {cores} cores"
    # runs from before each run named its machine: the file's one machine
    return [normalise({"machine": named, **r}) for r in stored["runs"]]


def main(argv=None) -> int:
    from dicpp._atomic import write_text_atomic
    from dicpp.campaign.provenance import machine

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--families", nargs="*", choices=FAMILIES, default=list(FAMILIES))
    p.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    p.add_argument("--fovs", type=float, nargs="+", default=[60.0, 85.0])
    p.add_argument("--dsm-fovs", type=float, nargs="+", default=[60.0])
    p.add_argument("--regimes", nargs="+", choices=("faithful", "scalable"),
                   default=["faithful", "scalable"])
    p.add_argument("--timeout", type=float, default=1200.0, help="faithful runs, seconds")
    p.add_argument("--scalable-timeout", type=float, default=2400.0)
    p.add_argument("--budget", type=float, default=900.0,
                   help="run the faithful pipeline only where predicted within this")
    p.add_argument("--faithful-max", type=int, default=150,
                   help="largest faithful size while no fit exists")
    p.add_argument("--predict", type=int, nargs="*", default=[200, 400],
                   help="faithful sizes to predict from the fits when they did not finish")
    p.add_argument("--keep", action="store_true",
                   help="keep the runs already in results/bench/scale.json, run the others")
    args = p.parse_args(argv)
    results = _earlier_runs() if args.keep else []
    cores, cpu = machine()
    here = f"{cpu}, {cores} cores"

    def add(r: dict) -> None:
        r = normalise({**r, "machine": here})
        print(json.dumps(r), flush=True)
        results.append(r)
        save()

    def save() -> None:
        # after every run: a study stopped half-way keeps what it measured
        if args.keep:
            # runs another --keep invocation stored meanwhile are kept too (ours win a tie)
            ours = {_key(r) for r in results}
            results.extend(r for r in _earlier_runs() if _key(r) not in ours)
        results.sort(key=lambda r: (FAMILIES.index(r["family"]), r["fov"], r.get("n") or 0,
                                    r["regime"]))
        OUT.mkdir(parents=True, exist_ok=True)
        write_text_atomic(OUT / "scale.json", json.dumps({"runs": results}, indent=2))

    for family in args.families:
        fovs = args.dsm_fovs if family == "dsm" else args.fovs
        sizes = [None] if family == "dsm" else sorted(args.sizes)
        for fov in fovs:
            for n in sizes:
                for regime in args.regimes:
                    if regime == "faithful" and family == "dsm":
                        continue  # one size: nothing to fit, and it is the scalable target
                    if _find(results, family, n, fov, regime) is not None:
                        continue
                    if regime == "faithful":
                        done = _finished(results, fov, family)
                        below = any("stopped" in r and r["n"] < n for r in results
                                    if (r["family"], r["fov"], r["regime"])
                                    == (family, fov, "faithful"))
                        why = faithful_decision(done, n, below, budget=args.budget,
                                                max_unfitted=args.faithful_max)
                        if why is not None:
                            add({"family": family, "n": n, "fov": fov, "regime": regime,
                                 "rows": n, "cols": n, "not_run": why})
                            continue
                    timeout = args.timeout if regime == "faithful" else args.scalable_timeout
                    add(run_one(family, n, fov, regime, timeout))
    # the runs first: a failure in the report loses no run, and a report is never newer
    # than the runs it was made from
    save()
    text = render({"runs": results}, args.predict)
    write_text_atomic(OUT / "scale.md", text)
    chart(results, OUT / "scale.png")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
