# The README's commands. Every target runs with the project's virtualenv first on the PATH, so
# the `python` that DVC's stage commands call is the environment's, whatever the calling shell has.
#   make demo                        set up, then run the pipeline on the embedded synthetic data
#   make test                        the test suite (what .ci/run runs after the demo)
#   make shared                      the same pipeline over the real samples in $PHUMA_SHARED/motions
#   make exp S="key=value ..."       one DVC experiment with Hydra overrides (dvc exp run -S ...)
#   make queue S="key=a,b,c"         queue a sweep of experiments, then run the queue
#   make repro S="key=value ..."     recompose params.yaml with overrides, then a plain dvc repro
#   make dvc ARGS="exp show"         any other DVC command, in the environment
# T="stage ..." limits shared / exp / repro to those stages (and what they need); `make -n <target>`
# prints the commands a target would run.
PYTHON ?= python3
VENV ?= .venv
BIN := $(abspath $(VENV))/bin
export PATH := $(BIN):$(PATH)
export DVC_NO_ANALYTICS := 1

S ?=
T ?=
ARGS ?=
SETTINGS := $(foreach s,$(S),-S $(s))

.PHONY: demo setup test shared exp queue repro dvc params bench browser caches

demo: setup
	python -m stages.compose
	dvc repro

setup: $(VENV)/.installed browser

# Headless Chromium checks the report pages (tests). Installed from Debian when missing and
# apt-get can run; without it the report tests fail (they are not skipped).
browser:
	@command -v chromium >/dev/null 2>&1 || { command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ] && \
		(apt-get install -y -qq --no-install-recommends chromium >/dev/null 2>&1 || \
		 (apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq --no-install-recommends chromium >/dev/null 2>&1)) \
		|| echo "chromium could not be installed: install it (apt-get install chromium) for the report tests"; }

# torch first, from its exact pin, so that no other package pulls a CUDA build of it. The
# bytecode is compiled after the installs on every core (pip compiles on one); like pip, files
# that do not compile on this Python (a package's tests for a newer one) are passed over.
$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --no-compile torch==2.13.0
	$(BIN)/pip install --quiet --no-compile -e ".[dev]"
	$(BIN)/python -c "import compileall, sysconfig; compileall.compile_dir(sysconfig.get_path('purelib'), quiet=2, workers=0)"
	touch $@

# Caches the tests need, built once per machine before them (not inside a test): Anny's
# body-model cache (~/.cache/anny) and MuJoCo Warp's compiled kernels (~/.cache/warp).
caches: $(VENV)/.installed
	python -m pipeline.caches

# Two pytest workers (pytest-xdist): the tests are independent; the longest go first, one to each
# worker, and the others follow one at a time to whichever worker is free (tests/conftest.py).
# One BLAS/OpenMP thread per worker, as the stages' own workers run (pipeline/parallel.py): two
# workers with a thread pool each, beside the DVC runs some tests start, oversubscribe 2 cores.
test: setup caches
	OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python -m pytest -n 2 --dist load --maxschedchunk 1

shared: setup
	python -m stages.compose --check dataset=shared $(S)
	dvc exp run -S dataset=shared $(SETTINGS) $(T)

exp: setup
	python -m stages.compose --check $(S)
	dvc exp run $(SETTINGS) $(T)

queue: setup
	python -m stages.compose --check
	dvc exp run --queue $(SETTINGS)
	dvc exp run --run-all

repro: setup
	python -m stages.compose $(S)
	dvc repro $(T)

dvc: setup
	dvc $(ARGS)

# Recompose params.yaml from conf/ (dvc exp run does this itself).
params: setup
	python -m stages.compose $(S)

bench: setup
	python -m pipeline.bench curation --json bench_results/curation.json
