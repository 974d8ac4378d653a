# The README's commands. `make help` lists them.
VENV   ?= .venv
PY     := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(VIRTUAL_ENV)/bin:$(PATH)

.PHONY: help setup build demo test test-rust test-python lint test-slow bench bench-python clean

help:  ## list the commands
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-13s %s\n", $$1, $$2}'

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q "maturin>=1.5,<2" "numpy>=1.24" "matplotlib>=3.7" "pytest>=8" "ruff>=0.6" "mypy>=1.10" \
	    "tqdm>=4.66" "shapely>=2" "svgpathtools>=1.6" "scikit-image>=0.22" "xarray>=2023.1" "netCDF4>=1.6"
	touch $@

setup: $(VENV)/.installed  ## create the virtual environment with every dependency

build: setup  ## build the Rust core and install the Python package (editable) into the venv
	maturin develop --release -q

demo: build  ## build everything and run the demo (nonconvex curve, f = 10, writes ./curveflow-out/)
	curveflow demo

test-rust:  ## formatting, lints, API docs and tests of the Rust crates
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc -p curveflow --no-deps
	cargo test -p curveflow --release

lint: build  ## ruff, mypy (strict, as pyproject.toml says), and the .pyi stubs checked against the compiled extension
	ruff check python tests examples benchmarks
	ruff format --check python tests examples benchmarks
	$(PY) -m mypy python/curveflow
	$(PY) -m mypy.stubtest curveflow._core

test-python: build  ## the fast Python test suite (every table has a fast test)
	$(PY) -m pytest -q

test: build test-rust lint test-python  ## build everything and run all the tests (what CI runs)

test-slow: build  ## the full reproductions of every table of both papers
	$(PY) -m pytest -q -m slow

bench: build  ## the criterion benches (best of 3 runs, with the target ratios) and the Python benchmarks
	$(PY) benchmarks/ratios.py
	$(PY) benchmarks/bench.py

clean:  ## remove build outputs and the venv
	cargo clean
	rm -rf $(VENV) curveflow-out
