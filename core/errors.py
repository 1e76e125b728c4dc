"""Errors that the CLI and the API turn into one clear line (CLI exit 2, HTTP 422)."""
from __future__ import annotations


class AuvfleetError(Exception):
    """Base class for every error auvfleet raises on purpose."""


class InputError(AuvfleetError, ValueError):
    """Bad user input. The message names the field (and the allowed range)."""

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(f"{field}: {message}")


class InfeasibleError(AuvfleetError):
    """The problem is well formed but has no solution; the message says why."""
