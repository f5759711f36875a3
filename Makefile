# make demo: install what is missing, run the default scene (the paper's rigid tank, 3D).
# make test: install what is missing, run the tests (the fast tier; make test-slow: the long
# validations; CI runs both).
.PHONY: setup demo test test-slow lint
PY := .venv/bin/python

setup:
	@bash scripts/setup.sh

demo: setup
	$(PY) -m fsi.cli run scenes/rigid_tank.toml --out runs/rigid_tank --force

# the fast tier runs on every core (pytest-xdist), each file in one worker (its module fixtures
# once); the slow tier in one process: its long runs use every core through Numba's threads
test: setup
	$(PY) -m pytest -q -n auto --dist loadfile -m "not slow"

test-slow: setup
	$(PY) -m pytest -q -m slow

lint: setup
	.venv/bin/ruff check . && .venv/bin/ruff format --check .
