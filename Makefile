# The README's two commands: `make view` and `make test`. Both create .venv when missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
ARGS   ?=

.PHONY: view test lint typecheck unit slow bench bench-viewer reproduce install clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

## Serve the viewer on the default map (paper-exp1, IA* plan on screen).
view: $(STAMP)
	$(BIN)/iastar view $(ARGS)

## Every check CI runs: lint, format, types, then the whole test suite.
test: $(STAMP) lint typecheck unit

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: $(STAMP)
	$(BIN)/mypy

unit: $(STAMP)
	$(BIN)/python -m pytest -q $(ARGS)

## The long runs (all 34,290 Moving AI scenarios and other slow tests).
slow: $(STAMP)
	$(BIN)/python -m pytest -q --run-slow $(ARGS)

## Planner speed against SciPy's Dijkstra and pyastar2d (writes benchmarks/RESULTS.md).
bench: $(STAMP)
	$(BIN)/python benchmarks/bench_planner.py $(ARGS)

## Viewer latency, load time and playback rate (writes benchmarks/RESULTS.md).
bench-viewer: $(STAMP)
	$(BIN)/python benchmarks/bench_viewer.py $(ARGS)

## The paper's tables and the Moving AI claims, as committed in docs/results/ (~15 min).
reproduce: $(STAMP)
	$(BIN)/iastar bench paper --out docs/results/paper
	$(BIN)/iastar bench movingai --out docs/results/movingai

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache .hypothesis
