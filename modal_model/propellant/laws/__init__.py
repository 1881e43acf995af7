"""Propellant laws as types (:mod:`.base`), one module per law, one registry (:mod:`.registry`)."""

from . import elastic, prony, quasi_elastic, rigid  # noqa: F401  (each registers its law)
from .base import Materials, PropellantLaw
from .registry import available_laws, color, law_class, law_names, register, unregister

__all__ = [
    "Materials",
    "PropellantLaw",
    "available_laws",
    "color",
    "law_class",
    "law_names",
    "register",
    "unregister",
]
