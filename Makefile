# Two entry points (see README): `make demo` runs the default scenario end to end through
# the five FMUs under the co-simulation master (FMUs built when missing or stale; communication
# step 20 us, an accurate step in benchmarks/bench_cosim_convergence.py),
# `make test` runs the test suite without the tests marked slow (`make test-slow` runs those).
# Both create or reuse the virtual environment .venv. `make lint` runs ruff and mypy (settings in
# pyproject.toml); CI (.ci/run) runs it before the tests.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow lint venv clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/brakesqueal cosim scenarios/fig5_5_tuned.toml --out out/fig5_5_tuned --step 2e-5

# two pytest workers (pytest-xdist)
test: $(STAMP)
	$(BIN)/brakesqueal build-fmus
	$(BIN)/brakesqueal build-fmus --fmi 3
	$(BIN)/python -m pytest -q -m "not slow" -n 2

# ruff check, and mypy on the public scripting API (files in pyproject.toml [tool.mypy]);
# formatting (ruff format --check) is not enforced yet
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

test-slow: $(STAMP)
	$(BIN)/brakesqueal build-fmus
	$(BIN)/python -m pytest -q -m slow -n 2

clean:
	rm -rf out .pytest_cache .ruff_cache .mypy_cache
