# Locomotion Studio: `make run` sets up and starts the studio; `make test` sets up and runs
# the whole suite. Both work from a fresh clone: every install step lives here.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
HOST   ?= 127.0.0.1
PORT   ?= 8000

.PHONY: run test install install-test chromium postgres wrk bench lint clean validate

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# Same steps as the Dockerfile: a venv and an editable install of the project.
$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

install: $(VENV)/.installed
install-test: $(VENV)/.installed-test

run: install
	$(BIN)/python -m app --host $(HOST) --port $(PORT)

chromium:
	@sh scripts/ensure-chromium.sh

# The database tests start a throwaway PostgreSQL cluster with Debian's server binaries.
postgres:
	@sh scripts/ensure-postgres.sh

test: install-test chromium postgres
	STUDIO_REQUIRE_BROWSER=1 STUDIO_REQUIRE_POSTGRES=1 $(BIN)/python -m pytest

# The validation report (both papers beside the studio and MuJoCo / closed forms / sympy),
# fast and slow cases; the JSON is committed so that a diff shows what moved.
validate: install-test
	$(BIN)/python -m app validate --out docs/validation/report.json --out docs/validation/report.html

# wrk drives bench_api and bench_load (Debian's package).
wrk:
	@command -v wrk >/dev/null || (apt-get update -qq && apt-get install -y -qq wrk)

bench: install wrk
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

lint: install-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf $(VENV) .pytest_cache test-artifacts
