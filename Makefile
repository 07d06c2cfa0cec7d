# The README's two commands: `make demo` (the main job) and `make test`. Both set up first.
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: setup demo test lint format lock models objects bench-fk bench-batch docker-check clean

setup:
	@VENV=$(VENV) bash scripts/setup.sh

demo: setup
	$(BIN)/grasp-transfer demo --out results

# The browser test screenshots Meshcat pages with Debian's chromium, installed here when root. The
# tests run on every core (pytest-xdist); the Ray tests share one worker (their xdist_group).
test:
	@VENV=$(VENV) OPTIONAL_APT=chromium bash scripts/setup.sh
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -n auto --dist loadgroup

lint: setup
	$(BIN)/ruff check .

format: setup
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

# constraints.txt from the environment set up here (after an upgrade that was measured: the README's
# figures go with the versions they were measured with).
lock: setup
	@{ head -n 2 constraints.txt; $(BIN)/python -m pip freeze --exclude-editable; } > constraints.txt.new
	@mv constraints.txt.new constraints.txt
	@echo "constraints.txt: $$(grep -c '==' constraints.txt) pins"

# Regenerate sdf/ from the parameter files in models/.
models: setup
	$(BIN)/python -m pipeline.modelgen

# Rebuild the bundled objects in models/objects/ from models/objects/catalog.yaml.
objects: setup
	$(BIN)/python -m pipeline.objects

bench-fk: setup
	$(BIN)/grasp-transfer bench-fk

# Batch throughput on Ray with 1 and 2 local workers, side by side (about 10 minutes here).
bench-batch: setup
	$(BIN)/grasp-transfer bench-batch --count 24 --workers 1 2

# The Docker image's install path and default command, in a Debian root built by debootstrap (no
# Docker engine needed; root; long, so not part of `make test`).
docker-check:
	bash scripts/docker_check.sh

clean:
	rm -rf $(VENV) results .pytest_cache .ruff_cache
