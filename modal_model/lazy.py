"""A package's public names loaded with their modules on first use (PEP 562).

``import modal_model``, ``import response`` and the command line's ``--help`` then load none of numpy's
heavier companions, the FMU libraries or matplotlib until a name that needs them is asked for.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping


def lazy_names(package: str, where: Mapping[str, str]) -> tuple[Callable[[str], object], Callable[[], list]]:
    """The ``__getattr__`` and ``__dir__`` of `package`, whose public name -> defining module (relative to
    it) is `where`; a name is looked up once and then kept in the package's namespace."""

    def __getattr__(name: str) -> object:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(where[name], package), name)
        setattr(sys.modules[package], name, value)  # once: later lookups skip this function
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *where})

    return __getattr__, __dir__
