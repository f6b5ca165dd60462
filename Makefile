# Two entry points, each setting up what is missing on first use:
#   make run   - the built-in default: synthesize a Harvester program with PBR, evaluated on 1000 seeds
#   make test  - the test suite (what CI runs)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: run test bench fmt clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[dev,rl,highway]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/pbrlang synth tasks/karel/harvester.toml --no-sketch --out out/karel

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/pbrlang bench interpreter --out out/bench
	$(BIN)/pbrlang bench karel --tables 5,6 --methods prog --trials 5 --budget 120 --out out/bench/sket_prog
	$(BIN)/pbrlang bench karel --tables 1,2,4 --methods pbr --trials 3 --budget 120 --out out/bench/pbr

fmt: $(STAMP)
	$(BIN)/pbrlang fmt programs

clean:
	rm -rf $(VENV) build dist *.egg-info
