"""The `make bench` suite (benchmarks/) and the studies' core functions on tiny inputs.

Non-timing outputs only: what the benchmark compares must be right, however long it took.
"""

from __future__ import annotations

import doctest
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from benchmarks import __main__ as bench
from benchmarks import grid as bench_grid
from benchmarks import instances as bench_instances
from benchmarks import literal as bench_literal
from benchmarks import report as bench_report
from benchmarks import solvers as bench_solvers
from benchmarks import tsp as bench_tsp
from dicpp.geometry.sensing import coverage
from dicpp.planning import PlanOptions, plan_configuration
from dicpp.tsp import brute_force_tsp, tour_cost
from dicpp.world import Division, Environment, Zone
from studies import agp_gap, revisions, scale


@pytest.mark.parametrize("module", [bench, bench_grid, bench_instances, bench_literal,
                                    bench_report, bench_solvers, scale])  # fmt: skip
def test_doctests(module):
    res = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0 and res.attempted > 0


# -- TSPLIB ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(bench_instances.TSPLIB_OPTIMA))
def test_tsplib_optimal_tours_have_the_published_lengths(name):
    _, D = bench_instances.read_tsplib(bench_instances.TSPLIB_DIR / f"{name}.tsp")
    tour = bench_instances.read_tour(bench_instances.TSPLIB_DIR / f"{name}.opt.tour")
    assert sorted(tour.tolist()) == list(range(len(D)))
    assert int(D[tour, np.roll(tour, -1)].sum()) == bench_instances.TSPLIB_OPTIMA[name]


def test_tsplib_reader_rounds_euclidean_distances(tmp_path):
    f = tmp_path / "tri.tsp"
    f.write_text("NAME : tri\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                 "NODE_COORD_SECTION\n1 0 0\n2 3 0\n3 3 4.6\nEOF\n")  # fmt: skip
    name, D = bench_instances.read_tsplib(f)
    # |(3, 0) - (3, 4.6)| = 4.6 -> 5; |(0, 0) - (3, 4.6)| = 5.49... -> 5
    assert name == "tri" and D.tolist() == [[0, 3, 5], [3, 0, 5], [5, 5, 0]]


def test_tsplib_reader_refuses_other_weight_types(tmp_path):
    f = tmp_path / "geo.tsp"
    f.write_text("NAME : g\nTYPE : TSP\nDIMENSION : 1\nEDGE_WEIGHT_TYPE : GEO\n"
                 "NODE_COORD_SECTION\n1 0 0\nEOF\n")  # fmt: skip
    with pytest.raises(ValueError, match="EUC_2D"):
        bench_instances.read_tsplib(f)


def test_spanning_keeps_the_smallest_and_largest():
    insts = [{"name": f"i{n}", "D": np.zeros((n, n))} for n in (9, 4, 7, 5, 12)]
    assert [len(r["D"]) for r in bench_instances.spanning(insts, 3)] == [4, 7, 12]
    assert [len(r["D"]) for r in bench_instances.spanning(insts, 3, max_n=9)] == [4, 7, 9]


def test_campaign_dump_round_trips(tmp_path, monkeypatch):
    inst = [{"name": "A60-h1x2", "D": np.arange(9.0).reshape(3, 3)}]
    monkeypatch.setattr(bench_instances, "union_instances", lambda *a: inst)
    path = tmp_path / "campaign.npz"
    bench_instances.dump_campaign(path, per=3)
    back = bench_instances.campaign_instances(path)
    assert len(back) == 6 and back[0]["name"] == "A60-h1x2"  # 3 envs x 2 FOVs
    assert np.array_equal(back[0]["D"], inst[0]["D"])


# -- section 2: the solver wrappers --------------------------------------------------------


def _tiny(n=7, seed=3):
    P = np.random.default_rng(seed).random((n, 2)) * 10.0
    return np.linalg.norm(P[:, None] - P[None], axis=-1)


def _is_permutation_from_zero(order, n):
    return order[0] == 0 and sorted(order.tolist()) == list(range(n))


def test_ortools_wrapper_finds_the_brute_force_optimum():
    pytest.importorskip("ortools", reason="ortools not installed (bench extra)")
    D = _tiny()
    order = bench_solvers.ortools_tour(bench_solvers.integer_matrix(D, 1e6), 0.5)
    assert _is_permutation_from_zero(order, len(D))
    assert tour_cost(D, order) == pytest.approx(brute_force_tsp(D)[1], rel=1e-6)


def test_elkai_wrapper_finds_the_brute_force_optimum():
    pytest.importorskip("elkai", reason="elkai not installed (bench extra)")
    D = _tiny()
    order = bench_solvers.elkai_tour(bench_solvers.integer_matrix(D, 1e6), 2)
    assert _is_permutation_from_zero(order, len(D))
    assert tour_cost(D, order) == pytest.approx(brute_force_tsp(D)[1], rel=1e-6)


def test_solver_row_reference_is_the_optimum():
    pytest.importorskip("ortools", reason="ortools not installed (bench extra)")
    pytest.importorskip("elkai", reason="elkai not installed (bench extra)")
    D = _tiny(9, 5)
    row = bench_solvers.solver_row("tiny", D, repeats=1)
    best = brute_force_tsp(D)[1]
    assert row["reference_kind"] == "proven optimum"
    assert row["reference"] == pytest.approx(best)
    for engine in ("heuristic", "certified"):
        assert row[engine]["cost"] == pytest.approx(best) and row[engine]["repeatable"]
    assert row["at_certified"]["lkh"]["cost"] >= best - 1e-9
    assert row["at_certified"]["ortools"]["cost"] >= best - 1e-9


# -- section 3: the Dijkstra graph ---------------------------------------------------------


def test_dijkstra_graph_on_an_empty_grid():
    from scipy.sparse.csgraph import dijkstra

    env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)  # z = 0, 1
    d = dijkstra(bench_grid.dijkstra_graph(env), indices=0).reshape(2, 3, 3)
    assert d[1, 1, 1] == pytest.approx(math.sqrt(3))  # one diagonal move: Euclidean
    assert d[0, 0, 2] == pytest.approx(2.0)  # two straight moves along a row: Euclidean
    assert d[1, 2, 2] == pytest.approx(math.sqrt(3) + math.sqrt(2))  # diagonal, then flat
    assert d[0, 2, 1] == pytest.approx(math.sqrt(2) + 1)  # octile, longer than sqrt(5)


