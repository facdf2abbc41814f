# fsapio — every developer and CI command. `make help` lists them.
# Needs only cargo and python3: the first target that needs Python creates .venv and
# installs the pinned tools of requirements-dev.txt into it.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

VENV ?= .venv
VENV_ABS := $(abspath $(VENV))
PY := $(VENV_ABS)/bin/python
STAMP := $(VENV_ABS)/.requirements-installed
# Build with the venv's interpreter so cargo and maturin share one pyo3 configuration.
export PYO3_PYTHON := $(PY)
CARGO ?= cargo
# Sources whose change requires rebuilding the extension (the general frames are compiled in).
NATIVE_SOURCES := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml Cargo.lock pyproject.toml python/fsapio/frames/general.json

.PHONY: help venv build wheel run test test-rust test-python test-wheel lint docs docs-figures fmt bench fuzz soak clean

help: ## List the targets
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk -F ':.*## ' '{printf "  make %-12s %s\n", $$1, $$2}'

$(STAMP): requirements-dev.txt
	python3 -m venv $(VENV_ABS)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt
	touch $@

venv: $(STAMP) ## Create .venv with the pinned development tools

$(VENV_ABS)/.native-built: $(STAMP) $(NATIVE_SOURCES)
	VIRTUAL_ENV=$(VENV_ABS) PATH=$(VENV_ABS)/bin:$$PATH $(VENV_ABS)/bin/maturin develop --release --locked --quiet
	touch $@

build: $(VENV_ABS)/.native-built ## Build the Rust extension (release) into .venv

# The wheel reuses the release build of `make build` (same profile, features and
# interpreter: cargo finds the compiled crates up to date and only links and packs).
dist/.built: $(VENV_ABS)/.native-built $(shell find python -name '*.py' -o -name '*.pyi' -o -name py.typed) $(shell find python/fsapio/_examples -type f) README.md
	rm -rf dist
	VIRTUAL_ENV=$(VENV_ABS) PATH=$(VENV_ABS)/bin:$$PATH $(VENV_ABS)/bin/maturin build --release --locked --quiet --out dist
	$(VENV_ABS)/bin/maturin sdist --out dist
	touch $@

wheel: dist/.built ## The abi3 wheel and the sdist in dist/ (maturin, release profile; stubs and py.typed inside)

run: build ## The main job: the paper scenario — every controller side by side, then fsa-pio's files and figures in out/paper/
	$(PY) examples/paper.py
	$(VENV_ABS)/bin/fsapio run paper --controller fsa-pio --out out/paper

# The examples are not built here (four more links that no test runs); `make lint`'s
# clippy --all-targets checks that they compile. The release dependency tree is the one
# `make build` compiled (see [profile.release] in Cargo.toml).
test-rust: $(STAMP) ## Rust unit, property and doc tests (release profile, shared with the wheel)
	$(CARGO) test --workspace --release --locked --tests
	$(CARGO) test --workspace --release --locked --doc

# One pytest worker per core (pytest-xdist): most of the suite waits on subprocesses
# and native calls, so two workers on two cores took 307 s where one took 383 s
# (the same machine, the same load).
PYTEST_WORKERS ?= auto
test-python: build ## Python tests (PYTEST_WORKERS=0: in this one process)
	$(PY) -m pytest -n $(PYTEST_WORKERS)

test-wheel: wheel ## Install the wheel into a fresh venv outside the checkout; run the README tour and `fsapio run paper` there
	$(PY) tests/wheel/check_wheel.py --dist dist

test: build test-rust test-python test-wheel ## Build everything and run every Rust and Python test, then the installed-wheel check

lint: build docs ## rustfmt, clippy (-D warnings), ruff, mypy (python/fsapio, [tool.mypy] of pyproject.toml), the stub checked against the built module (mypy.stubtest), the docs built with warnings as errors
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets --locked -- -D warnings
	$(VENV_ABS)/bin/ruff check python tests benchmarks examples tools
	$(VENV_ABS)/bin/ruff format --check python tests benchmarks examples tools
	$(VENV_ABS)/bin/mypy
	$(PY) -m mypy.stubtest fsapio._fsapio

docs: $(STAMP) ## The documentation site in site/ (mkdocs + mkdocstrings) and the crates' rustdoc: pages and the API reference from the docstrings; any warning, Sphinx role left or undocumented parameter fails (tools/check_api_docs.py)
	NO_MKDOCS_2_WARNING=1 $(VENV_ABS)/bin/mkdocs build --strict --quiet
	$(PY) tools/check_api_docs.py --site site --src python
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps --locked --quiet

docs-figures: build ## Redraw the figures of the method, zones, scenario-file, envs and benchmark pages into docs/figures/ (tools/doc_figures.py; by hand, not by make test)
	$(PY) tools/doc_figures.py --out docs/figures

fmt: $(STAMP) ## Format Rust and Python sources in place
	$(CARGO) fmt --all
	$(VENV_ABS)/bin/ruff format python tests benchmarks examples tools
	$(VENV_ABS)/bin/ruff check --fix python tests benchmarks examples tools

bench: build ## Every benchmark side by side (criterion; fsapio vs NumPy, vs ORCA, vs Dask); ratios printed, all written to benchmarks/RESULTS.md
	$(PY) benchmarks/results.py --cargo $(CARGO) --out benchmarks/RESULTS.md

# cargo-fuzz needs nightly-only flags; the stock stable toolchain accepts them with
# RUSTC_BOOTSTRAP=1 (the fuzz crate only). cargo-fuzz is installed into .tools once.
FUZZ_SECONDS ?= 60
CARGO_FUZZ := $(abspath .tools)/bin/cargo-fuzz
$(CARGO_FUZZ):
	$(CARGO) install cargo-fuzz --locked --version 0.13.2 --root $(abspath .tools)

fuzz: $(CARGO_FUZZ) ## Fuzz every target of fuzz/ for FUZZ_SECONDS each (seeds: fuzz/seeds/)
	for target in $$(cd fuzz && $(CARGO_FUZZ) list --fuzz-dir .); do \
		mkdir -p fuzz/corpus/$$target; \
		RUSTC_BOOTSTRAP=1 $(CARGO_FUZZ) run --fuzz-dir fuzz -O $$target \
			fuzz/corpus/$$target fuzz/seeds/$$target -- -max_total_time=$(FUZZ_SECONDS); \
	done

soak: build ## Soak test: 1 000 drones × 100 000 steps, memory must stay flat (~15 min)
	$(PY) tests/soak/run_soak.py

clean: ## Remove build products and the virtual environment
	$(CARGO) clean
	rm -rf $(VENV_ABS) .pytest_cache .hypothesis .ruff_cache dist site
