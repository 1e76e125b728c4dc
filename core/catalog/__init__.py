"""Component catalog: thrusters, battery, electronics + sonar bay, materials (data in catalog.yaml)."""
from core.catalog.load import DEFAULT_CATALOG_PATH, CatalogError, load_catalog
from core.catalog.models import (
    BatteryModel,
    BayModel,
    Catalog,
    CatalogDefaults,
    FairingMaterial,
    HullMaterial,
    ThrusterModel,
)

__all__ = [
    "DEFAULT_CATALOG_PATH",
    "BatteryModel",
    "BayModel",
    "Catalog",
    "CatalogDefaults",
    "CatalogError",
    "FairingMaterial",
    "HullMaterial",
    "ThrusterModel",
    "load_catalog",
]
