# Two commands from a fresh clone: `make run` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?= scenarios/forward.toml

.PHONY: run test test-robots lint contracts soak bench clean baselines mutate

$(BIN)/walker: pyproject.toml examples/ankle_zmp_stabilizer/pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,robots]'
	# The example stabilizer package, a plugin installed as a user installs theirs: the
	# tests run it through walker run, walker sweep and its own baselines
	# (tests/sim/test_example_stabilizer.py). --no-deps: its "walker" is the line above.
	$(BIN)/pip install --quiet --no-deps -e examples/ankle_zmp_stabilizer
	touch $(BIN)/walker

run: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/walker run $(SCENARIO) --log logs/run.mcap

test: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m pytest -q

lint: $(BIN)/walker
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# The import layers of pyproject.toml's [tool.importlinter]: a module imports only from
# the layers below its own.
contracts: $(BIN)/walker
	$(BIN)/lint-imports

# Every short scenario on Talos and G1 too (the default suite runs four on each).
test-robots: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m pytest -q -m robots

soak: $(BIN)/walker
	$(BIN)/python -m pytest -q -m soak

bench: $(BIN)/walker
	$(BIN)/walker bench

clean:
	rm -rf $(VENV) build *.egg-info

# Rerun every scenario on every robot, stabilizer on and off, and rewrite
# tests/baselines/baselines*.json (a few minutes); review `git diff` and commit it.
baselines: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.baselines --update --robot all

# Targeted single-line mutations of the controller (tests/mutations.py), each against a
# focused test selection in a temporary copy of the tree; prints the kill ratio. Not CI.
mutate: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.mutations
