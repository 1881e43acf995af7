# `make demo` and `make test` each work on a fresh machine with only Python >= 3.11:
# they create .venv, install the project with its test extra, then run.
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
PYTHON ?= $(shell for p in python3 python3.11 python3.12 python3.13; do \
	$$p -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null && echo $$p && break; done)

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	@test -n "$(PYTHON)" || { echo "error: Python >= 3.11 not found (set PYTHON=...)" >&2; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/lvtorsion compare atlas-fire --out out/atlas-fire --verify

test: $(STAMP)
	scripts/install_tools.sh
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -n auto   # one worker per core (pytest-xdist)

bench: $(STAMP)
	$(BIN)/python -m benchmarks.bench_propellant
	$(BIN)/python -m benchmarks.bench_system
	$(BIN)/python -m benchmarks.bench_fmu
	$(BIN)/python -m benchmarks.bench_reduction
	$(BIN)/python -m benchmarks.bench_dispersion
	$(BIN)/python -m benchmarks.bench_demo
	$(BIN)/python -m benchmarks.bench_nastran
	$(BIN)/python -m benchmarks.bench_tunable
	$(BIN)/python -m benchmarks.bench_update
	$(BIN)/python -m benchmarks.bench_grain

clean:
	rm -rf $(VENV) build *.egg-info
