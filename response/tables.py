"""Result tables as files: rows of plain values (one dict per row) as CSV or a Markdown table, chosen by
the file's ending (what ``analog -o`` and ``correlate -o`` write)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from modal_model import InputError

TABLE_FORMATS = (".csv", ".md")


def check_table_path(path: str | None, flag: str = "--output") -> None:
    """Refuse a table file that is neither .csv nor .md (before any work)."""
    if path is not None and Path(path).suffix.lower() not in TABLE_FORMATS:
        raise InputError(flag, f"the table is written as {' or '.join(TABLE_FORMATS)}; got {path!r}")


def csv_text(rows: list[dict]) -> str:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    out = io.StringIO()
    writer = csv.DictWriter(out, keys, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def _cell(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def markdown_text(rows: list[dict], title: str | None = None) -> str:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    lines = [title, ""] if title else []
    lines += ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        lines.append("| " + " | ".join(_cell(row.get(k, "")) for k in keys) + " |")
    return "\n".join(lines) + "\n"


def table_text(rows: list[dict], path: str | Path) -> str:
    """The rows as the file `path` names them: CSV for .csv, else Markdown."""
    return csv_text(rows) if str(path).lower().endswith(".csv") else markdown_text(rows)
