"""Two revisions of dicpp side by side: the kernels' time, and whether their answers match.

    python studies/revisions.py 946f35a              # that commit against the work tree
    python studies/revisions.py 946f35a c956a2f --repeats 5

Each revision other than the work tree is checked out with ``git worktree add --detach``
into a temporary folder (removed afterwards) and imported from there by a child process
of this virtual environment, so both run the same libraries on the same machine, one
after the other, ``--repeats`` times interleaved. Each child measures, for its revision:

- the Theta* table kernel (`theta_star_rows`) from ``--sources`` random free voxels to
  every free voxel, on A, B, C and the 100 x 100 tiled map A
  (`dicpp.world.generate.scaled_map`);
- the coverage sets of every level at 85 deg on A and B (`dicpp.geometry.coverage`);
- the Held–Karp 1-tree (`one_tree`) on a random 500-point matrix.

It also stores what they computed (distances, parents, coverage sets, 1-tree values);
the report says whether the two revisions computed the same, bit for bit. Medians of the
repeats; the first call of each kernel (its compilation or cache load) is not timed.
Writes ``results/bench/revisions.md`` and ``revisions.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"


def _measure(root: str, out: str, sources: int) -> None:
    """The child: import dicpp from ``root``, time its kernels, save what they computed."""
    # dicpp from the revision's tree; the scaled map from this checkout's generator,
    # loaded by its path (an older revision may not have it), so both revisions plan
    # the same map
    sys.path.insert(0, root)
    import importlib.util

    import numba

    spec = importlib.util.spec_from_file_location(
        "_this_checkout_generate", ROOT / "dicpp" / "world" / "generate.py")
    generate = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generate)
    scaled_map = generate.scaled_map

    from dicpp.geometry import _theta_kernels as tk
    from dicpp.geometry import coverage
    from dicpp.geometry.grid import voxel_grid
    from dicpp.tsp._kernels import one_tree
    from dicpp.world import load_builtin

    _check_imported_from(root)
    seconds: dict[str, float] = {"threads": float(numba.get_num_threads())}
    saved: dict[str, np.ndarray] = {}
    maps = [(name, load_builtin(name)) for name in "ABC"] + [("A100", scaled_map(100))]
    for name, env in maps:
        grid = voxel_grid(env)
        free = np.flatnonzero(grid.moves.reshape(-1) != 0)
        src = np.random.default_rng(1).choice(free, sources, replace=False)
        need = np.ones((sources, len(free)), bool)
        args = (grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves, grid.z, tk.OFFSETS)
        tk.theta_star_rows(*args, src[:2], free, need[:2])
        t0 = time.perf_counter()
        dist, parents, _ = tk.theta_star_rows(*args, src, free, need)
        seconds[f"theta_star {name}"] = time.perf_counter() - t0
        saved[f"theta_d {name}"], saved[f"theta_p {name}"] = dist, parents
    for name, env in maps[:2]:
        coverage(env, env.n_levels - 1, 85.0)
        t0 = time.perf_counter()
        covs = [coverage(env, k, 85.0) for k in range(1, env.n_levels)]
        seconds[f"coverage 85 {name}"] = time.perf_counter() - t0
        for c in covs:
            saved[f"coverage {name} {c.level}"] = c.matrix.indices
            saved[f"coverage rows {name} {c.level}"] = c.matrix.indptr
    rng = np.random.default_rng(2)
    pts = rng.random((500, 2)) * 100
    D = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    pi = rng.normal(0, 1, 500)
    one_tree(D, pi)
    t0 = time.perf_counter()
    for _ in range(200):
        value, degree = one_tree(D, pi)
    seconds["one_tree n=500 (200 calls)"] = time.perf_counter() - t0
    saved["one_tree"] = np.concatenate([[value], degree])
    _check_imported_from(root)
    np.savez(out, **saved)
    Path(out).with_suffix(".json").write_text(json.dumps(seconds))


def _check_imported_from(root: str) -> None:
    """Refuse to measure a mix: the editable install would serve a module the revision
    lacks from the work tree instead of failing."""
    base = Path(root).resolve()
    for name, module in list(sys.modules.items()):
        if name == "dicpp" or name.startswith("dicpp."):
            path = getattr(module, "__file__", None)
            if path and base not in Path(path).resolve().parents:
                raise SystemExit(f"revisions: {name} was imported from {path}, not from {root}")


def _run(root: Path, out: Path, sources: int) -> dict[str, float]:
    cmd = [sys.executable, __file__, "--child", str(root), str(out), "--sources", str(sources)]
    subprocess.run(cmd, check=True)
    return json.loads(out.with_suffix(".json").read_text())


def _same(a: Path, b: Path) -> bool:
    x, y = np.load(a), np.load(b)
    return sorted(x) == sorted(y) and all(np.array_equal(x[k], y[k]) for k in x)


def _git(*args: str, check: bool = True) -> str:
    """git's output in this repository; its errors go to the terminal as they are."""
    return subprocess.run(["git", "-C", str(ROOT), *args], check=check,
                          stdout=subprocess.PIPE, text=True).stdout.strip()


