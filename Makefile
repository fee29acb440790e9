# antiswing: the two commands of the quick start are `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-test
export MPLBACKEND := Agg

.PHONY: demo test check lint typecheck bench docs system clean kernels

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(VENV)/.installed: $(BIN)/python pyproject.toml
	$(BIN)/pip install -q -e .
	touch $@

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install -q -e '.[test]'
	touch $@ $(VENV)/.installed

# the kernels compiled ahead of time (numba.pycc; src/antiswing/compiled.py says why), rebuilt
# when a kernel's module changes
KERNEL_SOURCES := src/antiswing/compiled.py tools/build_kernels.py \
	$(addprefix src/antiswing/,models/antiswing_law.py models/payload.py models/kinematics.py \
	models/spherical.py planning/flatness.py planning/minimax.py simulation/closedloop.py)
AOT := src/antiswing/_aot.json

$(AOT): $(VENV)/.installed $(KERNEL_SOURCES)
	$(BIN)/python -c "import setuptools" 2>/dev/null || $(BIN)/pip install -q setuptools
	$(BIN)/python tools/build_kernels.py || echo "numba compiles the kernels at their first use instead"

demo: $(VENV)/.installed $(AOT)
	$(BIN)/python -m antiswing.campaigns.demo --out out/demo

lint: $(STAMP)
	$(BIN)/ruff check src tests examples benchmarks tools
	$(BIN)/ruff format --check src tests examples benchmarks tools

typecheck: $(STAMP)
	$(BIN)/mypy

check: lint typecheck

# Debian's chromium (the report's browser test) and Mesa EGL (offscreen video); the tests that
# need them skip, saying why, if these fail
system:
	-@bash .ci/install-browser
	-@bash .ci/install-gl

test: check system
	$(MAKE) --no-print-directory kernels
	$(BIN)/python -m pytest

$(VENV)/.installed-bench: $(BIN)/python pyproject.toml
	$(BIN)/pip install -q -e '.[test,bench]'
	touch $@ $(VENV)/.installed

# every benchmark: medians and ratios against plain versions run in the same process
bench: $(VENV)/.installed-bench $(AOT)
	for b in kinematics flatness planner startup robust payload closedloop sweep; do \
		$(BIN)/python benchmarks/bench_$$b.py || exit 1; done

kernels: $(AOT)

docs: $(VENV)/.installed $(AOT)
	$(BIN)/python -m antiswing.campaigns.reproduction --out docs/reproduction.md

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache src/antiswing/_aot*
