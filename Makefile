# Two commands for a fresh clone: `make run` (the default game) and `make test` (the test suite).
# Both build the virtual environment .venv first, from nothing, when pyproject.toml is newer.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: run test bench mutation

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

run: $(VENV)/.installed
	$(BIN)/pegsn run --out runs/default

test: $(VENV)/.installed
	$(BIN)/python -m pytest -q

bench: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	for script in benchmarks/bench_*.py; do $(BIN)/python $$script; done

# Mutation testing (not in CI's default run): mutmut over the core modules, one at a time, niced;
# scores in mutation/scores.json, survivors in mutation/NAME.survivors.txt (tests/mutation.py).
mutation: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[test,mutation]'
	nice -n 10 $(BIN)/python tests/mutation.py
