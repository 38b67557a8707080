# The two commands of the README: `make run` and `make test`. Everything they need is built
# here from scratch: a virtual environment, the Rust core (maturin) and the Python package.
# `make run` installs what running needs; `make test` adds the tools of development.

VENV    := .venv
PY      := $(VENV)/bin/python
BUILT   := $(VENV)/.dav-built
DEV     := $(VENV)/.dav-dev
ORACLES := $(VENV)/.dav-oracles
# The packages of one optional-dependencies group of pyproject.toml, one a line.
EXTRA    = $(PY) -c "import sys, tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies'][sys.argv[1]]))"
PIP      = xargs -d '\n' $(PY) -m pip install --quiet --disable-pip-version-check
SOURCES := Cargo.toml pyproject.toml $(shell find crates -name '*.rs' -o -name 'Cargo.toml')

.PHONY: install install-dev install-oracles run run-quick test test-rust test-python lint bench clean

install: $(BUILT)

install-dev: $(DEV)

install-oracles: $(ORACLES)

$(PY):
	@echo "making the virtual environment $(VENV)"
	@python3 -m venv $(VENV)
	@$(PY) -m pip install --quiet --disable-pip-version-check --upgrade pip "maturin>=1.7,<2"

$(BUILT): $(PY) $(SOURCES)
	@echo "building the Rust core and the dav package (a few minutes the first time)"
	@VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet \
		> $(VENV)/build.log 2>&1 || { cat $(VENV)/build.log; exit 1; }
	@touch $@

$(DEV): $(BUILT) pyproject.toml
	@echo "installing the test and lint tools (the 'dev' extras of pyproject.toml)"
	@$(EXTRA) dev | $(PIP)
	@touch $@

$(ORACLES): $(DEV) pyproject.toml
	@echo "installing the Robotics Toolbox and Pinocchio, the body tests' oracles (about 550 MB)"
	@$(EXTRA) oracles | $(PIP)
	@touch $@

run: $(BUILT)
	$(VENV)/bin/dav teach

# The first command's quick form (CI): serve for 15 s with the scripted teacher, then stop,
# check that the brain was saved, and replay the recording into a second brain.
run-quick: $(BUILT)
	rm -rf results/teach-quick
	$(VENV)/bin/dav teach --seconds 15 --port 8765 --folder results/teach-quick
	$(VENV)/bin/dav navigate --world msu-floor2 --brain results/teach-quick/brain.dav --wander --minutes 0.2 --json
	$(VENV)/bin/dav replay results/teach-quick/session-*.mcap --brain results/teach-quick/replayed.dav

test: test-rust test-python

test-rust:
	cargo test --release -p dav-core

test-python: $(DEV)
	OPENBLAS_NUM_THREADS=1 $(VENV)/bin/pytest

lint: $(DEV)
	cargo fmt --all --check
	cargo clippy --release --all-targets -- -D warnings
	$(VENV)/bin/ruff check python tests bench tools
	$(VENV)/bin/ruff format --check python tests bench tools
	$(VENV)/bin/lint-imports

bench: $(DEV)
	$(PY) -m pip install --quiet "river>=0.21" "ir-sim>=2" "scikit-image>=0.22" "atheris>=2.3"
	$(PY) bench/ihdr_cross.py
	$(PY) bench/ccipca.py
	$(PY) bench/ihdr_scaling.py
	$(PY) bench/ihdr_robot.py
	$(PY) bench/architecture.py
	$(PY) bench/sim.py
	$(PY) bench/planner.py
	$(PY) bench/large_map.py
	$(PY) bench/body.py
	$(PY) bench/base_circle_gain.py
	$(PY) bench/navigator.py
	$(PY) bench/teacher.py
	$(PY) bench/teach.py
	$(PY) bench/server.py
	$(PY) bench/fuzz_protocol.py
	$(PY) bench/attention_levers.py
	$(PY) bench/navigate_levers.py
	$(PY) bench/wall_following_settings.py
	$(PY) bench/crowd_settings.py
	$(PY) bench/barn_tuning.py

clean:
	rm -rf $(VENV) target results
