# Two entry points (see README): `make demo` runs the default scenario end to end through
# the five FMUs under the co-simulation master (FMUs built when missing or stale),
# `make test` runs the test suite without the tests marked slow (`make test-slow` runs those).
# Both create or reuse the virtual environment .venv.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow venv clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/brakesqueal cosim scenarios/fig5_5_tuned.toml --out out/fig5_5_tuned

# tests/test_cosim_ssp.py runs in a process of its own: after its fixtures have run the FMUs
# (the static state of the delivered SSP through linear_model_from_fmus), later FMU calls in
# the same process segfault (reproduced 2026-12-16 with tests/test_directional_derivative.py;
# either file alone passes; cause not found, README "Tests").
ISOLATED := tests/test_cosim_ssp.py

test: $(STAMP)
	$(BIN)/brakesqueal build-fmus
	$(BIN)/python -m pytest -q -m "not slow" --ignore=$(ISOLATED)
	$(BIN)/python -m pytest -q -m "not slow" $(ISOLATED)

test-slow: $(STAMP)
	$(BIN)/brakesqueal build-fmus
	$(BIN)/python -m pytest -q -m slow --ignore=$(ISOLATED)
	$(BIN)/python -m pytest -q -m slow $(ISOLATED)

clean:
	rm -rf out .pytest_cache
