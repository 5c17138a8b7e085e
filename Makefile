# Two entry points, `make report` and `make test`; each builds .venv on first use.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
# The stamp is keyed on pyproject.toml, so editing the dependencies reinstalls.
STAMP := $(VENV)/.installed-$(shell sha256sum pyproject.toml | cut -c1-16)
HYPOTHESIS_PROFILE ?= $(if $(filter true,$(CI)),ci,dev)
export HYPOTHESIS_PROFILE

.PHONY: install report test lint bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check --upgrade pip
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[engines,report,test,fast,mjcf,dask,mesh]'
	rm -f $(VENV)/.installed-*
	touch $@

report: $(STAMP)
	$(VENV)/bin/mtr-dyn report --out reports

lint: $(STAMP)
	$(VENV)/bin/ruff check .

# The suite in parallel, one pytest-xdist worker per core, at most TEST_WORKERS (each
# test's tmp_path is its worker's; the ci profile's derandomized examples do not depend
# on the worker). TEST_WORKERS=0: one process.
TEST_WORKERS ?= 4
test: lint
	$(VENV)/bin/pytest $(if $(filter 0,$(TEST_WORKERS)),,-n auto --maxprocesses=$(TEST_WORKERS))

# One table, ours against the strongest peer (benchmarks/README.md); a few minutes, plus
# 1-3 min the first time to compile the native peer into build/. BENCH_ARGS=--quick: ~30 s.
BENCH_ARGS ?=
bench: $(STAMP)
	$(PY) benchmarks/bench.py --markdown build/bench.md $(BENCH_ARGS)

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache .hypothesis tests/artifacts
