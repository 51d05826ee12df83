"""Phrasing: scene-model items to short phrases in en, es or nb (pure logic, no speech)."""

from app.phrasing.phrases import (
    HAZARD_TYPES,
    LANGUAGES,
    OBJECT_CLASSES,
    Phraser,
    centimetres,
    clock_hour,
    load_catalogue,
)

__all__ = ["HAZARD_TYPES", "LANGUAGES", "OBJECT_CLASSES", "Phraser", "centimetres",
           "clock_hour", "load_catalogue"]
