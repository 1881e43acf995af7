"""The one registry of propellant laws, in report order; a new law is one module that registers itself."""

from __future__ import annotations

from ...errors import InputError
from .base import Materials, PropellantLaw

_LAWS: dict[str, type[PropellantLaw]] = {}


def register(law: type[PropellantLaw]) -> type[PropellantLaw]:
    """Add a law class to the registry (a decorator); its `name` must be new."""
    if not law.name or not law.name.isidentifier():
        raise ValueError(f"a propellant law needs an identifier as its name; got {law.name!r}")
    if law.name in _LAWS:
        raise ValueError(f"a propellant law named {law.name!r} is registered already")
    _LAWS[law.name] = law
    return law


def unregister(name: str) -> None:
    """Remove a law (for a test's extra law)."""
    _LAWS.pop(name, None)


def law_names() -> tuple[str, ...]:
    """Every registered law's name in report order (:attr:`PropellantLaw.rank`): the assumptions."""
    return tuple(sorted(_LAWS, key=lambda name: _LAWS[name].rank))


def law_class(name: str) -> type[PropellantLaw]:
    """The class of a registered law, or :class:`InputError` naming the allowed ones."""
    if not isinstance(name, str) or name not in _LAWS:
        raise InputError("assumption", f"unknown assumption {name!r}; allowed: {', '.join(law_names())}")
    return _LAWS[name]


def available_laws(materials: Materials) -> dict[str, PropellantLaw]:
    """Name -> law, for every law whose data `materials` has."""
    out = {}
    for name in law_names():
        built = _LAWS[name].from_materials(materials)
        if built is not None:
            out[name] = built
    return out


def color(name: str) -> str | None:
    """The law's color in every figure (None for a name that is not a law)."""
    return _LAWS[name].color if name in _LAWS else None
