"""Quantities with units at the edges: strings such as ``"14.85 in"`` parsed with pint to SI floats.

Frequencies are read by kind, not by pint's dimension alone: pint takes the radian as dimensionless, so
rad/s, rpm and Hz share one dimension and pint converts "251.3 rad/s" to 251.3 Hz. Here a frequency unit is
either *cyclic* (Hz, kHz: cycles per unit time) or *angular* (rad/s, deg/s, rpm, rps, cycle/s: an angle per
unit time), converted exactly with ω = 2π f; a bare inverse time ("1/s", "1/min") names neither and is
refused (:func:`hz_per`), as is anything else (rad²/s, rad·Hz, %/s).
"""

from __future__ import annotations

import csv
import functools
import math
import numbers
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError

if TYPE_CHECKING:  # pint (which imports dask where it is installed) loads with the first quantity read
    import pint


@functools.cache
def registry() -> pint.UnitRegistry:
    """The shared pint registry (created once: building it costs a few hundred milliseconds)."""
    import pint

    return pint.UnitRegistry()


def _unreadable() -> tuple[type[Exception], ...]:
    """What pint raises for a string it cannot read as a quantity or unit."""
    import pint

    return (pint.PintError, ValueError, TypeError, AttributeError, SyntaxError, AssertionError)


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
    if isinstance(value, bool) or not isinstance(value, str):
        example = f'"1 {registry().Unit(units):~}"'
        raise InputError(field, f"must be a string with units, e.g. {example}; got {value!r}")
    match = _NUMBER_AND_UNIT.fullmatch(value)
    conversion = _conversion(match.group(2) or "dimensionless", units) if match else None
    if conversion is not None and conversion[1] == 0.0:  # a number and a plain unit: no parse of the number
        magnitude, problem = float(match.group(1)) * conversion[0], None
    else:
        magnitude, problem = _magnitude(value, units)
    if problem is not None:
        raise InputError(field, problem)
    if not math.isfinite(magnitude):
        raise InputError(field, f"must be finite; got {value!r}")
    if positive and magnitude <= 0.0:
        raise InputError(field, f"must be > 0; got {value!r}")
    return magnitude


#: The dimension every frequency unit has in pint (1/[time], the radian being dimensionless).
_PER_TIME = "1 / [time]"


def is_frequency(units: str) -> bool:
    """Whether `units` (a target such as ``"Hz"``) is a frequency, read by kind (module docstring)."""
    return str(registry().Unit(units).dimensionality) == _PER_TIME


@functools.lru_cache(maxsize=1024)
def hz_per(unit: str) -> tuple[float, str | None]:
    """How many hertz one `unit` is (1 for Hz, 1/(2π) for rad/s, 1/60 for rpm), or why the unit is refused.

    A unit is cyclic if it contains the hertz once and no angle, angular if its root units carry the radian
    once and it names no hertz; pint's magnitude in Hz resp. rad/s then gives the scale. A bare inverse time
    is refused: SI defines the hertz as 1/s, but engineers write 1/s for rad/s as often, and a 2π error in a
    load must not pass without a word.
    """
    ureg = registry()
    try:
        parsed = ureg.Unit(unit)
    except _unreadable() as exc:
        return math.nan, f"cannot read the unit {unit!r} ({exc})"
    if str(parsed.dimensionality) != _PER_TIME:
        return math.nan, f"{unit!r} is not a frequency (it has dimension {parsed.dimensionality})"
    hertz = sum(e for name, e in parsed._units.items() if ureg.parse_unit_name(name)[0][1] == "hertz")
    root = ureg.Quantity(1.0, parsed).to_root_units()
    angle = root.units._units.get("radian", 0)
    if hertz == 1 and angle == 0:
        return float(ureg.Quantity(1.0, parsed).to("Hz").magnitude), None
    if hertz == 0 and angle == 1:
        return float(ureg.Quantity(1.0, parsed).to("rad/s").magnitude) / (2.0 * math.pi), None
    if hertz == 0 and angle == 0:
        return math.nan, (
            f"{unit!r} does not say whether it counts cycles or radians per unit time: write Hz "
            "(cycles per second) or rad/s (ω = 2π f), or rpm"
        )
    return math.nan, f"{unit!r} mixes cycles and angles: write Hz, rad/s or rpm"


