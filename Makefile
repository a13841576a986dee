# Each target bootstraps .venv on a fresh machine (python3 and make are all it needs), with exactly the
# versions of the lock files in requirements/ (every file hash-checked). `make lock` updates them on purpose.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
UV := $(BIN)/uv
# uv never downloads a Python of its own here, and reads no configuration of the machine it runs on
export UV_PYTHON_DOWNLOADS := never
export UV_NO_CONFIG := 1
# the installed packages are compiled to bytecode once, at install: where PYTHONDONTWRITEBYTECODE is set
# (as in many CI and container set-ups), every process would otherwise compile rerun, scipy and the rest
# from source again (1.3 s of each command's start)
export UV_COMPILE_BYTECODE := 1
LOCK_FLAGS := --universal --python-version 3.11 --generate-hashes --fork-strategy fewest --quiet

.PHONY: match test test-fast lint lint-check test-latest bench models notebooks striker lock clean

# uv from its hash-checked wheel, then an exact sync of the lock (removing anything else), then the project
$(BIN)/.test: requirements.txt requirements/uv.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r requirements/uv.txt
	$(UV) pip sync --quiet --python $(BIN)/python --require-hashes requirements.txt
	$(UV) pip install --quiet --python $(BIN)/python --no-deps --no-build-isolation -e .
	rm -f $(BIN)/.bench $(BIN)/.notebooks $(BIN)/.train $(BIN)/.kernel
	touch $@

# the compiled kernels (the localization's and soccer's) into numba's on-disk cache (about 30 s once; every later
# process loads them in 1 s)
$(BIN)/.kernel: localization/kernel.py soccer/kernels.py $(BIN)/.test
	$(BIN)/python -c "from localization import kernel; kernel.warm(); from soccer import kernels; kernels.warm()"
	touch $@

# the extras beside it, from locks constrained to the same versions (added, nothing else changes)
$(BIN)/.bench: requirements/bench.txt $(BIN)/.test
	$(UV) pip install --quiet --python $(BIN)/python --require-hashes -r requirements/bench.txt
	touch $@

$(BIN)/.notebooks: requirements/notebooks.txt $(BIN)/.test
	$(UV) pip install --quiet --python $(BIN)/python --require-hashes -r requirements/notebooks.txt
	touch $@

$(BIN)/.train: requirements/train.txt $(BIN)/.test
	$(UV) pip install --quiet --python $(BIN)/python --require-hashes -r requirements/train.txt
	touch $@

match: $(BIN)/.kernel
	$(BIN)/soccer match --seed 1 --log match.parquet --rrd match.rrd

test: $(BIN)/.kernel lint-check
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup

# ruff, configured in pyproject.toml: the lint and the format are part of the suite; `make lint` fixes them
lint-check: $(BIN)/.test
	$(BIN)/ruff check --quiet .
	$(BIN)/ruff format --check --quiet .

lint: $(BIN)/.test
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

# the inner loop: everything but the tests marked slow
test-fast: $(BIN)/.kernel lint-check
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup -m "not slow"

# the suite on the newest versions the ranges of pyproject.toml allow, in .venv-latest; the tests marked
# `locked` (answers bound to the locked physics) skip there and say why
test-latest: $(BIN)/.test
	test -x .venv-latest/bin/pip || $(UV) venv --quiet --seed --allow-existing --python $(BIN)/python .venv-latest
	$(UV) pip install --quiet --python .venv-latest/bin/python --upgrade -e '.[test,fast]' setuptools
	.venv-latest/bin/python -m pytest -q -n 2 --dist loadgroup

bench: $(BIN)/.bench $(BIN)/.kernel
	$(BIN)/soccer bench world --json
	$(BIN)/soccer bench localization --json
	$(BIN)/soccer bench decision --json
	$(BIN)/soccer bench match --json
	$(BIN)/soccer bench tournament --json

# the pass classifiers the agents play with, and the episodes they learnt from (soccer computes in the portable
# mode, so that the same bits come out on every x86-64 CPU): E3's (fnb, gnb, fnb_learned), from its 1,000 training
# episodes of seed 0; then the match classifiers (fnb_match, gnb_match, fnb_match_learned), from the passes of 30
# self-play matches of random, fnb and gnb on seeds 100-109, which no evaluation uses (about 4 minutes on 2 cores)
models: $(BIN)/.kernel
	$(BIN)/soccer experiment passing --seed 0 --train 1000 --test 1 --models soccer/agent/data \
		--save-episodes soccer/agent/data/e3_training.parquet
	$(BIN)/soccer harvest --policies random,fnb,gnb --seeds 100:110 --out soccer/agent/data/match_passes.parquet
	$(BIN)/soccer train --episodes soccer/agent/data/match_passes.parquet --models soccer/agent/data
	$(BIN)/soccer train --episodes soccer/agent/data/match_passes.parquet --models soccer/agent/data --lanes

# JupyterLab on the notebooks; open the address it prints (--allow-root: containers run as root)
notebooks: $(BIN)/.notebooks
	$(BIN)/jupyter lab --no-browser --allow-root notebooks

# examples/train_striker.py: PPO (skrl on JAX) learns soccer3d/OneVsOneAtBall-v0 in about 10 minutes on 2 cores,
# then plays 100 fresh episodes against a random policy's (docs/learning.md); into striker/
striker: $(BIN)/.train $(BIN)/.kernel
	$(BIN)/python examples/train_striker.py --out striker

# the lock files again, from the newest versions the ranges allow (with the uv of the lock)
lock: $(BIN)/.test
	$(UV) pip compile pyproject.toml --extra test --extra dev --extra dist --extra fast -c requirements/lock.in $(LOCK_FLAGS) -o requirements.txt
	$(UV) pip compile requirements/uv.in -c requirements.txt $(LOCK_FLAGS) -o requirements/uv.txt
	$(UV) pip compile pyproject.toml --extra test --extra dev --extra bench -c requirements.txt $(LOCK_FLAGS) -o requirements/bench.txt
	$(UV) pip compile pyproject.toml --extra test --extra dev --extra notebooks -c requirements.txt $(LOCK_FLAGS) -o requirements/notebooks.txt
	$(UV) pip compile pyproject.toml --extra test --extra dev --extra train -c requirements.txt $(LOCK_FLAGS) -o requirements/train.txt

clean:
	rm -rf $(VENV) .venv-latest build *.egg-info
