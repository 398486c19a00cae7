# `make demo`: set everything up and run the whole pipeline on the embedded synthetic data.
# `make test`: run the test suite (what .ci/run runs on a clean checkout).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: demo setup test bench params

# params.yaml is recomposed first so that a $$PHUMA_SHARED elsewhere than ../shared is picked up.
demo: setup
	$(BIN)/python -m stages.compose
	$(BIN)/dvc repro

setup: $(VENV)/.installed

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