def frequency_in(quantity: pint.Quantity, unit: str) -> float:
    """A frequency quantity's magnitude in another frequency unit, by kind (rad/s to Hz is 1/(2π)).

    Raises ValueError naming what is wrong for a unit :func:`hz_per` refuses.
    """
    scale, problem = hz_per(str(quantity.units))
    target, target_problem = hz_per(unit)
    if problem or target_problem:
        raise ValueError(problem or target_problem)
    return float(quantity.magnitude) * scale / target


@functools.lru_cache(maxsize=8192)
def _magnitude(value: str, units: str) -> tuple[float, str | None]:
    """The magnitude of `value` in `units`, or what is wrong with it (cached: a study reads the same strings
    for every sample, and pint's parser is the cost of reading a case)."""
    ureg = registry()
    target = ureg.Unit(units)
    example = f'"1 {target:~}"'
    try:
        quantity = ureg.Quantity(value)
    except _unreadable() as exc:
        return math.nan, f"cannot read {value!r} as a quantity with units ({exc})"
    if not isinstance(quantity, ureg.Quantity):
        return math.nan, f"must be a string with units, e.g. {example}; got {value!r}"
    if quantity.dimensionality != target.dimensionality:
        return math.nan, (
            f"{value!r} has dimension {quantity.dimensionality}, expected {target.dimensionality} "
            f"(e.g. {example})"
        )
    if is_frequency(units):
        try:
            return frequency_in(quantity, units), None
        except ValueError as exc:
            return math.nan, f"{value!r}: {exc}"
    return float(quantity.to(target).magnitude), None


def require_finite(value: float, field: str, *, positive: bool = True, minimum: float | None = None) -> float:
    """Check a plain number (already SI) and return it as float."""
    if type(value) is float and 0.0 < value < math.inf and (minimum is None or value >= minimum):
        return value  # the common case, without the checks' cost (a study builds thousands of stations)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(field, f"must be a number; got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise InputError(field, f"must be finite; got {value!r}")
    if positive and number <= 0.0:
        raise InputError(field, f"must be > 0; got {value!r}")
    if minimum is not None and number < minimum:
        raise InputError(field, f"must be >= {minimum}; got {value!r}")
    return number


_NUMBER_AND_UNIT = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*")


@functools.lru_cache(maxsize=1024)
def _conversion(unit: str, target: str) -> tuple[float, float] | None:
    """(scale, offset) that take a number in `unit` to `target` (offset 0 but for degC and degF), or None
    if `unit` is not a unit of the target's dimension (the full parse then says what is wrong). A study
    writes each sample's values as new strings: parsing only their units once is what keeps reading
    thousands of cases cheap."""
    ureg = registry()
    if is_frequency(target):
        scale, problem = hz_per(unit)
        return None if problem else (scale / hz_per(target)[0], 0.0)
    try:
        zero = float(ureg.Quantity(0.0, unit).to(target).magnitude)
        one = float(ureg.Quantity(1.0, unit).to(target).magnitude)
    except _unreadable():
        return None
    return one - zero, zero


def number_and_unit(text: object) -> pint.Quantity:
    """``"25 degC"``, ``"200 psi"`` or ``"0.02"`` as a pint quantity, the number and the unit taken apart
    first: pint reads ``"25 degC"`` as 25 times an offset unit, which it refuses as ambiguous.

    Raises ValueError or a pint error for anything else (the callers name the field).
    """
    match = _NUMBER_AND_UNIT.fullmatch(text) if isinstance(text, str) else None
    if not match:
        raise ValueError(f"not a number followed by a unit: {text!r}")
    return registry().Quantity(float(match.group(1)), match.group(2) or "dimensionless")


