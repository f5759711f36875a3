# make demo: install what is missing, run the default scene (the paper's rigid tank, 3D).
# make test: install what is missing, run the tests.
.PHONY: setup demo test lint
PY := .venv/bin/python

setup:
	@bash scripts/setup.sh

demo: setup
	$(PY) -m fsi.cli run scenes/rigid_tank.toml --out runs/rigid_tank --force

test: setup
	$(PY) -m pytest -q

lint: setup
	.venv/bin/ruff check . && .venv/bin/ruff format --check .
