# Two commands from a fresh clone: `make run` and `make test`.
#
# Both install the exact dependency set of requirements/lock.txt (hashes checked), the
# set the suite passed with; pyproject.toml keeps the ranges for those who install
# walker as a library. `make lock` refreshes the lock, `make test-latest` tries the
# newest releases the ranges allow in a venv of its own.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
LOCK := requirements/lock.txt
SCENARIO ?= forward
LATEST := .venv-latest

.PHONY: run test test-robots lint types contracts ci soak bench clean baselines \
	baselines-check mutate lock test-latest wheel hashes hashes-check docs results \
	bench-json figures

$(BIN)/walker: pyproject.toml $(LOCK) examples/ankle_zmp_stabilizer/pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check --require-hashes -r $(LOCK)
	$(BIN)/pip install --quiet --disable-pip-version-check --no-deps -e .
	# The example stabilizer package, a plugin installed as a user installs theirs: the
	# tests run it through walker run, walker sweep and its own baselines
	# (tests/sim/test_example_stabilizer.py). --no-deps: its "walker" is the line above.
	$(BIN)/pip install --quiet --disable-pip-version-check --no-deps -e examples/ankle_zmp_stabilizer
	touch $(BIN)/walker

run: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/walker run $(SCENARIO) --log logs/run.mcap
	@echo
	@echo "walker is installed in $(VENV): 'source $(VENV)/bin/activate' puts 'walker' on your PATH"
	@echo "(or call $(BIN)/walker). Next: walker report logs/run.mcap --plot logs/run.png"

test: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m pytest -q

lint: $(BIN)/walker
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

types: $(BIN)/walker
	$(BIN)/mypy walker

# The import layers of pyproject.toml's [tool.importlinter] (docs: development).
contracts: $(BIN)/walker
	$(BIN)/lint-imports

# What .ci/run checks, in the order that fails fastest.
ci: lint types contracts docs test baselines-check

# The documentation site, warnings as errors: build/docs/index.html.
docs: $(BIN)/walker
	$(BIN)/sphinx-build -q -W --keep-going -b html docs build/docs
	@echo "docs: build/docs/index.html"

# The results pages and the README's results tables, from the JSON the measurements
# leave (tests/baselines/*.json, docs/results/bench.json).
results: $(BIN)/walker
	$(BIN)/python docs/results/render.py

# walker bench's figures for the results page (minutes; on an idle machine).
bench-json: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python docs/results/bench_json.py

# The README's and the docs' pictures (robots, a passing and a failing report).
figures: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python docs/figures.py

# Every short scenario on Talos and G1 too (the default suite runs four on each).
test-robots: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m pytest -q -m robots

soak: $(BIN)/walker
	$(BIN)/python -m pytest -q -m soak

bench: $(BIN)/walker
	$(BIN)/walker bench

clean:
	rm -rf $(VENV) $(LATEST) build dist *.egg-info

# Rerun every scenario on every robot, stabilizer on and off, and rewrite
# tests/baselines/baselines*.json (a few minutes); review `git diff` and commit it.
baselines: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.baselines --update --robot all
	$(BIN)/python docs/results/render.py

# The same runs, compared with the committed baselines (exit 1 on any figure outside).
baselines-check: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.baselines --robot all

# Targeted single-line mutations of the controller (tests/mutations.py), each against a
# focused test selection in a temporary copy of the tree; prints the kill ratio. Not CI.
mutate: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.mutations

# Re-solve the lock from pyproject.toml's ranges, to the newest releases they allow
# (Linux x86-64, CPython 3.11: the machines the suite runs on). Run `make test` after.
lock: $(BIN)/walker
	$(BIN)/pip install --quiet --disable-pip-version-check 'uv>=0.4'
	$(BIN)/uv pip compile pyproject.toml --extra test --upgrade --generate-hashes \
		--python-version 3.11 --python-platform x86_64-manylinux_2_28 \
		--no-header --annotation-style line -o $(LOCK)

# The newest releases the ranges allow, in a venv of their own, and the suite on them:
# drift shows here before it reaches the lock. Not part of CI.
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/pip install --quiet --disable-pip-version-check --upgrade -e '.[test]'
	$(LATEST)/bin/pip install --quiet --disable-pip-version-check --no-deps -e examples/ankle_zmp_stabilizer
	$(LATEST)/bin/pip freeze --all --exclude-editable | grep -v '^pip==' \
		| tr 'A-Z_' 'a-z-' | sort > $(LATEST)/versions.txt
	@echo "newest releases against the lock (< lock, > newest; nothing: the same):"
	diff <(grep -o '^[A-Za-z0-9_.-]*==[^ ]*' $(LOCK) | tr 'A-Z_' 'a-z-' | sort) \
		$(LATEST)/versions.txt || true
	MUJOCO_GL=egl $(LATEST)/bin/python -m pytest -q

# The wheel, with the robots and scenarios inside (tests/sim/test_wheel.py installs it).
wheel: $(BIN)/walker
	$(BIN)/python -m build --wheel --outdir dist .

# Per-period state hashes recorded with this machine's float path, then compared: the
# bit-for-bit check of a change that must not move the physics (tests/state_hashes.py).
hashes: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.state_hashes record

hashes-check: $(BIN)/walker
	MUJOCO_GL=egl $(BIN)/python -m tests.state_hashes check
