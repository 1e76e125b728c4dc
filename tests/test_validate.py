"""core.validate: each check returns what it accepts, or an InputError naming the field and the range."""
from __future__ import annotations

import math

import numpy as np
import pytest

from core import validate
from core.errors import InputError


def _message(check, *args, **kwargs) -> str:
    with pytest.raises(InputError) as ei:
        check(*args, **kwargs)
    return str(ei.value)


def test_numbers_state_their_range_and_the_value():
    assert validate.number("x", 3, 0, 5) == 3.0 and isinstance(validate.number("x", 3, 0, 5), float)
    assert validate.positive("x", np.float32(0.5)) == 0.5
    assert _message(validate.positive, "depth_m", 12000, 11000.0, unit="m") == \
        "depth_m: must be <= 11000 (allowed range (0, 11000] m), got 12000"
    assert _message(validate.positive, "mass_kg", -1.0, unit="kg") == "mass_kg: must be > 0 kg, got -1.0"
    assert _message(validate.number, "t", -1, 0, unit="s") == "t: must be >= 0 s, got -1"
    assert _message(validate.number, "f", 1.0, 1, 10, lo_open=True) == "f: must be > 1 (allowed range (1, 10]), got 1.0"
    assert _message(validate.number, "f", 1.0, 0, 1, hi_open=True) == "f: must be < 1 (allowed range [0, 1)), got 1.0"
    assert _message(validate.positive, "v", math.nan, 3) == "v: must be a finite number in (0, 3], got nan"
    assert _message(validate.positive, "v", math.inf) == "v: must be a finite number > 0, got inf"
    for bad in ("3", True, None, [1.0]):
        assert _message(validate.number, "v", bad, 0, 1).startswith("v: must be a number in [0, 1], got ")


def test_integers_refuse_booleans_and_floats():
    assert validate.integer("n", np.int64(4), 1) == 4 and type(validate.integer("n", np.int64(4), 1)) is int
    assert _message(validate.integer, "n", 0, 1) == "n: must be >= 1, got 0"
    assert _message(validate.integer, "n", 2.0, 1) == "n: must be an integer >= 1, got 2.0"
    assert _message(validate.integer, "n", True, 0, 9) == "n: must be an integer in [0, 9], got True"
    assert _message(validate.integer, "seed", 2**63, 0, 2**63 - 1).startswith(
        "seed: must be <= 9223372036854775807 (allowed range [0, 9223372036854775807])")


def test_choices_mappings_lists_and_strings():
    assert validate.one_of("kind", "mount", ("next", "mount")) == "mount"
    assert _message(validate.one_of, "kind", "glued", ("next", "mount")) == \
        "kind: must be one of ['next', 'mount'], got 'glued'"
    assert "got True" in _message(validate.one_of, "id", True, [0, 1])  # True == 1, but not an id
    assert "got [1]" in _message(validate.one_of, "id", [1], {1, 2})  # unhashable: not a member
    assert validate.mapping("theta", {"a": 1}) == {"a": 1}
    assert _message(validate.mapping, "theta", [1], "an object of name: number") == \
        "theta: must be an object of name: number, got a list"
    assert _message(validate.array, "nodes", [], "a non-empty list", non_empty=True) == \
        "nodes: must be a non-empty list, got an empty list"
    assert _message(validate.array, "edges", None) == "edges: must be a list, got null"
    assert validate.text("model", None, optional=True) is None and validate.text("model", "", non_empty=False) == ""
    assert _message(validate.text, "symbol", "") == "symbol: must be a non-empty string, got ''"
    assert _message(validate.text, "model", 3, optional=True, non_empty=False) == \
        "model: must be a string or null, got 3"
