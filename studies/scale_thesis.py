"""The scalable regime on the thesis's own maps, against the faithful whole map and Merge 2.

    python studies/scale_thesis.py        # A, B, C at 60 and 85 deg, about two minutes

For each thesis map and angle, `dicpp.planning.scalable.plan_scalable` (default zone
size, n_jobs = 2) plans the map, its tour validated on the whole map; the faithful
figures are read from the committed rows of the thesis campaign (``results/raw/thesis``,
the faithful regime's): the best whole-map tour ("CPP on the entire map") and the best
Merge 2 tour. The issue's quality target is the scalable tour within 3 % of the faithful
whole-map tour. Writes ``results/bench/scale_thesis.json`` and ``scale_thesis.md``; the
seconds are wall seconds of this machine (named in the page), the costs a function of
the code alone.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "bench"
RAW = ROOT / "results" / "raw" / "thesis"

#: The issue's quality target: scalable cost / faithful whole-map cost at most this.
TARGET = 1.03


def faithful_best(env: str, fov: float, method: str) -> float:
    """The cheapest ok row of the committed thesis job ``env-fov<fov>-<method>``."""
    from dicpp.io.results import read_rows

    rows = read_rows(RAW / f"{env}-fov{fov:g}-{method}" / "rows.parquet")
    return float(rows.loc[rows["status"] == "ok", "cost"].min())


def measure(env_name: str, fov: float) -> dict:
    """One scalable plan of a thesis map, beside the faithful figures."""
    from dicpp.planning.scalable import plan_scalable
    from dicpp.world.builtin import load_builtin

    t0 = time.perf_counter()
    res = plan_scalable(load_builtin(env_name), fov, n_jobs=2)
    return {"env": env_name, "fov": fov, "scalable": res.cost,
            "seconds": time.perf_counter() - t0, "zones": len(res.zones),
            "levels": [int(z.level) for z in res.zone_plans], "work": dict(res.work),
            "whole_map": faithful_best(env_name, fov, "whole_map"),
            "merge2": faithful_best(env_name, fov, "merge2")}  # fmt: skip


def render(data: dict) -> str:
    """``scale_thesis.md`` from the stored figures."""
    lines = ["# The scalable regime on the thesis maps", "",
             "Written by `studies/scale_thesis.py` (`make bench-scale`). Scalable: "
             "`plan_scalable` at its default zone size (each map keeps its own division), "
             "validated on the whole map. Faithful: the best rows of the committed thesis "
             "campaign (`results/raw/thesis`). Costs in cells; ratio = scalable / faithful "
             f"whole map; the issue's target is at most {TARGET:g}.", "",
             "| map | FOV | zones (levels) | scalable | faithful whole map | ratio | "
             "faithful Merge 2 | scalable s | verdict |",
             "|---|---:|---|---:|---:|---:|---:|---:|---|"]
    for r in data["runs"]:
        ratio = r["scalable"] / r["whole_map"]
        miss = 100 * (ratio - TARGET)
        verdict = "within 3 %" if ratio <= TARGET else f"misses by {miss:.1f} points"
        levels = ",".join(str(v) for v in r["levels"])
        lines.append(f"| {r['env']} | {r['fov']:g} | {r['zones']} ({levels}) | "
                     f"{r['scalable']:.1f} | {r['whole_map']:.1f} | {ratio:.3f} | "
                     f"{r['merge2']:.1f} | {r['seconds']:.1f} | {verdict} |")
    lines += ["", f"Machine: {data['machine']}."]
    return "\n".join(lines) + "\n"


def main() -> int:
    sys.path.insert(0, str(ROOT))
    from dicpp._atomic import write_text_atomic
    from dicpp.campaign.provenance import machine

    cores, cpu = machine()
    runs = []
    for env_name in ("A", "B", "C"):
        for fov in (60.0, 85.0):
            runs.append(measure(env_name, fov))
            print(json.dumps(runs[-1]), flush=True)
    data = {"machine": f"{cpu}, {cores} cores", "runs": runs}
    OUT.mkdir(parents=True, exist_ok=True)
    write_text_atomic(OUT / "scale_thesis.json", json.dumps(data, indent=2) + "\n")
    text = render(data)
    write_text_atomic(OUT / "scale_thesis.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
