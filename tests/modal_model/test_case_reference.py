"""docs/CASE_FILE.md is the parser's own key tables, and every key the built-in cases, the example and a
case's written document use is in them; the minimal custom vehicle of the reference runs."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from modal_model import load_case
from modal_model.case import builtin_cases, tables
from modal_model.case.keys import Table
from modal_model.case.reference import reference_markdown

ROOT = Path(__file__).parents[2]
MINIMAL = ROOT / "examples" / "minimal_vehicle.toml"


def test_the_reference_is_current():
    current = (ROOT / "docs" / "CASE_FILE.md").read_text(encoding="utf-8")
    assert current == reference_markdown(tables(), builtin_cases()), (
        "docs/CASE_FILE.md is out of date: run scripts/case_file_reference.py"
    )


#: Tables whose keys are the user's names (vehicle.shaft.stations = { disc = "1 m" }).
NAMED = {(t.path, k.name) for t in tables() for k in t.keys if k.kind == "table of names"}


def _paths(document: dict, prefix: str = "") -> set[tuple[str, str]]:
    """(table path, key) of every key of a TOML document, arrays of tables as ``path[]``."""
    found = set()
    for key, value in document.items():
        found.add((prefix.rstrip("."), key))
        if (prefix.rstrip("."), key) in NAMED:
            continue
        if isinstance(value, dict):
            found |= _paths(value, f"{prefix}{key}.")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for item in value:
                found |= _paths(item, f"{prefix}{key}[].")
    return {(p.replace("[].", "[]") if p.endswith("[].") else p, k) for p, k in found}


@pytest.mark.parametrize("name", [*builtin_cases(), str(MINIMAL)])
def test_every_key_a_case_uses_is_documented(name):
    documented = {(t.path, k.name) for t in tables() for k in t.keys}
    case = load_case(name)
    text = Path(case.source).read_text() if Path(case.source).exists() else None
    documents = [case.to_document()] + ([tomllib.loads(text)] if text else [])
    for document in documents:
        missing = {p for p in _paths(document) if p not in documented}
        assert not missing, missing


def test_an_unknown_key_is_refused_naming_the_table():
    from modal_model import InputError

    table: Table = next(t for t in tables() if t.path == "vehicle.springs[]")
    with pytest.raises(InputError) as info:
        table.check({"between": ["a", "b"], "stifness": "1 N*m/rad"}, "vehicle.springs[0]")
    assert "stifness" in str(info.value) and "stiffness" in str(info.value)


def test_the_minimal_vehicle_runs(capsys, tmp_path):
    from tests.helpers import run

    code, out, err = run(capsys, "case", str(MINIMAL))
    assert code == 0, err
    assert "roll inertia J: 77 kg·m² without the propellant" in out and "polar inertia 204.5 kg·m²" in out
    code, out, err = run(capsys, "compare", str(MINIMAL), "--out", str(tmp_path / "m"), "--no-sweep",
                         "--duration", "0.5 s")  # fmt: skip
    assert code == 0, err
    assert (tmp_path / "m" / "report.md").exists()
