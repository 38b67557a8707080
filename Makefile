# The two commands of the README: `make run` and `make test`. Everything they need is built
# here from scratch: a virtual environment, the Rust core (maturin) and the Python package.

VENV    := .venv
PY      := $(VENV)/bin/python
BUILT   := $(VENV)/.dav-built
SOURCES := Cargo.toml pyproject.toml $(shell find crates -name '*.rs' -o -name 'Cargo.toml')

.PHONY: install run run-quick test test-rust test-python lint bench clean

install: $(BUILT)

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip "maturin>=1.7,<2"

$(BUILT): $(PY) $(SOURCES)
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras dev
	touch $@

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

test-python: $(BUILT)
	OPENBLAS_NUM_THREADS=1 $(VENV)/bin/pytest

lint: $(BUILT)
	cargo fmt --all --check
	cargo clippy --release --all-targets -- -D warnings
	$(VENV)/bin/ruff check python tests bench tools
	$(VENV)/bin/ruff format --check python tests bench tools

bench: $(BUILT)
	$(PY) -m pip install --quiet "river>=0.21" "ir-sim>=2" "scikit-image>=0.22"
	$(PY) bench/ihdr_cross.py
	$(PY) bench/ccipca.py
	$(PY) bench/ihdr_scaling.py
	$(PY) bench/sim.py
	$(PY) bench/planner.py
	$(PY) bench/navigator.py
	$(PY) bench/teach.py
	$(PY) bench/attention_levers.py
	$(PY) bench/navigate_levers.py
	$(PY) bench/wall_following_settings.py

clean:
	rm -rf $(VENV) target results
