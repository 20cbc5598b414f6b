# Two commands from a fresh clone: `make run` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?= scenarios/forward.toml

.PHONY: run test lint soak bench clean

$(BIN)/walker: pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(BIN)/walker

run: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/walker run $(SCENARIO) --log logs/run.mcap

test: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m pytest -q

lint: $(BIN)/walker
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

soak: $(BIN)/walker
	$(BIN)/python -m pytest -q -m soak

bench: $(BIN)/walker
	$(BIN)/walker bench

clean:
	rm -rf $(VENV) build *.egg-info
