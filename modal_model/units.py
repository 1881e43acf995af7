"""Quantities with units at the edges: strings such as ``"14.85 in"`` parsed with pint to SI floats."""

from __future__ import annotations

import math
from functools import cache

import pint

from .errors import InputError


@cache
def registry() -> pint.UnitRegistry:
    """The shared pint registry (created once: building it costs a few hundred milliseconds)."""
    return pint.UnitRegistry()


def parse_quantity(value: object, units: str, field: str, *, positive: bool = True) -> float:
    """Parse a string with units and return its magnitude in SI.

    Parameters
    ----------
    value : object
        The raw value from a case file or command line, e.g. ``"200 psi"``. Bare numbers are refused:
        every dimensional value must say its units.
    units : str
        SI units the value is converted to, e.g. ``"m"``, ``"Pa"``, ``"kg/m**3"``, ``"Pa*s**1.0"``.
    field : str
        Name used in error messages.
    positive : bool
        Require a finite value > 0.

    Returns
    -------
    float
        The magnitude in `units`.
    """
    ureg = registry()
    target = ureg.Unit(units)
    example = f'"1 {target:~}"'
    if isinstance(value, bool) or not isinstance(value, str):
        raise InputError(field, f"must be a string with units, e.g. {example}; got {value!r}")
    try:
        quantity = ureg.Quantity(value)
    except (pint.PintError, ValueError, TypeError, AttributeError, SyntaxError) as exc:
        raise InputError(field, f"cannot read {value!r} as a quantity with units ({exc})") from None
    if not isinstance(quantity, pint.Quantity):
        raise InputError(field, f"must be a string with units, e.g. {example}; got {value!r}")
    if quantity.dimensionality != target.dimensionality:
        raise InputError(
            field,
            f"{value!r} has dimension {quantity.dimensionality}, expected {target.dimensionality} "
            f"(e.g. {example})",
        )
    magnitude = float(quantity.to(target).magnitude)
    if not math.isfinite(magnitude):
        raise InputError(field, f"must be finite; got {value!r}")
    if positive and magnitude <= 0.0:
        raise InputError(field, f"must be > 0; got {value!r}")
    return magnitude


def require_finite(value: float, field: str, *, positive: bool = True, minimum: float | None = None) -> float:
    """Check a plain number (already SI) and return it as float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(field, f"must be a number; got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise InputError(field, f"must be finite; got {value!r}")
    if positive and number <= 0.0:
        raise InputError(field, f"must be > 0; got {value!r}")
    if minimum is not None and number < minimum:
        raise InputError(field, f"must be >= {minimum}; got {value!r}")
    return number
