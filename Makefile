# Every target sets up what it needs: a virtual environment in .venv with the
# pinned dependencies of requirements.lock, dicpp installed in editable mode and its
# numba kernels compiled (python -m dicpp.campaign.compile, about 40 s).
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.dicpp-installed

.PHONY: all setup test test-no-gurobi lint docs bench bench-tsp bench-line bench-scale maps reproduce reproduce-beyond \
	bench-cell-size reproduce-certified reproduce-exact reproduce-evidence report \
	clean clean-cache

all: test

$(STAMP): pyproject.toml requirements.lock
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock
	@# the distribution was called dicpp before it became dicpp-uav: an editable install
	@# of the old name would stay beside the new one, mapping the same package
	$(PY) -m pip uninstall --quiet --disable-pip-version-check -y dicpp 2>/dev/null || true
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(PY) -m dicpp.campaign.compile
	@touch $(STAMP)

setup: $(STAMP)

lint: $(STAMP)
	$(PY) -m ruff check dicpp tests benchmarks studies run.py

test: $(STAMP) lint docs
	$(PY) -m pytest -n 2 -q

# The manual (docs/, mkdocs.yml) as a site in site/ (git-ignored); --strict turns every
# warning into an error, so a broken link, a stale API name or a generated page under
# results/ that is missing fails the build, and with it make test.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict --quiet

# The suite again as if gurobipy were not installed (the licence-free path).
test-no-gurobi: $(STAMP)
	DICPP_DISABLE_GUROBI=1 $(PY) -m pytest -n 2 -q -m "not slow"

# Side by side, one run (literal thesis procedure, OR-Tools, LKH, scipy, the sensing
# reference): results/bench/README.md and bench.json, about 4 minutes on 2 idle cores.
bench: $(STAMP)
	$(PY) -m benchmarks

bench-tsp: $(STAMP)
	$(PY) -m benchmarks.tsp --seeds 3 --highs-limit 60

# Where exact solving is cheap (the default TSP regime's line, TspSettings.local_exact_n):
# results/bench/tsp_line.md, from the stage cache of make reproduce when it is there.
bench-line: $(STAMP)
	$(PY) -m benchmarks.tsp_line --cache results/cache

# The thesis's question at scale: the whole map (faithful, where it is predicted to fit)
# against the divided plan (plan_scalable, 2 jobs) on tiles of A and generated cities from
# 60 x 60 to 1000 x 1000 and on a real 1 m surface model, at 60 and 85 deg:
# results/bench/scale.md, scale.json and scale.png. Several hours on 2 idle cores (the
# 1000 x 1000 cities dominate); --sizes and --families pick fewer, --keep adds runs.
bench-scale: $(STAMP)
	$(PY) studies/scale_thesis.py
	$(PY) studies/scale.py

# Cell-size sensitivity (issue 25): A, B, C at 60 and 85 deg with cells of 1, 2 and 3 m
# (same grids, heights in metres kept), the faithful whole map and Merge 2, and the
# thesis's height finding per size: results/bench/cell_size.md. Measured: 17.5 min wall
# on 2 cores shared with other jobs (7 min of CPU); the 3 m runs at 60 deg are the slowest
# (3-4 min each: smaller footprints, more points), every 1 m run under a minute.
bench-cell-size: $(STAMP)
	$(PY) studies/cell_size.py

maps: $(STAMP)
	$(PY) -m dicpp.world build

# The thesis campaign (24 jobs on two joblib workers, the default TSP regime: the local
# search with its Held-Karp bound) computed into results/runs/ (git-ignored; finished jobs
# are skipped on a re-run, and the committed raw rows are never read there). Then PUBLISH
# copies the record of every finished job of the campaigns named (rows, waypoints,
# done.json, config.yaml; not the MCAP logs) into results/raw/ in the repository, each job
# replacing its folder (the campaign's other jobs stay), and REPORT builds results/report/
# from results/raw/ alone (the beyond pages from the beyond rows committed there).
PUBLISH = $(PY) -m dicpp.cli publish results/runs results/raw
# The report of the raw rows: their thesis campaign, with the beyond, thesis_certified and
# thesis_exact campaigns when they are there (dicpp.report.build.RAW_CAMPAIGNS).
REPORT = $(PY) -m dicpp.report --raw results/raw --out results/report

