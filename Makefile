# atepomdp: `make reproduce` runs chapter 4 end to end, `make test` runs the tests.
# Both bootstrap the virtual environment and the vendored solver on a fresh machine.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.setup-stamp
SYSTEM := $(VENV)/.system-stamp
SOLVER := vendor/pomdp-solve/build/pomdp-solve
JOBS   ?= 2
RESULTS ?= results

.PHONY: setup solver test lint bench reproduce fidelity clean

# The pip install and the two solver builds are independent once the system packages are
# in: they run side by side, JOBS at a time.
setup:
	@$(MAKE) --no-print-directory -j$(JOBS) $(STAMP) solver

$(SYSTEM): scripts/install_system_packages.sh
	bash scripts/install_system_packages.sh
	@mkdir -p $(VENV)
	touch $(SYSTEM)

# the venv's own pip installs the project as it is: upgrading pip first only costs a download
$(STAMP): pyproject.toml | $(SYSTEM)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

solver: | $(SYSTEM)
	$(MAKE) -C vendor/pomdp-solve all sanitize

# The C checks run JOBS at a time; then the tests, JOBS at a time, but for those marked
# `serial` (they time a solver, send signals or count processes and cores), which run
# after them, one at a time, with the machine to themselves.
test: setup
	$(MAKE) -C vendor/pomdp-solve -j$(JOBS) check
	$(PY) -m pytest -q -n $(JOBS) -m 'not serial'
	$(PY) -m pytest -q -m serial

# the linters need the Python tools only, not the solver builds
lint: $(STAMP)
	$(VENV)/bin/ruff check atepomdp tests scripts
	$(VENV)/bin/ruff format --check atepomdp tests scripts
	$(VENV)/bin/mypy

bench: setup
	$(PY) scripts/bench_solver.py

reproduce: setup
	$(PY) -m atepomdp reproduce --out $(RESULTS) --jobs $(JOBS)

# the comparison with the dissertation's tables at 300 episodes per configuration, so a
# departure can be told from sampling noise (the tables keep the dissertation's 20)
FIDELITY_EPISODES ?= 300
fidelity: setup
	$(PY) -m atepomdp reproduce --out $(RESULTS) --jobs $(JOBS) --fidelity-episodes $(FIDELITY_EPISODES)

clean:
	$(MAKE) -C vendor/pomdp-solve clean
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache
