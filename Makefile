# The README's two commands: `make demo` runs the main job, `make test` the tests.
# Each creates .venv if missing and installs everything from PyPI first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench install clean

$(STAMP): requirements.txt setup.py setup.cfg
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	# (an editable install compiles nothing; where PYTHONDONTWRITEBYTECODE is set, as here,
	# every process would compile the package's sources again: ~0.1 s of each cold start)
	$(BIN)/python -m compileall -q boom_planner
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/boom-demo

test: $(STAMP)
	$(BIN)/python -m pytest -q test

# the core tier on both cores (pytest-xdist): 32-34 s here, 49-56 s on one
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 -m "not ros" test

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -r bench/requirements.txt
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) build install log .pytest_cache
