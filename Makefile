# The README's two commands: `make demo` (the main job) and `make test`. Both set up first.
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: setup demo test lint format models objects bench-fk clean

setup:
	@VENV=$(VENV) bash scripts/setup.sh

demo: setup
	$(BIN)/grasp-transfer demo --out results

# The browser test screenshots Meshcat pages with Debian's chromium, installed here when root.
test:
	@VENV=$(VENV) OPTIONAL_APT=chromium bash scripts/setup.sh
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest

lint: setup
	$(BIN)/ruff check .

format: setup
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

# Regenerate sdf/ from the parameter files in models/.
models: setup
	$(BIN)/python -m pipeline.modelgen

# Rebuild the bundled objects in models/objects/ from models/objects/catalog.yaml.
objects: setup
	$(BIN)/python -m pipeline.objects

bench-fk: setup
	$(BIN)/grasp-transfer bench-fk

clean:
	rm -rf $(VENV) results .pytest_cache .ruff_cache
