"""Checks of values a caller gives, in one style: each returns the value it accepts or raises
`core.errors.InputError(field, message)`, the message naming the allowed range and the value
(docs/service.md's "Mission limits" style):

    depth_m: must be <= 11000 (allowed range (0, 11000] m), got 12000
    topologies: must be an integer >= 1, got 'many'
    edges[0].kind: must be one of ['next', 'contains', 'mount', 'mirror'], got 'glued'

Booleans are never numbers here; NumPy scalars are.
"""
from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from typing import Any, TypeVar

import numpy as np

from core.errors import InputError

T = TypeVar("T")

_INTEGERS = (int, np.integer)
_NUMBERS = (int, float, np.integer, np.floating)


def is_integer(value: Any) -> bool:
    """An int (or NumPy integer), not a bool."""
    return isinstance(value, _INTEGERS) and not isinstance(value, bool)


def is_number(value: Any) -> bool:
    """An int or float (or NumPy scalar of either), not a bool; maybe not finite."""
    return isinstance(value, _NUMBERS) and not isinstance(value, (bool, np.bool_))


def _fmt(x: float) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _show(value: Any) -> str:
    return repr(value.item() if isinstance(value, np.generic) else value)


def interval(lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False, hi_open: bool = False,
             unit: str = "") -> str:
    """The allowed range as the messages state it: "(0, 1]", "[1, 64]", "> 0", ">= 0 s"."""
    unit = f" {unit}" if unit else ""
    if math.isinf(hi) and math.isinf(lo):
        return ""
    if math.isinf(hi):
        return f"{'>' if lo_open else '>='} {_fmt(lo)}{unit}"
    if math.isinf(lo):
        return f"{'<' if hi_open else '<='} {_fmt(hi)}{unit}"
    return f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}{unit}"


def _in_range(x: float, value: Any, field: str, lo: float, hi: float, lo_open: bool, hi_open: bool,
              allowed: str) -> None:
    below = x < lo or (lo_open and x == lo)
    if not (below or x > hi or (hi_open and x == hi)):
        return
    if math.isinf(lo) or math.isinf(hi):  # one bound: `allowed` is it ("> 0 kg")
        raise InputError(field, f"must be {allowed}, got {_show(value)}")
    bound = f"{'>' if lo_open else '>='} {_fmt(lo)}" if below else f"{'<' if hi_open else '<='} {_fmt(hi)}"
    raise InputError(field, f"must be {bound} (allowed range {allowed}), got {_show(value)}")


def _phrase(allowed: str) -> str:
    if not allowed:
        return ""
    return f" {allowed}" if allowed[0] in "<>" else f" in {allowed}"


def number(field: str, value: Any, lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False,
           hi_open: bool = False, unit: str = "") -> float:
    """A finite number within [lo, hi] (either end open), as a float."""
    allowed = interval(lo, hi, lo_open=lo_open, hi_open=hi_open, unit=unit)
    if not is_number(value):
        raise InputError(field, f"must be a number{_phrase(allowed)}, got {_show(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(field, f"must be a finite number{_phrase(allowed)}, got {_show(value)}")
    _in_range(x, value, field, lo, hi, lo_open, hi_open, allowed)
    return x


def positive(field: str, value: Any, hi: float = math.inf, *, unit: str = "") -> float:
    """A finite number in (0, hi], as a float."""
    return number(field, value, 0, hi, lo_open=True, unit=unit)


def integer(field: str, value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """An integer (not a bool, not a float) within [lo, hi], as an int."""
    low = -math.inf if lo is None else lo
    high = math.inf if hi is None else hi
    allowed = interval(low, high)
    if not is_integer(value):
        raise InputError(field, f"must be an integer{_phrase(allowed)}, got {_show(value)}")
    n = int(value)
    _in_range(n, value, field, low, high, False, False, allowed)
    return n


def one_of(field: str, value: T, allowed: Collection[T]) -> T:
    """One of `allowed` (compared with ==; a bool is none of them, though True == 1)."""
    try:
        ok = not isinstance(value, bool) and value in allowed
    except TypeError:  # an unhashable value against a set or dict
        ok = False
    if not ok:
        raise InputError(field, f"must be one of {list(allowed)}, got {_show(value)}")
    return value


def mapping(field: str, value: Any, what: str = "an object") -> Mapping:
    """A mapping; `what` describes it in the message ("an object of name: number")."""
    if not isinstance(value, Mapping):
        raise InputError(field, f"must be {what}, got {_kind(value)}")
    return value


def array(field: str, value: Any, what: str = "a list", *, non_empty: bool = False) -> list:
    """A list (a JSON array), not empty with `non_empty`; `what` describes it in the message
    ("a non-empty list", "a list of [rule_name, node_id] pairs")."""
    if not isinstance(value, list):
        raise InputError(field, f"must be {what}, got {_kind(value)}")
    if non_empty and not value:
        raise InputError(field, f"must be {what}, got an empty list")
    return value


def text(field: str, value: Any, *, optional: bool = False, non_empty: bool = True) -> str | None:
    """A string (non-empty unless `non_empty=False`; None allowed with `optional`)."""
    if value is None and optional:
        return None
    if not isinstance(value, str) or (non_empty and not value):
        what = "a non-empty string" if non_empty else "a string"
        raise InputError(field, f"must be {what}{' or null' if optional else ''}, got {_show(value)}")
    return value


def _kind(value: Any) -> str:
    """What a wrong value is, for a message: "a list", "a string", "null", "a number"."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if is_number(value):
        return "a number"
    return {list: "a list", tuple: "a list", dict: "an object"}.get(type(value), type(value).__name__)


__all__ = ["array", "integer", "interval", "is_integer", "is_number", "mapping", "number", "one_of", "positive",
           "text"]