def test_dijkstra_graph_skips_blocked_moves():
    occ = np.zeros((2, 3, 3), bool)
    occ[:, 1, :2] = True  # a wall across rows, open at column 2
    env = Environment(occ, [0, 2], cell_m=2.0)
    G = bench_grid.dijkstra_graph(env)
    assert G[0, 2 * 3 + 0] == 0  # (0,0,0) -> (0,2,0) is no single move, and no edge
    from scipy.sparse.csgraph import dijkstra

    d = dijkstra(G, indices=0).reshape(2, 3, 3)
    assert np.isinf(d[occ]).all()
    # around the wall's end: the moves must not touch the wall's closed boxes
    assert d[0, 2, 0] == pytest.approx(6.0)  # 2 along row 0, 2 down column 2, 2 back


def test_thetastar_row_theta_never_longer():
    occ = np.zeros((3, 8, 8), bool)
    occ[:2, 2:6, 3:5] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0, name="tiny")
    row = bench_grid.thetastar_row(env, n_sources=3, repeats=1)
    assert row["theta_never_longer"] and row["dijkstra_excess_max"] > 0
    assert row["free_voxels"] == int((~occ).sum())


# -- section 4: sensing --------------------------------------------------------------------


def test_sensing_row_equal_and_counts_rays_on_an_empty_map():
    env = Environment(np.zeros((3, 6, 6), bool), [0, 2, 4], cell_m=2.0)
    row = bench_grid.sensing_row(env, 60.0, (1, 2), repeats=1)
    cells = np.argwhere(np.ones((6, 6), bool))
    d2 = ((cells[:, None] - cells[None]) ** 2).sum(-1)
    expect = sum(int((d2 <= (z * math.tan(math.radians(60.0))) ** 2 + 1e-9).sum()) for z in (1, 2))
    assert row["equal"] and row["rays_seen"] == expect


def test_crop_keeps_levels_and_depot():
    env = Environment(np.zeros((2, 5, 6), bool), [0, 3], cell_m=1.5, depot=(1, 1))
    small = bench_grid.crop(env, 3, 4)
    assert small.occ.shape == (2, 3, 4) and small.depot == (1, 1) and small.cell_m == 1.5


# -- section 1: the literal procedure --------------------------------------------------------


def _divided_env():
    occ = np.zeros((3, 4, 8), bool)
    occ[2, 1:3, 5:7] = True  # a roof in the east
    west = np.zeros((4, 8), bool)
    west[:, :4] = True
    div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
    return Environment(occ, [0, 2, 4], cell_m=2.0, division=div)


