"""A case document as TOML text (the standard library reads TOML, it does not write it): tables as
``[section]`` headers, arrays of tables as arrays of inline tables one per line (as the built-in case
files have them), an optional comment block on top."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters (DEL too) escaped."""
    body = json.dumps(text, ensure_ascii=False)[1:-1]  # escapes ", \ and the C0 controls
    return '"' + body.replace("\x7f", "\\u007f") + '"'


def _key(name: str) -> str:
    return name if _BARE.fullmatch(name) else _string(name)


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return repr(value) if math.isfinite(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")


def _table(lines: list[str], table: dict, path: str) -> None:
    scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
    if path and (scalars or not table):
        lines += ["", f"[{path}]"]
    for key, value in scalars.items():
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            lines.append(f"{_key(key)} = [")
            lines += [f"  {_value(v)}," for v in value]
            lines.append("]")
        else:
            lines.append(f"{_key(key)} = {_value(value)}")
    for key, value in table.items():
        if isinstance(value, dict):
            _table(lines, value, f"{path}.{_key(key)}" if path else _key(key))


def dumps(document: dict, comments: Sequence[str] = ()) -> str:
    """`document` as TOML text that :mod:`tomllib` reads back to the same document, each of `comments` a
    ``#`` line on top."""
    lines = [f"# {c}".rstrip() for c in comments]
    _table(lines, document, "")
    return "\n".join(lines).lstrip("\n") + "\n"
