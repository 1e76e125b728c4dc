"""Service-level errors (the API maps them to 404 and 409)."""
from __future__ import annotations

from core.errors import AuvfleetError


class NotFoundError(AuvfleetError):
    def __init__(self, resource: str, ident: object):
        self.resource = resource
        self.ident = ident
        super().__init__(f"{resource} {ident} not found")


class ConflictError(AuvfleetError):
    """The request is well formed but the resource's state does not allow it."""
