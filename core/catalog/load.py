"""Loading the catalog data file; a bad file fails here, naming file, entry and field."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import yaml
from pydantic import ValidationError

from core.catalog.models import Catalog
from core.errors import InputError

DEFAULT_CATALOG_PATH = Path(__file__).with_name("catalog.yaml")


class CatalogError(InputError):
    """The catalog file is unreadable or invalid."""

    def __init__(self, file: Path, entry: str, field: str, message: str):
        self.file = str(file)
        self.entry = entry
        self.catalog_field = field
        where = f"entry {entry!r}" + (f", field {field!r}" if field else "")
        super().__init__(f"{entry}.{field}" if field else entry, f"{file}: {where}: {message}")


def load_catalog(path: str | Path | None = None) -> Catalog:
    """Load and validate a catalog (the packaged one when `path` is None)."""
    p = Path(path) if path is not None else DEFAULT_CATALOG_PATH
    try:
        stat = p.stat()
    except OSError as e:
        raise CatalogError(p, "<file>", "", f"cannot read catalog: {e.strerror}") from None
    return _load_cached(str(p.resolve()), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _load_cached(path: str, _mtime_ns: int, _size: int) -> Catalog:
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as e:
        raise CatalogError(p, "<file>", "", f"not valid YAML: {e}") from None
    if not isinstance(data, dict):
        raise CatalogError(p, "<file>", "", "the top level must be a mapping")
    try:
        return Catalog.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        loc = [str(x) for x in err["loc"]]
        # loc is (table, entry id, field, ...) for entries, (field,) at the top.
        if len(loc) >= 3:
            entry, field = ".".join(loc[:2]), ".".join(loc[2:])
        elif len(loc) == 2:
            entry, field = loc[0], loc[1]
        else:
            entry, field = (loc[0] if loc else "<catalog>"), ""
        raise CatalogError(p, entry, field, err["msg"]) from None
