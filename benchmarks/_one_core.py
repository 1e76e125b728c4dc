"""Shared by the benchmarks: time on one core."""
from __future__ import annotations

import os


def pin_to_one_core() -> None:
    """Pin this process to its first allowed CPU (where the OS allows it)."""
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except (AttributeError, OSError):
        pass
