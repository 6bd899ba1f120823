PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
# every extra the tests exercise: the service, pictures, the PDDL baseline, ROS 2 bags and Foxglove,
# the shared store, the OWL 2 syntaxes, lint and types
EXTRAS ?= test,service,plot,bench,ros,store,owl2,dev
# pytest workers (pytest-xdist); `make test JOBS=0` runs in one process
JOBS   ?= auto

.PHONY: run test test-slow lint bench mutate clean

$(BIN)/.installed: pyproject.toml
	@echo "owlassembly: setting up $(VENV) (first run only; this takes a minute) ..."
	@$(PYTHON) -m venv $(VENV)
	@$(BIN)/pip install -q --disable-pip-version-check --upgrade pip >$(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	@$(BIN)/pip install -q --disable-pip-version-check -e '.[$(EXTRAS)]' >>$(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	@touch $@

# The main job: plan the bundled toy plane and print the action designators in order and the
# verdict (`$(BIN)/owlassembly plan --steps` adds the agenda trace).
run: $(BIN)/.installed
	@$(BIN)/owlassembly plan

# The suite in two parts that together are every test: `make test` runs the tests not marked
# slow (200-250 s of CPU, on two cores), `make test-slow` the ones marked
# `@pytest.mark.slow` (the long matrices, the KnowRob-sized runs, servers, ROS, benchmarks).
# CI (.ci/run) runs both. PYTEST_ARGS adds pytest options, e.g. PYTEST_ARGS='tests/loop -x'.
# PYTHONDONTWRITEBYTECODE is cleared for the run: with it set (some shells and containers export
# it) every pytest-xdist worker and every child process the tests start compiles the package and
# re-rewrites the test modules from source on every run
PYTEST_ARGS ?=
PYTEST := PYTHONDONTWRITEBYTECODE= $(BIN)/python -m pytest -n $(JOBS) --dist loadgroup
test: $(BIN)/.installed
	$(PYTEST) -m "not slow" $(PYTEST_ARGS)

test-slow: $(BIN)/.installed
	$(PYTEST) -m slow $(PYTEST_ARGS)

lint: $(BIN)/.installed
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy

bench: $(BIN)/.installed
	$(BIN)/python benchmarks/bench_load.py
	$(BIN)/owlassembly bench distractors --sizes 0,1000,10000 --repeat 3 --model all
	$(BIN)/owlassembly bench goals --repeat 3

# Mutation testing of the core packages with mutmut on the fast tests (docs/mutation.md); not
# part of `make test`. MUTANTS scopes the run by mutant name, e.g.
# `make mutate MUTANTS='owlassembly.assembly.model.*'`; mutmut resumes where a stopped run left off.
MUTANTS ?=
MUTATE_JOBS ?= 2
mutate: $(BIN)/.installed
	$(BIN)/pip install -q -e '.[test,mutate]'
	OWLASSEMBLY_KNOWROB=$${OWLASSEMBLY_KNOWROB:-$(abspath ../shared/knowrob)} \
		nice -n 19 $(BIN)/mutmut run --max-children $(MUTATE_JOBS) $(MUTANTS) > mutants.log 2>&1 || \
		{ tail -c 2000 mutants.log; exit 1; }
	$(BIN)/python tools/mutation_report.py

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info mutants mutants.log
