# The two commands of the README. Each creates .venv when missing and installs judder with what it needs.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# constraints.txt pins the tested set (issue 21): a fresh clone installs what the suite passed with
# pip byte-compiles the packages one file after another; compileall does it on every core (issue 19:
# a fresh install 45 -> 39 s on 2 cores, the same .pyc files)
$(STAMP): $(BIN)/python pyproject.toml constraints.txt
	$(BIN)/python -m pip install --quiet --no-compile -c constraints.txt -e ".[test]"
	$(BIN)/python -m compileall -q -j 0 "$$($(BIN)/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
	touch $(STAMP)

.PHONY: demo test bench bench-exudyn install
install: $(STAMP)

# `judder compile` compiles the kernels and the solver on every core when the cache lacks them
# (issue 19: a cold start in about 65 s on 2 cores instead of 100-145 s on one); nothing when cached
demo: $(STAMP)
	$(BIN)/judder compile
	$(BIN)/judder run judder_braking --report demo-output

test: $(STAMP)
	$(BIN)/judder compile
	$(BIN)/python -m pytest -q -n 2

bench: $(STAMP)
	$(BIN)/judder bench core

# judder against Exudyn on a bushing chain; Exudyn goes into its own venv (benchmarks/exudyn_chain)
bench-exudyn: $(STAMP)
	PY=$(PY) sh benchmarks/exudyn_chain/setup.sh
	$(BIN)/python benchmarks/exudyn_chain/run.py
