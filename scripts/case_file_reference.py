"""Write docs/CASE_FILE.md from the parser's key tables.

.venv/bin/python scripts/case_file_reference.py
"""

from __future__ import annotations

from pathlib import Path

from modal_model.case import builtin_cases, tables
from modal_model.case.reference import write_reference

if __name__ == "__main__":
    target = Path(__file__).parents[1] / "docs" / "CASE_FILE.md"
    write_reference(tables(), builtin_cases(), target)
    print(f"wrote {target}")