def _short(rev: str | None) -> str:
    """The revision's short hash; the work tree as its commit, with + when it has edits."""
    name = _git("rev-parse", "--short=7", rev or "HEAD")
    if rev:
        return name
    edited = _git("status", "--porcelain", "--untracked-files=no")
    return f"work tree ({name}{'+' if edited else ''})"


def _report(names, medians, same, runs, sources, machine) -> str:
    old, new = names
    threads = int(medians[0].get("threads", 0))
    lines = [f"# Revisions side by side: {old} against {new}", "",
             f"Machine: {machine}. Medians of {runs} interleaved runs each; Theta* from "
             f"{sources} sources to every free voxel (numba on {threads} threads).", "",
             f"| kernel | {old} s | {new} s | ratio |", "|---|---:|---:|---:|"]
    for key in medians[0]:
        if key == "threads":
            continue
        a, b = medians[0][key], medians[1][key]
        lines.append(f"| {key} | {a:.3f} | {b:.3f} | {a / b:.2f}x |")
    verdict = "the same, bit for bit" if same else "NOT the same"
    lines += ["", f"What the kernels computed (distances, parents, coverage sets, 1-trees): "
              f"{verdict}."]
    return "\n".join(lines) + "\n"


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("old", nargs="?", help="a git revision")
    p.add_argument("new", nargs="?", help="a git revision (default: the work tree)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--sources", type=int, default=120)
    p.add_argument("--child", nargs=2, metavar=("ROOT", "OUT"), help=argparse.SUPPRESS)
    return p


def main(argv=None) -> int:
    p = parser()
    args = p.parse_args(argv)
    if args.child:
        _measure(*args.child, args.sources)
        return 0
    if args.old is None:
        p.error("the revision to compare (old) is required")
    from dicpp._atomic import write_text_atomic
    from dicpp.campaign.provenance import machine

    with tempfile.TemporaryDirectory(prefix="dicpp-revisions-") as tmp:
        tmp = Path(tmp)
        roots = []
        try:
            for k, rev in enumerate((args.old, args.new)):
                if rev is None:
                    roots.append(ROOT)
                    continue
                tree = tmp / f"tree{k}"
                _git("worktree", "add", "--detach", "--quiet", str(tree), rev)
                roots.append(tree)
            times: list[list[dict]] = [[], []]
            for r in range(args.repeats):
                for k, root in enumerate(roots):
                    times[k].append(_run(root, tmp / f"out{k}.npz", args.sources))
                    print(f"run {r + 1}/{args.repeats}, revision {k + 1}: {times[k][-1]}",
                          flush=True)
            same = _same(tmp / "out0.npz", tmp / "out1.npz")
        finally:
            for root in roots:
                if root != ROOT:
                    _git("worktree", "remove", "--force", str(root), check=False)
    medians = [{key: statistics.median(t[key] for t in ts) for key in ts[0]} for ts in times]
    names = [_short(args.old), _short(args.new)]
    cores, cpu = machine()
    text = _report(names, medians, same, args.repeats, args.sources, f"{cpu}, {cores} cores")
    OUT.mkdir(parents=True, exist_ok=True)
    # the runs first, so that the report is never newer than the numbers it was made from
    write_text_atomic(OUT / "revisions.json", json.dumps(
        {"revisions": names, "machine": [cores, cpu], "medians": medians, "same": same,
         "runs": times}, indent=2))
    write_text_atomic(OUT / "revisions.md", text)
    print(text)
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
