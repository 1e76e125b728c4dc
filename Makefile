# Two entry points (see README): `make run` and `make test` (the linter, then the tests).
# Both create ./.venv unless a virtual environment is active, install exactly the
# versions in requirements/dev.lock, then the project itself (editable, with its
# C++ extension, built against the locked build tools); both are safe to repeat.
# `make lock` refreshes the lock files (see README, "Dependencies").
VENV ?= $(if $(VIRTUAL_ENV),$(VIRTUAL_ENV),$(CURDIR)/.venv)
PY := $(VENV)/bin/python
STAMP := $(VENV)/.auvfleet-installed
MISSION ?= examples/paper_mission.yaml
LOCK_VENV := $(CURDIR)/.lock-venv
PIP_TOOLS := pip-tools==7.7.0
# The Ray version is the one in the runtime lock unless RAY=x.y.z is given; an
# image rayproject/ray:x.y.z-py311-cpu must exist for it.
RAY ?= $(shell sed -n 's/^ray==//p' requirements/runtime.lock)
COMPILE = CUSTOM_COMPILE_COMMAND="make lock" $(LOCK_VENV)/bin/pip-compile --quiet --upgrade --strip-extras --allow-unsafe \
	--no-emit-index-url --no-emit-find-links --all-build-deps --upgrade-package ray==$(RAY)

.PHONY: install run test bench lock

$(STAMP): pyproject.toml setup.py requirements/dev.lock $(wildcard core/sim/native/*.cpp core/sim/native/*.hpp)
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements/dev.lock
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	@touch $@

install: $(STAMP)

run: install
	$(VENV)/bin/auvfleet run $(MISSION)

test: install
	$(PY) -m ruff check .
	$(PY) -m pytest $(PYTEST_ARGS)

bench: install
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

# Re-resolve both lock files to the newest versions pyproject.toml allows (Ray
# stays at $(RAY)), and point the Dockerfile's base image at that Ray.
lock:
	@test -x $(LOCK_VENV)/bin/pip-compile || { python3 -m venv $(LOCK_VENV) && $(LOCK_VENV)/bin/pip install --quiet $(PIP_TOOLS); }
	$(COMPILE) -o requirements/runtime.lock pyproject.toml
	$(COMPILE) --extra test -c requirements/runtime.lock -o requirements/dev.lock pyproject.toml
	sed -i 's/^ARG RAY_VERSION=.*/ARG RAY_VERSION=$(RAY)/' Dockerfile
