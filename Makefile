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

# Two test files run in pytest processes of their own: in a process in which other tests have
# run FMUs, tests/test_directional_derivative.py segfaults in fmi2SetRealInputDerivatives
# (every whole run on 2026-12-16; alone, or after any one of the FMU test files but
# tests/test_cosim_ssp.py, it passes), and tests/test_cosim_ssp.py is one such file. Cause not
# found (README "Tests", issue 16 note).
ISOLATED := tests/test_cosim_ssp.py tests/test_directional_derivative.py
IGNORE := $(foreach f,$(ISOLATED),--ignore=$(f))

test: $(STAMP)
	$(BIN)/brakesqueal build-fmus
	$(BIN)/python -m pytest -q -m "not slow" $(IGNORE)
	for f in $(ISOLATED); do $(BIN)/python -m pytest -q -m "not slow" $$f || exit 1; done

test-slow: $(STAMP)
	$(BIN)/brakesqueal build-fmus
	$(BIN)/python -m pytest -q -m slow $(IGNORE)
	for f in $(ISOLATED); do $(BIN)/python -m pytest -q -m slow $$f; s=$$?; [ $$s = 0 ] || [ $$s = 5 ] || exit 1; done

clean:
	rm -rf out .pytest_cache
