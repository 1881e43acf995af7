"""Case documents as TOML text, read back by the standard library's parser (independent of the writer)."""

from __future__ import annotations

import tomllib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from modal_model.case import builtin_cases, case_from_document, load_case
from modal_model.case.toml_text import dumps

keys = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1, max_size=8)
scalars = (
    st.booleans()
    | st.integers(-(2**63), 2**63 - 1)
    | st.floats(allow_nan=False)
    | st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=12)
)
inline = st.dictionaries(keys, scalars | st.lists(scalars, max_size=3), max_size=3)
values = scalars | st.lists(scalars, max_size=4) | st.lists(inline, min_size=1, max_size=3)
tables = st.recursive(
    st.dictionaries(keys, values, max_size=4),
    lambda inner: st.dictionaries(keys, values | inner, max_size=4),
    max_leaves=12,
)


@given(tables)
def test_any_document_reads_back_the_same(document):
    assert tomllib.loads(dumps(document)) == document


@pytest.mark.parametrize("name", builtin_cases())
def test_every_built_in_case_reads_back_to_the_same_case(name):
    case = load_case(name)
    text = dumps(case.to_document(), ["a comment", "", "another # with a hash"])
    document = tomllib.loads(text)
    assert document == case.to_document()
    assert text.startswith("# a comment\n#\n# another # with a hash\n")
    back = case_from_document(name, case.source, document)
    assert back.to_document() == case.to_document()
