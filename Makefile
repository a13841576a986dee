# Each target bootstraps .venv on a fresh machine (python3 and make are all it needs).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: match test bench models clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

match: $(STAMP)
	$(BIN)/soccer match --seed 1 --log match.parquet --rrd match.rrd

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/soccer bench world --json
	$(BIN)/soccer bench localization --json
	$(BIN)/soccer bench decision --json
	$(BIN)/soccer bench match --json

# the pass classifiers the agents play with: trained on E3's 1,000 training episodes of seed 0
models: $(STAMP)
	$(BIN)/soccer experiment passing --seed 0 --train 1000 --test 1 --models soccer/agent/data

clean:
	rm -rf $(VENV) build *.egg-info
