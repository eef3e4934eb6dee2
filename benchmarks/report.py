"""The Markdown report of `make bench` (results/bench/README.md) from its figures.

`render` takes the dict that ``python -m benchmarks`` also writes to bench.json, so the
report can be re-rendered from the JSON: ``python -m benchmarks.report
results/bench/bench.json``.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

from .solvers import REPEAT_UNDER

__all__ = ["gap_pct", "render"]


def gap_pct(cost: float, reference: float) -> float:
    """Excess of ``cost`` over ``reference``, in percent.

    Examples
    --------
    >>> round(gap_pct(101.0, 100.0), 6)
    1.0
    """
    return 100.0 * (cost / reference - 1.0)


def _ms(s: float) -> str:
    return f"{s * 1000:.1f} ms" if s < 1 else f"{s:.2f} s"


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def _machine(m: dict) -> list[str]:
    libs = ", ".join(f"{k} {v}" for k, v in m["libraries"].items())
    ram = f"{m['ram_gib']:.1f} GiB RAM" if m.get("ram_gib") else "RAM unknown"
    load = ", ".join(f"{v:.2f}" for v in m["load_before"])
    after = ", ".join(f"{v:.2f}" for v in m.get("load_after", []))
    return [
        f"Machine: {m['cpu']}, {m['cores']} cores, {ram}; Python {m['python']} "
        f"({m['platform']}), numba on {m['numba_threads']} threads "
        f"({m.get('numba_threading_layer', 'unknown')} threading layer).",
        f"Libraries: {libs}.",
        f"dicpp {m['dicpp_version']} at {m['git_rev'] or 'unknown revision'} "
        f"(source hash {m['source_hash']}); run {m['date']}; load average (1, 5, 15 min) "
        f"{load} before, {after} after.",
    ]


def _literal(rows: list[dict]) -> list[str]:
    out = [
        "## 1. The literal thesis procedure against dicpp's",
        "",
        "Merge 2 over every pair of levels; same coverage sets (computed once, not timed "
        "here), same seed. *Literal*: per pair, Art Gallery, Theta* and one TSP for each "
        "zone tour, then Merge 2 with every distance asked of Theta* inside its loops "
        "(a search from a point the first time the merge needs it, kept for that merge "
        "only). *dicpp*: `plan_configuration` (one Theta* table, one TSP per zone tour, "
        "merges on the table). Times are wall seconds, medians of the runs shown.",
        "",
        "*dicpp, warm cache*: a re-run reading the zone stage from the campaign's stage "
        "cache (`StageCache.zone_stage`), then the merges.",
        "",
        "| configuration | pairs | literal | dicpp | ratio | dicpp, warm cache (ratio) "
        "| Theta* searches (literal / dicpp) | TSP solves | distances looked up "
        "| costs agree (max abs diff) | best cost |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|",
    ]
    for r in rows:
        ok = r["same_feasible"] and r["cost_max_rel_diff"] < 1e-9 and r["warm_cache_same_costs"]
        agree = "yes" if ok else "**no**"
        out.append(
            f"| {r['env']} {r['alpha_deg']:g} deg, {r['merge']} | {r['pairs']} "
            f"| {r['literal_seconds']:.2f} s ({_runs(r['literal_runs'])}) "
            f"| {r['dicpp_seconds']:.2f} s ({_runs(r['dicpp_runs'])}) | {r['ratio']:.1f}x "
            f"| {r['warm_cache_seconds']:.3f} s ({r['warm_ratio']:.0f}x) "
            f"| {r['literal_searches']} / {r['dicpp_table_rows']} "
            f"| {r['literal_tsp_solves']} / {r['dicpp_tsp_solves']} | {r['literal_lookups']:,} "
            f"| {agree} ({r['cost_max_abs_diff']:.1e}) | {r['best_dicpp']:.4f} |"
        )
    for r in rows:
        est = r["literal_lookups"] * r["search_seconds"]
        out += ["", f"One single-source Theta* search on {r['env']} takes "
                f"{_ms(r['search_seconds'])} (median): had every looked-up distance run its "
                f"own search, as the pseudo-code's `Theta*(c_i, c'_j)` reads, the merges alone "
                f"would have run {r['literal_lookups']:,} searches, about {est:.0f} s "
                "(an estimate from the counts, not run; a goal-directed search stops "
                "earlier than a whole-map one)."]
    return out


def _gap(cell: dict, ref: float, kind: str) -> str:
    if "skipped" in cell:
        return "skipped"
    g = gap_pct(cell["cost"], ref)
    return f"{'≤ ' if kind == 'lower bound' else ''}{g:.2f}"


def _tsp_rows(rows: list[dict]) -> list[str]:
    out = [
        "| instance | n | reference | heuristic s | gap % | certified s | gap % "
        "| OR-Tools gap % @heur | LKH gap % @heur (s, runs) | OR-Tools gap % @certified "
        "| LKH gap % @certified (s, runs) |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        ref, kind = r["reference"], r["reference_kind"]
        cells = [f"{r['name']}", str(r["n"]), f"{ref:.4f} ({kind})"]
        for m in ("heuristic", "certified"):
            mark = "" if r[m]["repeatable"] else "*"
            cells += [f"{r[m]['seconds']:.3f}{mark}", _gap(r[m], ref, kind)]
        for b in ("at_heuristic", "at_certified"):
            lkh = r[b]["lkh"]
            extra = "" if "skipped" in lkh else f" ({lkh['seconds']:.3f}, {lkh['runs']})"
            cells += [_gap(r[b]["ortools"], ref, kind), _gap(lkh, ref, kind) + extra]
        out.append("| " + " | ".join(cells) + " |")
    return out


def _tsp_summary(rows: list[dict], label: str) -> str:
    def med(get):
        vals = [get(r) for r in rows]
        vals = [v for v in vals if v is not None]
        return statistics.median(vals) if vals else float("nan")

    def g(r, *path):
        cell = r
        for p in path:
            cell = cell[p]
        return None if "skipped" in cell else gap_pct(cell["cost"], r["reference"])

    hits = sum(abs(gap_pct(r["heuristic"]["cost"], r["reference"])) < 1e-9 for r in rows)
    return (
        f"{label} ({len(rows)} instances): median excess over the reference, heuristic "
        f"{med(lambda r: g(r, 'heuristic')):.3f} %, "
        f"certified {med(lambda r: g(r, 'certified')):.3f} %, "
        f"OR-Tools at the heuristic's time {med(lambda r: g(r, 'at_heuristic', 'ortools')):.3f} "
        f"%, LKH {med(lambda r: g(r, 'at_heuristic', 'lkh')):.3f} %; the heuristic met the "
        f"reference on {hits}."
    )


def _tsp(data: dict, repeats: int) -> list[str]:
    out = [
        "## 2. dicpp's TSP against OR-Tools and LKH",
        "",
        f"dicpp `solve_tsp(method=\"heuristic\")` and `\"certified\"` (median wall times of "
        f"{_runs(repeats)}, 1 run when the first takes over {REPEAT_UNDER:g} s; a dicpp `*` "
        "marks a tour that differed between runs); OR-Tools "
        "routing with guided local search, time limit = dicpp's measured time (`@heur`: the "
        "heuristic's, `@certified`: certified's); LKH (elkai) with as many runs as fit in the same "
        "time, measured from one run (at least one: its own time is shown). External solvers "
        "get the matrix scaled to integers (campaign: x1000, TSPLIB: already integer); "
        "every tour is costed on the original matrix. Gap % = excess over the reference: "
        "the published optimum (TSPLIB), dicpp certified's proven optimum, or (≤) its certified "
        "lower bound.",
        "",
    ]
    for kind, label in (("campaign", "Campaign union instances"), ("tsplib", "TSPLIB")):
        rows = data.get(kind, [])
        if rows:
            out += [f"### {label}", "", _tsp_summary(rows, label), "", *_tsp_rows(rows), ""]
    return out


def _grid(
    theta: list[dict], sensing: list[dict], lists: list[dict], words: list[dict] | None = None
) -> list[str]:
    words = words or []
    out = [
        "## 3. Theta* against scipy's 26-connected Dijkstra",
        "",
        "`scipy.sparse.csgraph.dijkstra` on the graph of the free voxels with exactly the "
        "moves of dicpp's move masks (Euclidean edge lengths), from the same sources as "
        "`theta_star`; per-source median wall times; lengths compared on every reached voxel.",
        "",
        "| map | free voxels | edges | sources | graph build | Theta* per source "
        "| Dijkstra per source | Dijkstra / Theta* time | Dijkstra longer by (mean, max) "
        "| Theta* never longer |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for r in theta:
        out.append(
            f"| {r['map']} {'x'.join(map(str, r['shape']))} | {r['free_voxels']:,} "
            f"| {r['edges']:,} | {r['sources']} | {_ms(r['graph_seconds'])} "
            f"| {_ms(r['theta_seconds'])} | {_ms(r['dijkstra_seconds'])} "
            f"| {r['dijkstra_seconds'] / r['theta_seconds']:.2f} "
            f"| {100 * r['dijkstra_excess_mean']:.2f} %, {100 * r['dijkstra_excess_max']:.2f} % "
            f"| {'yes' if r['theta_never_longer'] else '**no**'} "
            f"(max Theta* - Dijkstra {r['theta_minus_dijkstra_max']:.1e}) |"
        )
    out += [
        "", "## 4. The compiled sensing kernel against its reference", "",
        "| map | alpha | levels | pairs seen | kernel | reference | ratio | same matrix |",
        "|---|---:|---|---:|---:|---:|---:|---|",
    ]
    for r in sensing:
        out.append(
            f"| {r['map']} | {r['alpha_deg']:g} deg | {r['levels']} | {r['rays_seen']:,} "
            f"| {_ms(r['kernel_seconds'])} | {_ms(r['reference_seconds'])} "
            f"| {r['reference_seconds'] / r['kernel_seconds']:.0f}x "
            f"| {'yes' if r['equal'] else '**no**'} |"
        )
    if lists:
        out += [
            "", "Rays from per-offset test lists against one walk per ray (the former "
            "kernel), every level, medians of alternating runs in one process:", "",
            "| map | alpha | pairs seen | one walk per ray | test lists | speed-up "
            "| same CSR |",
            "|---|---:|---:|---:|---:|---:|---|",
        ]  # fmt: skip
    for r in lists:
        out.append(
            f"| {r['map']} {'x'.join(map(str, r['shape']))} | {r['alpha_deg']:g} deg "
            f"| {r['pairs_seen']:,} | {_ms(r['walk_seconds'])} | {_ms(r['lists_seconds'])} "
            f"| {r['walk_seconds'] / r['lists_seconds']:.1f}x "
            f"| {'yes' if r['equal'] else '**no**'} |"
        )
    if words:
        out += [
            "", "The test lists one viewpoint at a time (the kernel before) against 64 "
            "viewpoints of a row word at once (`coverage`'s kernel), every level, medians "
            "of alternating runs in one process:", "",
            "| map | occupied ground | alpha | pairs seen | one at a time | 64 at once "
            "| speed-up | same CSR |",
            "|---|---:|---:|---:|---:|---:|---:|---|",
        ]  # fmt: skip
    for r in words:
        out.append(
            f"| {r['map']} {'x'.join(map(str, r['shape']))} | {100 * r['occupied_ground']:.0f} % "
            f"| {r['alpha_deg']:g} deg | {r['pairs_seen']:,} | {_ms(r['lists_seconds'])} "
            f"| {_ms(r['words_seconds'])} | {r['lists_seconds'] / r['words_seconds']:.1f}x "
            f"| {'yes' if r['equal'] else '**no**'} |"
        )
    return out


def _sections(data: dict) -> str:
    parts = [f"{k} {v:.0f} s" for k, v in data.get("section_seconds", {}).items()]
    return f" ({', '.join(parts)})" if parts else ""


def render(data: dict) -> str:
    """The whole report (Markdown) from the figures of one run."""
    out = ["# dicpp side-by-side benchmark (`make bench`)", "", *_machine(data["machine"]),
           f"Total benchmark time {data['seconds']:.0f} s{_sections(data)} (one run; every "
           "figure below comes from it, `bench.json` holds them all).", ""]  # fmt: skip
    if "literal" in data:
        out += [*_literal(data["literal"]), ""]
    if "tsp" in data:
        # the runs asked for (bench.json keeps the arguments as text); 3 is the default
        out += _tsp(data["tsp"], int(data.get("args", {}).get("repeats", 3)))
    if "thetastar" in data:
        out += [*_grid(data["thetastar"], data["sensing"], data.get("sensing_lists", []),
                       data.get("sensing_words", [])), ""]
    return "\n".join(out)


if __name__ == "__main__":
    # the page as written, byte for byte (render ends its last line): `> README.md` redoes it
    sys.stdout.write(render(json.loads(Path(sys.argv[1]).read_text())))