def test_literal_merge2_matches_brute_force_over_splices():
    env = Environment(np.zeros((2, 3, 5), bool), [0, 2], cell_m=2.0)
    theta = bench_literal.LazyTheta(env)
    depot = (0, 0, 0)
    ext, inner = [(1, 0, 4), (1, 2, 4)], [(1, 0, 2), (1, 2, 2)]

    def cycle(seq):
        s = [depot, *seq, depot]
        return sum(theta.d(a, b) for a, b in itertools.pairwise(s))

    t1, t2 = (cycle(ext), ext), (cycle(inner), inner)
    cost, seq = bench_literal.literal_merge2(t1, t2, depot, theta)
    assert cost == pytest.approx(cycle(seq))
    # every way of splicing either tour's polygon (rotated, either direction) into the other
    best = math.inf
    for e, b in ((ext, inner), (inner, ext)):
        for i in range(len(e) + 1):
            for r in range(len(b)):
                for p in (b[r:] + b[:r], (b[r:] + b[:r])[::-1]):
                    best = min(best, cycle(e[:i] + p + e[i:]))
    assert cost == pytest.approx(best)
    assert theta.searches == 5  # depot and four points, each searched once


def test_literal_configuration_agrees_with_plan_configuration():
    env = _divided_env()
    row = bench_literal.literal_row(env, 70.0, repeats=1)
    assert row["same_feasible"] and row["pairs"] == 4 and row["warm_cache_same_costs"]
    assert row["cost_max_rel_diff"] < 1e-9
    res = plan_configuration(env, 70.0, "merge2", options=PlanOptions(seed=0))
    assert row["best_literal"] == pytest.approx(float(np.nanmin(res.costs)))
    assert row["literal_tsp_solves"] == 2 * row["pairs"] and row["dicpp_tsp_solves"] == 4


def test_report_renders_every_section():
    data = {
        "machine": {"cpu": "cpu", "cores": 2, "ram_gib": 1.0, "python": "3", "platform": "p",
                    "numba_threads": 2, "libraries": {"numpy": "1"}, "dicpp_version": "0",
                    "git_rev": "abc", "source_hash": "h", "load_before": [0, 0, 0],
                    "load_after": [0, 0, 0], "date": "d"},
        "seconds": 1.0,
        "tsp": {"campaign": [], "tsplib": []},
    }  # fmt: skip
    text = bench_report.render(data)
    assert "## 2." in text and "2 cores" in text and "## 1." not in text


def test_report_says_how_many_runs_it_timed():
    data = {"machine": {"cpu": "c", "cores": 1, "ram_gib": None, "python": "3", "platform": "p",
                        "numba_threads": 1, "libraries": {}, "dicpp_version": "0",
                        "git_rev": "", "source_hash": "h", "load_before": [0, 0, 0],
                        "date": "d"},
            "seconds": 1.0, "args": {"repeats": "1"}, "tsp": {"campaign": [], "tsplib": []}}
    assert "median wall times of 1 run, 1 run when" in bench_report.render(data)
    data["args"]["repeats"] = "5"
    assert "median wall times of 5 runs, 1 run when" in bench_report.render(data)


def test_json_keeps_flat_lists_on_one_line():
    data = {"a": [[1.0, None], [2.5, 3]], "b": {"order": np.array([0, 2, 1])}, "c": [], "d": {}}
    text = bench.to_json(data)
    assert json.loads(text) == {"a": [[1.0, None], [2.5, 3]], "b": {"order": [0, 2, 1]},
                                "c": [], "d": {}}  # fmt: skip
    assert '  "order": [0, 2, 1]' in text.splitlines() and "  [1.0, null]," in text


def test_quick_needs_a_folder_of_its_own(capsys):
    with pytest.raises(SystemExit) as e:
        bench.main(["--quick"])
    assert e.value.code == 2 and "--quick needs --out" in capsys.readouterr().err


def _check_tours(row: dict, D: np.ndarray) -> int:
    """Every tour of a solver row: a permutation from node 0 whose cost on ``D`` is the row's."""
    cells = [row["heuristic"], row["certified"]]
    cells += [row[b][e] for b in ("at_heuristic", "at_certified") for e in ("ortools", "lkh")]
    checked = 0
    for cell in cells:
        if "skipped" in cell:
            continue
        order = np.array(cell["order"])
        assert order[0] == 0 and sorted(order.tolist()) == list(range(len(D))), row["name"]
        assert D[order, np.roll(order, -1)].sum() == pytest.approx(cell["cost"], rel=1e-12)
        assert cell["cost"] >= row["reference"] * (1 - 1e-9)  # an optimum or a lower bound
        checked += 1
    return checked


