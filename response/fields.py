"""Case-file fields by path, as a user writes them: ``propellant.shear_modulus``,
``vehicle.springs[2].stiffness`` (arrays counted from 0, as the case reader's messages count them): read
from a case's TOML document and written into a copy of it, so that a changed value passes the same checks
as a value in a case file (what a dispersion study varies and an update fits)."""

from __future__ import annotations

import re

from modal_model import InputError

_PATH = re.compile(r"[A-Za-z_]\w*(\[\d+\])?(\.[A-Za-z_]\w*(\[\d+\])?)*")
_PART = re.compile(r"([A-Za-z_]\w*)((?:\[\d+\])?)")


def split_path(path: str, where: str) -> list[str | int]:
    """``a.b[2].c`` -> ``["a", "b", 2, "c"]``, or InputError naming `where`."""
    if not isinstance(path, str) or not _PATH.fullmatch(path):
        raise InputError(where, f"{path!r} is not a field path such as propellant.shear_modulus or "
                                "vehicle.springs[2].stiffness")  # fmt: skip
    keys: list[str | int] = []
    for name, index in _PART.findall(path):
        keys.append(name)
        if index:
            keys.append(int(index[1:-1]))
    return keys


def is_value(value: object) -> bool:
    """A plain number, or a string that is a number with units ("200 psi"); not a name such as "24"."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int | float):
        return True
    return (
        isinstance(value, str)
        and re.match(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[^\d\s]", value) is not None
    )


def value_fields(document: dict) -> list[str]:
    """Every path of the document that holds one number or quantity, array entries by index."""
    found: list[str] = []

    def walk(value: object, path: str) -> None:
        if isinstance(value, dict):
            for key, item in value.items():
                walk(item, f"{path}.{key}" if path else key)
        elif isinstance(value, list):
            for k, item in enumerate(value):
                if isinstance(item, dict):
                    walk(item, f"{path}[{k}]")
        elif is_value(value):
            found.append(path)

    walk(document, "")
    return found


def summarize(paths: list[str]) -> str:
    """The paths with each array's entries folded: ``vehicle.springs[0..29].stiffness``."""
    folded: dict[str, list[int]] = {}
    for path in paths:
        key = re.sub(r"\[\d+\]", "[#]", path)
        folded.setdefault(key, []).extend(int(i) for i in re.findall(r"\[(\d+)\]", path)[:1])
    out = []
    for key, indices in folded.items():
        if "[#]" in key:
            key = key.replace("[#]", f"[{min(indices)}..{max(indices)}]", 1).replace("[#]", "[..]")
        out.append(key)
    return ", ".join(out)


def field_value(document: dict, path: str, where: str) -> object:
    """The value at `path`: a number or a quantity string, or InputError naming `where` and the fields that
    hold one."""
    value: object = document
    for key in split_path(path, where):
        present = (
            isinstance(value, dict) and isinstance(key, str) and key in value
        ) or (isinstance(value, list) and isinstance(key, int) and key < len(value))  # fmt: skip
        if not present:
            raise InputError(
                where, f"unknown field {path!r}; fields with a value: {summarize(value_fields(document))}"
            )
        value = value[key]
    if not is_value(value):
        raise InputError(where, f"{path} is not a single number or quantity (it is {value!r})")
    return value


def write_field(document: dict, path: str, value: object) -> None:
    """Put `value` at `path` of a shallow copy of a document: the tables and arrays on the way are copied
    before they change (a missing table is made), so the document it was copied from, which others share,
    stays as it was."""
    *parents, leaf = split_path(path, path)
    table: dict | list = document
    for key, after in zip(parents, [*parents[1:], leaf], strict=True):
        current = table[key] if isinstance(table, list) or key in table else None
        copy = list(current) if isinstance(current, list) else dict(current or {})
        if isinstance(after, int) and not isinstance(copy, list):
            raise InputError(path, f"{key} is not an array")
        table[key] = copy
        table = copy
    table[leaf] = value
