# The two commands of the README's Quick start: `make demo` and `make test`.
# Each creates .venv, installs what it needs and builds the extension in release mode.
# `make docs` builds the documentation site (docs/) into docs/_build/html; `make test` builds it too.

SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
DEMO_STAMP := $(VENV)/.demo-deps
TEST_STAMP := $(VENV)/.test-deps
DOCS_STAMP := $(VENV)/.docs-deps
PY_SOURCES := python tests tools benches docs/conf.py
PIP := $(PY) -m pip install --quiet --disable-pip-version-check

# The package's dependencies and one of its extras, read from pyproject.toml (one list to keep).
pyproject_requirements = $$($(PY) -c "import tomllib; p = tomllib.load(open('pyproject.toml', 'rb'))['project']; print(' '.join(p['dependencies'] + p['optional-dependencies']['$(1)']))")

.PHONY: demo reproduce test build rust-checks python-checks docs bench peers fuzz clean

$(PY):
	python3 -m venv $(VENV)

# What the demo needs: the build tool, numpy and the figures' matplotlib.
$(DEMO_STAMP): pyproject.toml | $(PY)
	$(PIP) "maturin>=1.7,<2" $(call pyproject_requirements,plot)
	touch $@

# What the tests need besides: the oracles (pinocchio, coal), the linters, Ray, pyarrow, meshcat.
$(TEST_STAMP): pyproject.toml $(DEMO_STAMP)
	$(PIP) $(call pyproject_requirements,test)
	touch $@

# pyproject's `docs` extra (Sphinx, MyST).
$(DOCS_STAMP): pyproject.toml $(DEMO_STAMP)
	$(PIP) $(call pyproject_requirements,docs)
	touch $@

# pip's "Ignoring <package>: markers ..." lines for the extras not installed are dropped.
build: $(DEMO_STAMP)
	set -o pipefail; VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		maturin develop --release --quiet 2>&1 | { grep -v '^Ignoring ' || true; }

demo: build
	@mkdir -p out
	$(VENV)/bin/basepose demo table --plot out/table.png

reproduce: build
	$(VENV)/bin/basepose reproduce --out docs/figures

rust-checks:
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	cargo test --workspace
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet

python-checks: build $(TEST_STAMP)
	$(VENV)/bin/ruff check $(PY_SOURCES)
	$(VENV)/bin/ruff format --check $(PY_SOURCES)
	$(PY) -m mypy
	$(PY) -m mypy.stubtest basepose._basepose
	$(PY) -m pytest

# The documentation site: the guide pages and the API reference, which autodoc reads from the
# built package; warnings are errors. tests/test_docs.py runs the pages' examples.
docs: build $(DOCS_STAMP)
	$(VENV)/bin/sphinx-build -q -W --keep-going -b html docs docs/_build/html

test: rust-checks python-checks docs

bench:
	cargo bench -p basepose

# The peer benchmark (BENCHMARKS.md, "Peers"): installs pyproject's `bench` extra into
# .venv, then runs benches/peers.py (COUNT tasks per robot, default 1000).
COUNT ?= 1000
peers: build $(TEST_STAMP)
	$(PIP) $(call pyproject_requirements,bench)
	$(PY) benches/peers.py --count $(COUNT)

# The long fuzz run (the short run is part of `make test`): CASES cases per property.
CASES ?= 20000
fuzz: build $(TEST_STAMP)
	BASEPOSE_FUZZ_CASES=$(CASES) cargo test --release -p basepose --test fuzz
	BASEPOSE_FUZZ_CASES=$(CASES) $(PY) -m pytest -q tests/test_robustness.py tests/test_errors.py tests/test_fuzz.py

clean:
	rm -rf $(VENV) target docs/_build
