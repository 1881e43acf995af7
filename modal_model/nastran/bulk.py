"""NASTRAN bulk data read into cards: small field (8 characters), large field (``NAME*``, 16 characters)
and free field (commas), continuations (``+``, ``*``, a blank first field, or a free-field line starting
with a comma), ``$`` comments, ``INCLUDE``, and the executive and case-control sections skipped up to
``BEGIN BULK``.

Only the format is read here; what the cards mean is :mod:`modal_model.nastran.stick`'s job. Every card keeps
where it came from (file and line), so that an error can name it. Continuation lines are taken in order
(their markers are not matched: every modern deck, and every pre-processor we know, writes them so).
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError

_INCLUDE = re.compile(r"^\s*INCLUDE\s+(['\"]?)(.+?)\1\s*$", re.IGNORECASE)
#: NASTRAN's exponent without the E: 1.5+3, -2.-4.
_BARE_EXPONENT = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)$")


@dataclass(frozen=True)
class Card:
    """One bulk data entry: its name (upper case, no ``*``) and data fields 2, 3, ... as text (stripped, upper
    case; ``""`` for a blank field), with the file and line of its first line."""

    name: str
    fields: tuple[str, ...]
    file: str
    line: int

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}"

    def field(self, k: int) -> str:
        """Data field `k` (0 is the card's field 2), ``""`` when absent."""
        return self.fields[k] if k < len(self.fields) else ""

    @property
    def label(self) -> str:
        """``CBAR 12`` (its name and id, the first field), for messages."""
        return f"{self.name} {self.field(0)}".strip()

    def error(self, message: str) -> InputError:
        return InputError(f"{self.label} ({self.where})", message)

    def integer(self, k: int, meaning: str, default: int | None = None) -> int:
        return self._value(k, meaning, default, _integer, "an integer")

    def real(self, k: int, meaning: str, default: float | None = None) -> float:
        return self._value(k, meaning, default, read_real, "a number")

    def _value(self, k: int, meaning: str, default, parse, kind: str):
        text = self.field(k)
        if not text:
            if default is None:
                raise self.error(f"field {k + 2} ({meaning}) is blank; {kind} is required")
            return default
        value = parse(text)
        if value is None:
            raise self.error(f"field {k + 2} ({meaning}) must be {kind}; got {text!r}")
        return value


def _integer(text: str) -> int | None:
    try:
        return int(text)
    except ValueError:
        return None


def read_real(text: str) -> float | None:
    """A NASTRAN real: ``1.5``, ``1.5E3``, ``1.5D3``, ``1.5+3``, ``-2.-4``, ``7.`` (None if not a number)."""
    text = text.replace("D", "E")
    bare = _BARE_EXPONENT.match(text)
    if bare:
        text = f"{bare.group(1)}E{bare.group(2)}"
    try:
        return float(text)
    except ValueError:
        return None


@dataclass(frozen=True)
class Deck:
    """A deck's bulk data (result object): the cards in order, and the executive and case-control lines."""

    cards: tuple[Card, ...]
    control: tuple[str, ...]
    source: str


def _line_fields(text: str) -> tuple[str, list[str], bool]:
    """(field 1, the data fields, large field?) of one physical line (comment already removed)."""
    if "," in text:
        tokens = [t.strip().upper() for t in text.split(",")]
        first = tokens[0]
        large = first.endswith("*") or first.startswith("*")
        width = 4 if large else 8
        data = tokens[1 : 1 + width]
        return first, data + [""] * (width - len(data)), large
    text = text.expandtabs(8)
    first = text[:8].strip().upper()
    large = first.endswith("*") or first.startswith("*")
    size, count = (16, 4) if large else (8, 8)
    data = [text[8 + size * k : 8 + size * (k + 1)].strip().upper() for k in range(count)]
    return first, data, large


def _is_continuation(first: str, raw: str) -> bool:
    return first == "" or first[0] in "+*" or raw.lstrip().startswith(",")


def _physical_lines(path: Path, shown: str, chain: tuple[Path, ...]) -> Iterator[tuple[str, str, int]]:
    """(text, file, line) of every line of `path` with INCLUDEs expanded in place."""
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise InputError("vehicle.bdf", f"cannot read {shown}: {exc.strerror}") from None
    for number, raw in enumerate(lines, start=1):
        text = raw.split("$", 1)[0].rstrip()
        include = _INCLUDE.match(text)
        if include:
            target = (path.parent / include.group(2).strip()).resolve()
            where = f"{shown}:{number}"
            if not target.is_file():
                raise InputError(f"INCLUDE ({where})", f"no file {include.group(2).strip()!r}")
            if target in chain:
                raise InputError(f"INCLUDE ({where})", f"{target.name} includes itself")
            yield from _physical_lines(target, target.name, (*chain, target))
            continue
        yield text, shown, number


def read_deck(path: str | Path) -> Deck:
    """The bulk data of the deck at `path` (its executive and case control, if any, kept as lines).

    A deck with ``BEGIN BULK`` is read from there to ``ENDDATA``; a file without it (a bulk-data include) is
    all bulk data.
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise InputError("vehicle.bdf", f"no file {str(path)!r}")
    lines = list(_physical_lines(path, path.name, (path,)))
    begin = next(
        (k for k, (text, _, _) in enumerate(lines) if text.strip().upper().startswith("BEGIN BULK")), None
    )
    control = tuple(text for text, _, _ in lines[: begin or 0])
    cards: list[Card] = []
    current: tuple[str, list[str], str, int] | None = None
    for text, file, number in lines[(begin + 1) if begin is not None else 0 :]:
        if not text.strip():
            continue
        if text.strip().upper().startswith("ENDDATA"):
            break
        first, data, _ = _line_fields(text)
        if _is_continuation(first, text):
            if current is None:
                raise InputError(f"bulk data ({file}:{number})", "a continuation line with no card before it")
            current[1].extend(data)
            continue
        if current is not None:
            cards.append(_card(*current))
        current = (first.rstrip("*"), data, file, number)
    if current is not None:
        cards.append(_card(*current))
    return Deck(tuple(cards), control, str(path))


def _card(name: str, data: list[str], file: str, line: int) -> Card:
    while data and not data[-1]:
        data.pop()
    return Card(name, tuple(data), file, line)
