# Two entry points (see README): `make run` and `make test`.
# Both create ./.venv unless a virtual environment is active, install the
# project (editable, with its C++ extension) and are safe to repeat.
VENV ?= $(if $(VIRTUAL_ENV),$(VIRTUAL_ENV),$(CURDIR)/.venv)
PY := $(VENV)/bin/python
STAMP := $(VENV)/.auvfleet-installed
MISSION ?= examples/paper_mission.yaml

.PHONY: install run test bench

$(STAMP): pyproject.toml setup.py $(wildcard core/sim/native/*.cpp core/sim/native/*.hpp)
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@touch $@

install: $(STAMP)

run: install
	$(VENV)/bin/auvfleet run $(MISSION)

test: install
	$(PY) -m pytest $(PYTEST_ARGS)

bench: install
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done
