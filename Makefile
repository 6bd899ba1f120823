PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: run test bench clean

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

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info
