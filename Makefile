# Two commands for a fresh clone: `make run` (the default game) and `make test` (the test suite).
# Both build the virtual environment first, from nothing, when pyproject.toml is newer.
# Another Python: `make test PYTHON=python3.13 VENV=.venv-3.13` (CI runs both, .ci/run).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# The suite on every core (pytest-xdist; games are seeded, so any number of workers gives the same results).
PYTEST_ARGS ?= -q -n auto

.PHONY: run test bench docs readme mutation

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

run: $(VENV)/.installed
	$(BIN)/pegsn run --out runs/default

test: $(VENV)/.installed
	$(BIN)/python -m pytest $(PYTEST_ARGS)

# Every benchmark once at a quick size, each printing its JSON (benchmarks/quick.py lists the sizes; a few
# minutes on 2 cores); the README's tables give the full command behind each figure.
bench: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	$(BIN)/python benchmarks/quick.py

# The documentation site (mkdocs-material, mkdocstrings), warnings as errors; written to site/.
docs: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet

# The README's configuration table, regenerated from the schema (tests/test_schema.py checks it).
readme: $(VENV)/.installed
	$(BIN)/python -m pegsn.schema README.md

# Mutation testing (not in CI's default run): mutmut over the core modules, one at a time, niced;
# scores in mutation/scores.json, survivors in mutation/NAME.survivors.txt (tests/mutation.py).
mutation: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[test,mutation]'
	nice -n 10 $(BIN)/python tests/mutation.py
