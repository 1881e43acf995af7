"""The case file's key tables: every table's keys with their meaning, unit, default and allowed values.

The parser checks each table against its :class:`Table` (missing and unknown keys, with a suggestion for a
likely typo) and docs/CASE_FILE.md is generated from the same tables (``scripts/case_file_reference.py``;
a test keeps the two equal), so the reference and the parser cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError, did_you_mean
from ..units import parse_quantity, require_finite


@dataclass(frozen=True)
class Key:
    """One key of a table.

    Attributes
    ----------
    name : str
    meaning : str
    unit : str
        For a quantity, the dimension it must have, as an SI unit (e.g. ``m``, ``Pa``); "" otherwise.
    kind : str
        What the value is: "quantity" (a string with units), "number", "string", "boolean", "table",
        "array of tables", "array".
    required : bool
    default : str
        What applies when the key is absent, as text ("" when required or nothing).
    allowed : str
        The values allowed, as text.
    """

    name: str
    meaning: str
    unit: str = ""
    kind: str = "quantity"
    required: bool = False
    default: str = ""
    allowed: str = ""


@dataclass(frozen=True)
class Table:
    """One table of a case file: its dotted path (``[]`` for an array of tables) and its keys."""

    path: str
    meaning: str
    keys: tuple[Key, ...]

    @property
    def required(self) -> set[str]:
        return {k.name for k in self.keys if k.required}

    @property
    def names(self) -> set[str]:
        return {k.name for k in self.keys}

    def check(self, table: object, where: str | None = None) -> dict:
        """`table` if it is a table with every required key and no unknown one, else :class:`InputError`
        naming the first bad key (`where`: the path to name, e.g. ``vehicle.stations[3]``)."""
        where = self.path if where is None else where
        return check_keys(table, where, self.required, self.names - self.required)


def check_keys(table: object, where: str, required: set[str], optional: set[str] = frozenset()) -> dict:
    """Check a TOML table for missing and unknown keys; return it.

    Raises
    ------
    InputError
        Naming the first missing or unknown key, with a suggestion for likely typos.
    """
    if not isinstance(table, dict):
        raise InputError(where or "case", f"must be a table ([{where}]); got {type(table).__name__}")
    allowed = required | optional
    for key in table:
        if key not in allowed:
            raise InputError(
                f"{where}.{key}" if where else key,
                f"unknown key{did_you_mean(key, allowed)} (allowed: {', '.join(sorted(allowed))})",
            )
    for key in sorted(required):
        if key not in table:
            raise InputError(f"{where}.{key}" if where else key, "missing (required)")
    return table


def quantity(table: dict, key: str, unit: str, where: str, *, positive: bool = True) -> float:
    """``table[key]`` as an SI float in `unit` (a string with units in the file)."""
    return parse_quantity(table[key], unit, f"{where}.{key}", positive=positive)


def number(table: dict, key: str, where: str, default: float, **limits) -> float:
    """``table.get(key, default)`` as a finite float (a plain number in the file)."""
    return require_finite(table.get(key, default), f"{where}.{key}", **limits)


def pair(value: object, where: str, example: str) -> list:
    """A two-element array, else :class:`InputError` with an example."""
    if not (isinstance(value, list) and len(value) == 2):
        raise InputError(where, f"must be two values, e.g. {example}; got {value!r}")
    return value


def si(value: float, unit: str) -> str:
    """A value in SI as a case file writes it: the shortest exact repr and the unit."""
    return f"{float(value)!r} {unit}"