reproduce: $(STAMP)
	$(PY) run.py -m campaign=thesis
	$(PUBLISH) thesis
	$(REPORT)

# The options beyond the thesis (results/runs/beyond: re-optimised merges, the survey
# grid, the reduced Art Gallery cover, the pruned search, the division searched for; they
# share the thesis jobs' stage cache), the cover counts (results/beyond/), then their raw
# rows and the report's beyond pages.
reproduce-beyond: $(STAMP)
	$(PY) run.py -m campaign=beyond_merges
	$(PY) run.py -m campaign=beyond_agp
	$(PY) run.py -m campaign=beyond_pruned
	$(PY) run.py -m campaign=beyond_division
	$(PY) studies/agp_gap.py
	$(PUBLISH) beyond
	$(REPORT)

# The thesis campaign under tsp=certified (the default before issue 23: every tour proven
# optimal or certified within 1 % by HiGHS), which the report compares cell by cell with
# the default regime's; a few minutes more than make reproduce.
reproduce-certified: $(STAMP)
	$(PY) run.py -m campaign=thesis_certified
	$(PUBLISH) thesis_certified
	$(REPORT)

# The exact regimes, for measurement: every TSP of Merge 1, Merge 2 and the whole map
# solved to optimality (campaign=thesis_exact, the thesis's own regime) and the Art Gallery
# cover as an integer programme (campaign=beyond_agp_exact, into results/runs/beyond),
# then both campaigns published and the report again. Far longer than make reproduce.
# The exact covers of A's and C's whole map at 85 deg are left out: HiGHS had not
# finished them after hours (each point sees thousands of cells);
# `python run.py -m campaign=beyond_agp_exact` runs them too.
reproduce-exact: $(STAMP)
	$(PY) run.py -m campaign=thesis_exact
	$(PY) run.py -m campaign=beyond_agp_exact fov=60
	$(PY) run.py -m campaign=beyond_agp_exact fov=85 merge=2
	$(PY) run.py -m campaign=beyond_agp_exact fov=85 merge=whole_map env=B
	$(PUBLISH) thesis_exact beyond
	$(REPORT)

# The evidence of issue 25 (docs/evidence.md): the 30 generated maps F00..F29 x 60, 85 deg
# x Merge 2 and the whole map (campaign=family, 120 jobs), the thesis campaign over seeds
# 0..9 (campaign=seeds, 240 jobs; its seed-0 jobs read the stage cache make reproduce
# left) and the thesis jobs planned three times cold (campaign=timing, 24 jobs), then
# their rows published into results/raw/ and the report. About an hour on 2 cores: the
# spans of the run behind the committed rows are on results/report/evidence.md ("How long
# the campaigns took"); family is the longest, its F29 at 60 deg the longest jobs.
reproduce-evidence: $(STAMP)
	$(PY) run.py -m campaign=family
	$(PY) run.py -m campaign=seeds
	$(PY) run.py -m campaign=timing
	$(PUBLISH) family seeds timing
	$(REPORT)

# results/report/ again from the raw rows in the repository (results/raw/), in seconds:
# nothing is planned, so it works on a fresh clone after make setup.
report: $(STAMP)
	$(REPORT)

# Compiled kernels are cached in dicpp/__pycache__/numba-<digest of every kernel source>/
# (dicpp/_jit.py): an edit to any kernel compiles all of them afresh, so no stale
# code can load and nothing needs cleaning. The directories of earlier sources only take
# disk space; this removes them all (the next run compiles again).
clean-cache:
	rm -rf dicpp/__pycache__/numba-*
	find dicpp -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-cache
	rm -rf $(VENV) .pytest_cache .ruff_cache