def test_quick_run_checks_what_the_benchmark_compares(tmp_path):
    assert bench.main(["--quick", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "README.md").read_text()
    assert all(f"## {k}." in text for k in (1, 2, 3, 4)) and "### TSPLIB" in text
    data = json.loads((tmp_path / "bench.json").read_text())
    assert data["machine"]["cores"] >= 1 and data["machine"]["libraries"]["numpy"]
    env, fov = bench_instances.tiny_environment(), bench.QUICK["fov"]

    # 1: the literal procedure's costs are plan_configuration's, planned again here
    (lit,) = data["literal"]
    res = plan_configuration(env, fov, "merge2", options=PlanOptions(seed=0))
    costs = np.array([[np.nan if v is None else v for v in r] for r in lit["dicpp_costs"]])
    assert np.array_equal(costs, res.costs, equal_nan=True)
    lit_costs = np.array([[np.nan if v is None else v for v in r] for r in lit["literal_costs"]])
    assert np.allclose(lit_costs, res.costs, rtol=1e-9, equal_nan=True)
    assert lit["same_feasible"] and lit["warm_cache_same_costs"] and lit["pairs"] >= 4

    # 2: every tour compared, on the matrices read back from the dump and the TSPLIB file
    with np.load(tmp_path / "instances" / "campaign.npz") as z:
        dumped = {str(n): np.array(z[f"D_{i}"]) for i, n in enumerate(z["names"])}
    rows = data["tsp"]["campaign"]
    assert [r["name"] for r in rows] == list(dumped) and len(rows) == bench.QUICK["per"]
    checked = sum(_check_tours(r, dumped[r["name"]]) for r in rows)
    small = min(rows, key=lambda r: r["n"])
    assert small["n"] <= 10 and small["reference_kind"] == "proven optimum"
    assert small["reference"] == pytest.approx(brute_force_tsp(dumped[small["name"]])[1])
    (berlin,) = data["tsp"]["tsplib"]
    _, D = bench_instances.read_tsplib(bench_instances.TSPLIB_DIR / "berlin52.tsp")
    checked += _check_tours(berlin, D.astype(float))
    assert berlin["reference"] == 7542 and checked >= 2 * (len(rows) + 1)

    # 3 and 4: Theta* never longer than Dijkstra; the kernel's coverage is the reference's
    (theta,) = data["thetastar"]
    assert theta["theta_never_longer"] and theta["free_voxels"] == int((~env.occ).sum())
    (sensing,) = data["sensing"]
    ref = sum(coverage(env, k, 60.0, kernel="python").matrix.nnz for k in sensing["levels"])
    assert sensing["equal"] and sensing["rays_seen"] == ref > 0


# -- the committed pages ----------------------------------------------------------------

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _bench_page(data: dict) -> str:
    return bench_report.render(data)


def _scale_page(data: dict) -> str:
    return scale.render(data, [200, 400])


def _agp_gap_page(data: dict) -> str:
    return agp_gap.markdown(data["rows"], data["node_limit"], data["max_model"], data["seconds"])


def _line_page(data: dict) -> str:
    from benchmarks import tsp_line

    return tsp_line.markdown(data["rows"], data["info"])


@pytest.mark.parametrize("page, figures, render", [
    ("bench/README.md", "bench/bench.json", _bench_page),
    ("bench/tsp_line.md", "bench/tsp_line.json", _line_page),
    ("bench/scale.md", "bench/scale.json", _scale_page),
    ("beyond/agp_gap.md", "beyond/agp_gap.json", _agp_gap_page),
])  # fmt: skip
def test_committed_pages_are_what_the_code_writes_from_their_figures(page, figures, render):
    # a page whose code changed since it was written no longer describes the code: render
    # it again from its figures (python -m benchmarks.report, studies/scale.py --keep) or
    # run the study again
    data = json.loads((RESULTS / figures).read_text())
    assert render(data) == (RESULTS / page).read_text()


# -- make bench-tsp ----------------------------------------------------------------------


@pytest.mark.parametrize("make", [bench_tsp.euclid_instance, bench_tsp.grid_instance])
def test_bench_tsp_instances_are_metrics(make):
    D = make(12, 3)
    assert np.array_equal(D, make(12, 3)) and np.array_equal(D, D.T)  # seeded, symmetric
    assert (np.diag(D) == 0).all() and (D[~np.eye(12, dtype=bool)] > 0).all()
    # shortest paths (grid) and straight lines (euclid) obey the triangle inequality
    assert (D[:, None, :] <= D[:, :, None] + D[None, :, :] + 1e-9).all()


def test_bench_tsp_table_on_a_tiny_size():
    table = bench_tsp.run(1, 5.0, [8])
    rows = [line.split(" | ") for line in table.splitlines() if line.startswith("| euclid")
            or line.startswith("| grid")]  # fmt: skip
    assert [r[:2] for r in rows] == [["| euclid", "8"], ["| grid", "8"]]
    header = next(line for line in table.splitlines() if line.startswith("| instance")).split(" | ")
    for r in rows:
        assert len(r) == len(header)
        assert r[header.index("certified opt")] == "1/1"  # certified proves n = 8 optimal
        assert r[-1] == "1/1 |"  # without a clock, certified's second run is its first


# -- two revisions side by side ----------------------------------------------------------


def test_revisions_compare_what_the_kernels_computed_bit_for_bit(tmp_path):
    a = {"theta_d A": np.array([1.0, 2.0]), "one_tree": np.array([3.0, 2, 2])}
    np.savez(tmp_path / "a.npz", **a)
    np.savez(tmp_path / "b.npz", **a)
    assert revisions._same(tmp_path / "a.npz", tmp_path / "b.npz")
    np.savez(tmp_path / "c.npz", **{**a, "theta_d A": np.array([1.0, np.nextafter(2.0, 3)])})
    assert not revisions._same(tmp_path / "a.npz", tmp_path / "c.npz")
    np.savez(tmp_path / "d.npz", **{"theta_d A": a["theta_d A"]})
    assert not revisions._same(tmp_path / "a.npz", tmp_path / "d.npz")


def test_revisions_report_gives_the_ratio_and_the_verdict():
    medians = [{"threads": 2.0, "theta_star A": 3.0}, {"threads": 2.0, "theta_star A": 1.5}]
    text = revisions._report(["abc1234", "work tree"], medians, True, 3, 120, "cpu, 2 cores")
    assert "| theta_star A | 3.000 | 1.500 | 2.00x |" in text
    assert "numba on 2 threads" in text and "| threads |" not in text
    assert "the same, bit for bit" in text
    assert "NOT the same" in revisions._report(["a", "b"], medians, False, 3, 120, "cpu")


def test_revisions_arguments_of_the_command_and_of_its_children():
    args = revisions.parser().parse_args(["--child", "/some/tree", "/tmp/out.npz"])
    assert args.child == ["/some/tree", "/tmp/out.npz"] and args.old is None
    args = revisions.parser().parse_args(["946f35a", "--repeats", "5"])
    assert (args.old, args.new, args.repeats) == ("946f35a", None, 5)
    with pytest.raises(SystemExit):
        revisions.main([])  # the revision to compare is required


def test_revisions_refuse_modules_from_outside_the_revision(tmp_path):
    revisions._check_imported_from(str(revisions.ROOT))  # this tree: every module is its own
    with pytest.raises(SystemExit, match="not from"):
        revisions._check_imported_from(str(tmp_path))


# -- scale -------------------------------------------------------------------------------


def _power_law_runs(fov: float) -> list[dict]:
    # seconds = 1e-3 cells^1.5, peak = 0.01 cells^0.5, points = 0.05 cells: N = 40 and 80
    return [{"n": n, "fov": fov, "seconds": 1e-3 * (n * n) ** 1.5, "machine": "cpu, 2 cores",
             "peak_gib": 0.01 * n, "best_cost": 1.0, "table_points": 0.05 * n * n}
            for n in (40, 80)]


def test_scale_predicts_the_sizes_that_did_not_finish_from_the_power_laws():
    runs = _power_law_runs(60.0) + [{"n": 200, "fov": 60.0, "seconds": 600.0,
                                     "stopped": "still running after 600 s (timeout)"}]
    p = scale.predict_size(runs[:2], 400, per_pair=8)
    assert p["seconds"] == pytest.approx(1e-3 * 400.0**3)  # 64,000 s
    assert p["peak_gib"] == pytest.approx(4.0)
    assert p["table_points"] == pytest.approx(8000.0)
    assert p["pairs_gib"] == pytest.approx(8000.0**2 * 8 / 2**30)  # 0.48 GiB
    text = scale.render({"runs": runs}, (80, 200, 400), per_pair=8)
    assert "- A, faithful, 60 deg: time ~ cells^1.50, memory ~ cells^0.50 (2 sizes)" in text
    assert "N = 80" not in text.split("predicted from those fits")[1]  # it finished
    # N = 200: 8,000 s is 67x the 120 s goal; 2 GiB and 2,000 points (0.03 GiB) fit 8 GiB
    assert ("- A, N = 200, 60 deg (stopped: still running after 600 s (timeout)): about 8000 s "
            "and 2.0 GiB at peak; a table of about 2000 points, whose per-pair arrays alone "
            "(8 bytes a pair) take 0.03 GiB; 67x the time goal") in text
    assert "- A, N = 400, 60 deg (not run): about 64000 s" in text
    assert text.rstrip().endswith("Machine: cpu, 2 cores.")


def test_scale_memory_verdict_counts_the_per_pair_arrays():
    runs = [{**r, "table_points": r["table_points"] * 20} for r in _power_law_runs(85.0)]
    line = scale._predictions(runs, 85.0, [400], per_pair=18)[0]
    # 160,000 points x 18 bytes: 429 GiB, though the fitted peak is 4 GiB
    assert "at least 429.2 GiB at peak (the fit says 4.0)" in line
    assert "160000 points" in line and "(18 bytes a pair) take 429.15 GiB" in line
    assert line.endswith("over the memory goal")


def test_scale_stopped_run_is_a_floor_on_its_predicted_time():
    runs = _power_law_runs(60.0) + [{"n": 100, "fov": 60.0, "seconds": 900.0,
                                     "stopped": "still running after 900 s (timeout)"}]
    line = scale._predictions(runs, 60.0, [100], per_pair=8)[0]
    # the fit says 1e-3 * 10,000^1.5 = 1,000 s: a stop at 900 s is under it, one at 1,500 s
    # is a floor above it
    assert "about 1000 s" in line
    runs[-1]["seconds"] = 1500.0
    line = scale._predictions(runs, 60.0, [100], per_pair=8)[0]
    assert "over 1500 s (it ran that long; the fit says less)" in line
    assert "at least 12x the time goal" in line


def test_scale_refuses_to_fit_values_that_are_not_positive():
    runs = _power_law_runs(60.0)
    runs[0]["table_points"] = 0
    assert scale.predict_size(runs, 400, per_pair=8) is None
    assert scale._predictions(runs, 60.0, [400], per_pair=8) == []


def test_scale_table_bytes_per_pair_reads_the_distance_matrix():
    # float64 distances, int64 path pointers, two bool masks (kept, sight)
    assert scale.table_bytes_per_pair() == 8 + 8 + 1 + 1


def test_scale_keep_rewrites_the_report_from_the_stored_runs(tmp_path, monkeypatch):
    old = [{k: v for k, v in r.items() if k != "machine"} for r in _power_law_runs(60.0)]
    (tmp_path / "scale.json").write_text(json.dumps({"machine": [2, "Stored CPU"], "runs": old}))
    monkeypatch.setattr(scale, "OUT", tmp_path)
    monkeypatch.setattr(scale, "run_one", lambda *a: pytest.fail("nothing is left to run"))
    assert scale.main(["--keep", "--families", "A", "--regimes", "faithful",
                       "--sizes", "40", "80", "--fovs", "60"]) == 0
    text = (tmp_path / "scale.md").read_text()
    assert "Machine: Stored CPU, 2 cores." in text and "A, N = 400, 60 deg (not run)" in text
    runs = json.loads((tmp_path / "scale.json").read_text())["runs"]
    assert [r["machine"] for r in runs] == ["Stored CPU, 2 cores"] * 2


def test_scale_new_runs_name_this_machine_and_skip_sizes_past_a_stopped_one(tmp_path,
                                                                            monkeypatch, capsys):
    stored = [{"n": 40, "fov": 60.0, "seconds": 9.0, "stopped": "timeout",
               "machine": "Stored CPU, 2 cores"}]
    (tmp_path / "scale.json").write_text(json.dumps({"runs": stored}))
    monkeypatch.setattr(scale, "OUT", tmp_path)
    ran = []

    def fake_run(family, n, fov, regime, timeout):
        ran.append((family, n, fov, regime))
        return {"family": family, "n": n, "fov": fov, "regime": regime, "seconds": 1.0,
                "peak_gib": 0.1, "cost": 1.0, "table_points": 10, "rows": n, "cols": n}

    monkeypatch.setattr(scale, "run_one", fake_run)
    monkeypatch.setattr("dicpp.campaign.provenance.machine", lambda: (2, "This CPU"))
    assert scale.main(["--keep", "--families", "A", "--sizes", "40", "80",
                       "--fovs", "60", "85"]) == 0
    # 80 at 60 deg, faithful: 40 already stopped; the scalable regime runs every size
    assert ran == [("A", 40, 60.0, "scalable"), ("A", 80, 60.0, "scalable"),
                   ("A", 40, 85.0, "faithful"), ("A", 40, 85.0, "scalable"),
                   ("A", 80, 85.0, "faithful"), ("A", 80, 85.0, "scalable")]
    runs = json.loads((tmp_path / "scale.json").read_text())["runs"]
    skipped = [r for r in runs if "not_run" in r]
    assert [(r["n"], r["fov"], r["not_run"]) for r in skipped] == [
        (80, 60.0, "not run: a smaller size stopped")]
    assert {(r["n"], r["fov"], r["regime"]): r["machine"] for r in runs}[
        (40, 60.0, "faithful")] == "Stored CPU, 2 cores"
    assert {r["machine"] for r in runs if (r["n"], r["fov"]) != (40, 60.0)
            or r["regime"] != "faithful"} == {"This CPU, 2 cores"}
    assert "Machine: Stored CPU, 2 cores; This CPU, 2 cores." in (tmp_path / "scale.md").read_text()


def test_the_line_page_counts_each_band_from_its_rows():
    from benchmarks import tsp_line

    rows = [  # two instances up to 30 nodes (one proved by the bound), one of 80
        {"name": "a", "kind": "zone", "n": 12, "heuristic_s": 0.1, "heuristic_cost": 10.0,
         "bound": 10.0, "gap": 0.0, "met": True},
        {"name": "b", "kind": "zone", "n": 20, "heuristic_s": 0.3, "heuristic_cost": 10.0,
         "bound": 9.9, "gap": 0.0101, "met": False, "gurobi_s": 0.02, "gurobi_cost": 9.95,
         "gurobi_optimal": True, "highs_s": 0.2, "highs_cost": 9.95, "highs_optimal": True,
         "highs_gap": 0.0},
        {"name": "c", "kind": "union", "n": 80, "heuristic_s": 0.5, "heuristic_cost": 50.0,
         "bound": 49.5, "gap": 0.0101, "met": False, "highs_s": 7.0, "highs_cost": 50.0,
         "highs_optimal": True, "highs_gap": 0.0},
    ]
    page = tsp_line.markdown(rows, {"machine": "m", "code": "c", "gurobi": True, "repeats": 3})
    # 1-30: 2 instances, 1 met, 1 to prove, Gurobi 0.02 s, HiGHS 0.2 s, 1 shorter by 0.5 %
    assert ("| 1–30 | 2 | 1 | 0.200 (max 0.300) | 1 | 0.020 (max 0.020) | 0.200 (max 0.200) "
            "| 1 | 0.500 % |") in page
    assert "| 64–100 | 1 | 0 | 0.500 (max 0.500) | 1 | — | 7.000 (max 7.000) | 0 | — |" in page
    assert "| b | 20 | 10.0000 | 1.010 % | 0.020 | 0.200 | 9.9500 |" in page


def test_words_row_on_a_city_is_equal_and_the_report_shows_it():
    env = bench_grid.city_map(24, seed=2)
    row = bench_grid.words_row(env, 85.0, repeats=1)
    assert row["equal"] and row["pairs_seen"] > 0 and 0.25 < row["occupied_ground"] < 0.6
    lines = bench_report._grid([], [], [], [row])
    assert any(line.startswith(f"| city24 6x24x24 | {100 * row['occupied_ground']:.0f} % | 85 deg")
               for line in lines)  # fmt: skip


def _run(family, n, fov, regime, **kw):
    return scale.normalise({"family": family, "n": n, "fov": fov, "regime": regime, **kw})


def test_scale_stored_runs_of_before_the_families_are_faithful_tiles_of_a():
    old = {"n": 100, "fov": 85.0, "seconds": 23.6, "peak_gib": 0.29, "best_cost": 711.3,
           "table_points": 400, "machine": "cpu, 2 cores"}
    r = scale.normalise(old)
    assert (r["family"], r["regime"], r["cells"], r["cost"]) == ("A", "faithful", 10000, 711.3)
    assert "best_cost" not in r and scale.normalise(r) == r


def test_scale_runs_the_faithful_pipeline_only_where_it_is_predicted_to_fit():
    # seconds = 1e-3 cells^1.5: 64 s at N = 40, 512 s at 80; 4,096 s at 160
    done = _power_law_runs(60.0)
    decide = scale.faithful_decision
    assert decide(done[:1], 150, False, budget=900, max_unfitted=150) is None  # no fit yet
    assert decide(done[:1], 200, False, budget=900, max_unfitted=150).startswith(
        "not run: fewer than two sizes")
    # once fitted the prediction decides, even below max_unfitted: 1e-3 * 10,000^1.5 s
    assert decide(done, 100, False, budget=900, max_unfitted=150) == (
        "not run: predicted 1000 s, over the 900 s budget")
    assert decide(done, 90, False, budget=900, max_unfitted=150) is None  # 729 s
    assert decide(done, 160, False, budget=900, max_unfitted=150) == (
        "not run: predicted 4096 s, over the 900 s budget")
    assert decide(done, 90, True, budget=900, max_unfitted=150) == (
        "not run: a smaller size stopped")


def test_scale_targets_pass_miss_and_missing():
    runs = [
        _run("city", 400, 60.0, "scalable", seconds=280.0, peak_gib=3.9, cost=1.0),
        _run("city", 400, 85.0, "scalable", seconds=310.0, peak_gib=1.0, cost=1.0),
        _run("city", 1000, 85.0, "scalable", stopped="still running after 2400 s (timeout)"),
        _run("dsm", None, 60.0, "scalable", rows=420, cols=481, seconds=100.0, peak_gib=9.0,
             cost=1.0),
        _run("A", 100, 60.0, "faithful", seconds=100.0, peak_gib=1.0, cost=1000.0),
        _run("A", 100, 60.0, "scalable", seconds=10.0, peak_gib=1.0, cost=1030.0),
        _run("A", 150, 60.0, "faithful", seconds=400.0, peak_gib=1.0, cost=1000.0),
        _run("A", 150, 60.0, "scalable", seconds=30.0, peak_gib=1.0, cost=1030.5),
    ]
    got = dict(scale.targets(runs))
    assert got["400 x 400 x 6 city at 60 deg"] == (
        "pass: 280 s (at most 300 s), 3.90 GiB (at most 4 GiB)")
    assert got["400 x 400 x 6 city at 85 deg"].startswith("miss: 310 s")
    assert got["1000 x 1000 x 6 city at 85 deg"] == (
        "stopped: still running after 2400 s (timeout)")
    # the DSM's target is its time alone
    assert got["real DSM (>= 300 x 150 cells) at 60 deg"] == "pass: 100 s (at most 300 s)"
    # 3.00 % is within 3 %, 3.05 % is not
    assert got["quality: A 100 x 100 at 60 deg, scalable within 3 % of faithful"] == (
        "pass: +3.00 %")
    assert got["quality: A 150 x 150 at 60 deg, scalable within 3 % of faithful"] == (
        "miss: +3.05 %")
    small = [_run("dsm", None, 60.0, "scalable", rows=100, cols=481, seconds=1.0,
                  peak_gib=1.0, cost=1.0)]
    assert dict(scale.targets(small))["real DSM (>= 300 x 150 cells) at 60 deg"] == "not run"


def test_scale_dividing_pays_from_the_first_size_the_scalable_regime_is_faster():
    runs = [
        _run("city", 100, 85.0, "faithful", seconds=20.0, peak_gib=1.0, cost=1.0),
        _run("city", 100, 85.0, "scalable", seconds=25.0, peak_gib=1.0, cost=1.0),
        _run("city", 150, 85.0, "faithful", seconds=90.0, peak_gib=1.0, cost=1.0),
        _run("city", 150, 85.0, "scalable", seconds=60.0, peak_gib=1.0, cost=1.0),
    ]
    assert scale.dividing_pays(runs, "city", 85.0) == (
        "from N = 150 (scalable 60 s, faithful 90 s)")
    assert scale.dividing_pays(runs[:2], "city", 85.0) == "not within the sizes run"


def test_scale_page_renders_a_tiny_stored_file(tmp_path):
    data = {"runs": [
        _run("A", 100, 60.0, "faithful", seconds=100.0, peak_gib=0.5, cost=1000.0,
             table_points=2000, zones=2, machine="cpu, 2 cores"),
        _run("A", 100, 60.0, "scalable", seconds=50.0, peak_gib=0.25, cost=1010.0,
             table_points=300, zones=4, machine="cpu, 2 cores"),
        _run("A", 400, 60.0, "faithful", rows=400, cols=400,
             not_run="not run: predicted 9000 s, over the 900 s budget"),
    ]}
    text = scale.render(data, per_pair=8)
    assert ("| 100 | 10000 | 60 | 100.0 | 0.50 | 1000.0 | 2000 | 50.0 | 0.25 | 1010.0 | 300 "
            "| 4 | 1.010 | 0.50 |") in text
    assert "| 400 | 160000 | 60 | not run: predicted 9000 s, over the 900 s budget |" in text
    assert "- 60 deg: from N = 100 (scalable 50 s, faithful 100 s)" in text
    assert ("| quality: A 100 x 100 at 60 deg, scalable within 3 % of faithful "
            "| pass: +1.00 % |") in text
    assert text.rstrip().endswith("Machine: cpu, 2 cores.")
    png = scale.chart(data["runs"], tmp_path / "scale.png")
    again = scale.chart(data["runs"], tmp_path / "again.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.read_bytes() == again.read_bytes()  # no date stamp


def test_scale_page_renders_a_surface_model_run_stopped_before_it_reported_its_size():
    # the defect: the page's table read rows and cols of every run, and a run stopped at
    # its timeout has none, so the whole report failed after the runs were stored
    stopped = {"family": "dsm", "regime": "scalable", "n": None, "fov": 60.0,
               "stopped": "still running after 330 s (timeout)", "seconds": 330.0,
               "machine": "cpu, 2 cores"}
    text = scale.render({"runs": [stopped]}, (), per_pair=18)
    assert "(not reported)" in text and "still running after 330 s" in text