def quantity_in(value: object, unit: str, field: str, *, positive: bool = True) -> float:
    """A value as a script or the command line gives it, in `unit` (SI).

    Parameters
    ----------
    value : float, str or pint.Quantity
        A number (taken in `unit`), a string with units (``"40 Hz"``, ``"10 kN*m"``; a bare number string is
        in `unit`, as on the command line), or a pint quantity of `unit`'s dimension. Frequencies convert by
        kind (module docstring): ``"251.3 rad/s"`` is 40 Hz.
    unit : str
        The SI unit the value is returned in.
    field : str
        Named in errors (an option or keyword argument).
    positive : bool
        Require a value > 0 (else any finite value).

    Raises
    ------
    InputError
        For any other type, a unit of another dimension, a non-finite value, or a value <= 0 where
        `positive`.
    """
    if isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            return parse_quantity(value.strip(), unit, field, positive=positive)
        return require_finite(number, field, positive=positive)
    if hasattr(value, "magnitude") and hasattr(value, "units"):  # a pint quantity, of any registry
        return parse_quantity(f"{float(value.magnitude)!r} {value.units:~}", unit, field, positive=positive)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        example = f'"1 {registry().Unit(unit):~}"'
        raise InputError(
            field, f"must be a number in {unit} or a string with units, e.g. {example}; got {value!r}"
        )
    return require_finite(value, field, positive=positive)


def temperature_in(value: object, field: str) -> float:
    """An absolute temperature in kelvin from a number (K), a string with units (``"-20 degC"``) or a pint
    quantity (offset units too); :func:`parse_temperature` says what is refused."""
    if hasattr(value, "magnitude") and hasattr(value, "units"):
        value = f"{float(value.magnitude)!r} {value.units:~}"
    if isinstance(value, str):
        return parse_temperature(value, field)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(
            field, f'must be a number in K or a temperature with units, e.g. "-20 degC"; got {value!r}'
        )
    return require_finite(value, field)


def parse_temperature(value: object, field: str) -> float:
    """An absolute temperature such as ``"-20 degC"``, ``"250 K"`` or ``"70 degF"``, in kelvin (> 0)."""
    match = _NUMBER_AND_UNIT.fullmatch(value) if isinstance(value, str) else None
    conversion = _conversion(match.group(2), "K") if match and match.group(2) else None
    if conversion is None:
        example = '"-20 degC" or "250 K"'
        raise InputError(field, f"must be a temperature with units, e.g. {example}; got {value!r}")
    kelvin = float(match.group(1)) * conversion[0] + conversion[1]
    if not (math.isfinite(kelvin) and kelvin > 0.0):
        raise InputError(field, f"must be above absolute zero; got {value!r}")
    return kelvin


_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]+?)\s*\[(?P<unit>[^\]]+)\]\s*$")


def read_table(path: str | Path, units: tuple[str, ...], field: str, example: str) -> np.ndarray:
    """A CSV whose header names every column's unit in brackets (``time [ms], torque [kN*m]``), in SI.

    Parameters
    ----------
    path : str or Path
    units : tuple of str
        The SI unit of each column, e.g. ``("s", "N*m")``; the header's units must have their dimensions.
    field : str
        Named in every error, e.g. ``--input-csv``.
    example : str
        A header to show in errors.

    Returns
    -------
    numpy.ndarray
        Shape (rows, len(units)), finite, in `units`.

    Raises
    ------
    InputError
        For a missing or unreadable file, a header without units or with wrong dimensions, fewer than two
        rows, non-numeric or non-finite values (naming the line).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(field, f"no such file {str(path)!r}")
    try:
        with path.open(newline="") as handle:
            rows = [r for r in csv.reader(handle) if r and any(c.strip() for c in r)]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(field, f"cannot read {str(path)!r}: {exc}") from None
    if len(rows) < 3:
        raise InputError(field, f"{path.name}: needs a header '{example}' and at least two rows")
    if len(rows[0]) != len(units):
        raise InputError(field, f"{path.name}: the header must have {len(units)} columns, '{example}'")
    scales = []
    for column, si in zip(rows[0], units, strict=True):
        match = _HEADER.match(column)
        if not match:
            raise InputError(
                field, f"{path.name}: header {column!r} must name its unit in brackets ('{example}')"
            )
        scales.append(parse_quantity(f"1 {match['unit']}", si, f"{field} header {column!r}"))
    try:
        data = np.array([[float(c) for c in r] for r in rows[1:]])
    except ValueError as exc:
        raise InputError(field, f"{path.name}: not a number ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(units):
        raise InputError(field, f"{path.name}: every row needs {len(units)} values")
    if not np.all(np.isfinite(data)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(data), axis=1))[0]) + 2
        raise InputError(field, f"{path.name}: non-finite value on line {bad}")
    return data * np.array(scales)[None, :]
