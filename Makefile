PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: run test bench clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $@

KNOWROB ?= $(or $(OWLASSEMBLY_KNOWROB),../shared/knowrob)

# The main job: plan the toy plane (KnowRob files, simulation initial state) and print the
# steps and the verdict.
run: $(BIN)/.installed
	$(BIN)/owlassembly plan $(KNOWROB)/knowrob_assembly/owl/battat_airplane_test.owl \
	    --package-path $(KNOWROB) --target battat_toys:BattatPlaneBody

test: $(BIN)/.installed
	$(BIN)/python -m pytest

bench: $(BIN)/.installed
	$(BIN)/python benchmarks/bench_load.py

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info
