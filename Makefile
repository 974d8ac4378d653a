# The README's commands. `make help` lists them.
VENV   ?= .venv
PY     := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(VIRTUAL_ENV)/bin:$(PATH)

LOCK   := requirements-dev.txt
CARGO  := cargo --locked

.PHONY: help setup lock build demo test test-rust test-python lint test-slow fuzz bench clean

help:  ## list the commands
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-13s %s\n", $$1, $$2}'

# Every tool and test dependency at the exact version of $(LOCK), pip included, so that a new
# release of any of them cannot change what `make test` runs; `make lock` moves the pins.
$(VENV)/.installed: $(LOCK)
	python3 -m venv $(VENV)
	$(PY) -m pip install -q $$(grep '^pip==' $(LOCK))
	$(PY) -m pip install -q -r $(LOCK)
	touch $@

setup: $(VENV)/.installed  ## create the virtual environment with every pinned dependency

lock:  ## re-resolve the tools and test dependencies of pyproject.toml to today's newest and pin them in requirements-dev.txt (then run make test)
	rm -rf .venv-lock
	python3 -m venv .venv-lock
	.venv-lock/bin/python -m pip install -q --upgrade pip
	.venv-lock/bin/python -m pip install -q $$(python3 tools/dev_requirements.py)
	{ echo "# The exact tools and test dependencies that make setup installs: written by make lock,"; \
	  echo "# from tools/dev_requirements.py (pyproject.toml's build backend and dev extra)."; \
	  .venv-lock/bin/python -m pip freeze --all; } > $(LOCK)
	rm -rf .venv-lock

# pip's editable install of the package alone (--no-deps: its dependencies are the pinned ones),
# built by the pinned maturin in release mode against Cargo.lock as committed.
build: setup  ## build the Rust core and install the Python package (editable) into the venv
	MATURIN_PEP517_ARGS=--locked $(PY) -m pip install -q --no-deps --no-build-isolation -e .

demo: build  ## build everything and run the demo (nonconvex curve, f = 10, writes ./curveflow-out/)
	curveflow demo

test-rust:  ## formatting, lints, API docs and tests of the Rust crates
	cargo fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc -p curveflow --no-deps
	$(CARGO) test -p curveflow --release

lint: build  ## ruff, mypy (strict, as pyproject.toml says), and the .pyi stubs checked against the compiled extension
	ruff check python tests examples benchmarks tools
	ruff format --check python tests examples benchmarks tools
	$(PY) -m mypy python/curveflow
	$(PY) -m mypy.stubtest curveflow._core

test-python: build  ## the fast Python test suite (every table has a fast test)
	$(PY) -m pytest -q

test: build test-rust lint test-python  ## build everything and run all the tests (what CI runs)

test-slow: build  ## the full reproductions of every table of both papers, and the property tests with 1000 examples each
	$(PY) -m pytest -q -m slow

# The fuzz campaign of docs/testing.md on one core: FUZZ_CASES cases of seed FUZZ_SEED from
# case FUZZ_FIRST; a progress line every 10⁶ cases, and the failing cases to replay alone with
# CURVEFLOW_FUZZ_CASE. `cargo test` runs 4000 cases of seed 1 every time.
FUZZ_SEED  ?= 1
FUZZ_FIRST ?= 0
FUZZ_CASES ?= 10000000
fuzz:  ## fuzz every entry point of the Rust core (FUZZ_CASES=10000000 FUZZ_SEED=1: about 2 minutes)
	CURVEFLOW_FUZZ_SEED=$(FUZZ_SEED) CURVEFLOW_FUZZ_FIRST=$(FUZZ_FIRST) CURVEFLOW_FUZZ_CASES=$(FUZZ_CASES) \
	  nice $(CARGO) test -p curveflow --release --test fuzz fuzz_campaign -- --ignored --nocapture

bench: build  ## the criterion benches (best of 3 runs, with the target ratios) and the Python benchmarks
	$(PY) benchmarks/ratios.py
	$(PY) benchmarks/bench.py
	$(PY) benchmarks/sweep.py

clean:  ## remove build outputs and the venv
	cargo clean
	rm -rf $(VENV) .venv-lock curveflow-out
