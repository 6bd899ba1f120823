PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: run test bench mutate clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $@

# The main job: plan the bundled toy plane and print the steps, the action designators in
# order, and the verdict.
run: $(BIN)/.installed
	$(BIN)/owlassembly plan

test: $(BIN)/.installed
	$(BIN)/python -m pytest

bench: $(BIN)/.installed
	$(BIN)/pip install -q -e '.[bench]'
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
