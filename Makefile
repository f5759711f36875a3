# make demo: install what is missing, run the default scene (the paper's rigid tank, 3D).
# make test: install what is missing, run the tests (the fast tier; make test-slow: the long
# validations; CI runs both).
.PHONY: setup demo test test-slow lint
PY := .venv/bin/python

setup:
	@bash scripts/setup.sh

demo: setup
	$(PY) -m fsi.cli run scenes/rigid_tank.toml --out runs/rigid_tank --force

# the tests run on every core (pytest-xdist): the fast tier each file in one worker (its module
# fixtures once), the slow tier test by test (a few long tests share a file)
test: setup
	$(PY) -m pytest -q -n auto --dist loadfile -m "not slow"

test-slow: setup
	$(PY) -m pytest -q -n auto --dist load -m slow

lint: setup
	.venv/bin/ruff check . && .venv/bin/ruff format --check .
