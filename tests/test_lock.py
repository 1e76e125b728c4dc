"""The lock files are what is installed, and they satisfy pyproject.toml's ranges."""
from __future__ import annotations

import re
import tomllib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+)\s*$")


def _pins(name: str) -> dict[str, str]:
    pins: dict[str, str] = {}
    for line in (ROOT / "requirements" / name).read_text().splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            m = PIN.match(line)
            assert m, f"requirements/{name}: not an exact pin: {line!r}"
            pins[canonicalize_name(m.group(1))] = m.group(2)
    return pins


@pytest.fixture(scope="module")
def pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_every_locked_package_is_installed_at_its_locked_version():
    wrong = {}
    for name, pinned in _pins("dev.lock").items():
        try:
            installed = version(name)
        except PackageNotFoundError:
            installed = None
        if installed is None or Version(installed) != Version(pinned):
            wrong[name] = (pinned, installed)
    assert not wrong, f"(locked, installed) differ; `make install` installs the lock: {wrong}"


def test_the_dev_lock_agrees_with_the_runtime_lock():
    runtime, dev = _pins("runtime.lock"), _pins("dev.lock")
    assert set(runtime) <= set(dev), f"missing from dev.lock: {sorted(set(runtime) - set(dev))}"
    differ = {n: (v, dev[n]) for n, v in runtime.items() if dev[n] != v}
    assert not differ, differ


@pytest.mark.parametrize("lock, extras", [("runtime.lock", ()), ("dev.lock", ("test",))])
def test_the_locks_cover_and_satisfy_pyproject(pyproject, lock, extras):
    pins = _pins(lock)
    wanted = [Requirement(r) for r in pyproject["project"]["dependencies"]]
    wanted += [Requirement(r) for e in extras for r in pyproject["project"]["optional-dependencies"][e]]
    wanted += [Requirement(r) for r in pyproject["build-system"]["requires"]]
    for req in wanted:
        name = canonicalize_name(req.name)
        assert name in pins, f"{req} is not in requirements/{lock}"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"{lock} pins {name}=={pins[name]}, pyproject wants {req}")


def test_the_setup_commands_install_from_the_locks():
    make = (ROOT / "Makefile").read_text()
    assert re.search(r"pip install[^\n]*-r requirements/dev\.lock", make)
    assert re.search(r"pip install[^\n]*--no-deps[^\n]*--no-build-isolation[^\n]*-e \.", make)
    assert re.search(r"^lock:", make, re.M), "`make lock` refreshes the locks"
    ci = (ROOT / ".ci" / "run").read_text()
    assert re.search(r"^make test\b", ci, re.M)
