# Every target sets up what it needs: a virtual environment in .venv with the
# pinned dependencies of requirements.lock and dicpp installed in editable mode.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.dicpp-installed

.PHONY: all setup test test-no-gurobi lint bench bench-tsp maps reproduce clean clean-cache

all: test

$(STAMP): pyproject.toml requirements.lock
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	@touch $(STAMP)

setup: $(STAMP)

lint: $(STAMP)
	$(PY) -m ruff check dicpp tests experiments

test: $(STAMP) lint
	$(PY) -m pytest -n 2 -q

# The suite again as if gurobipy were not installed (the licence-free path).
test-no-gurobi: $(STAMP)
	DICPP_DISABLE_GUROBI=1 $(PY) -m pytest -n 2 -q -m "not slow"

bench: $(STAMP)
	$(PY) experiments/bench_foundations.py

bench-tsp: $(STAMP)
	$(PY) experiments/bench_tsp.py --seeds 3 --highs-limit 60

maps: $(STAMP)
	$(PY) -m dicpp.world build

reproduce: $(STAMP)
	@echo "make reproduce: the thesis campaign is not implemented yet." >&2
	@echo "Implemented so far: environments A, B, C, sensing, Art Gallery, Theta* (see README)." >&2
	@echo "Missing: TSP engine (issue 3), planners (4), campaign runner (5), report (6)." >&2
	@exit 1

# numba's cache keys a kernel on its own file only: after editing dicpp/_kernels.py,
# kernels in other modules that inline it keep stale machine code until this runs.
clean-cache:
	find dicpp -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-cache
	rm -rf $(VENV) .pytest_cache .ruff_cache
