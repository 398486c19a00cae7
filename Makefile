# `make demo`: set everything up and run the whole pipeline on the embedded synthetic data.
# `make test`: run the test suite (what .ci/run runs on a clean checkout).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: demo setup test bench params browser

# params.yaml is recomposed first so that a $$PHUMA_SHARED elsewhere than ../shared is picked up.
demo: setup
	$(BIN)/python -m stages.compose
	$(BIN)/dvc repro

setup: $(VENV)/.installed browser

# Headless Chromium checks the report page (tests). Installed from Debian when missing and
# apt-get can run; otherwise that one check says it is skipped and why.
browser:
	@command -v chromium >/dev/null 2>&1 || { command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ] && \
		(apt-get install -y -qq --no-install-recommends chromium >/dev/null 2>&1 || \
		 (apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq --no-install-recommends chromium >/dev/null 2>&1)) \
		|| echo "chromium not installed: the report's browser check will be skipped"; }

# torch first, from its exact pin, so that no other package pulls a CUDA build of it.
$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet torch==2.13.0
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $@

test: setup
	$(BIN)/python -m pytest

# Recompose params.yaml from conf/ (dvc exp run does this itself).
params: setup
	$(BIN)/python -m stages.compose

bench: setup
	$(BIN)/python -m pipeline.bench curation --json bench_results/curation.json
