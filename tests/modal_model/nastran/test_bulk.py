"""The bulk data tokenizer: field formats, continuations, comments, INCLUDE, NASTRAN reals."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from modal_model import InputError
from modal_model.nastran.bulk import read_deck, read_real


def test_the_three_field_formats_give_the_same_card(tmp_path):
    deck = tmp_path / "d.bdf"
    deck.write_text(
        "SOL 103\nCEND\nBEGIN BULK\n"
        "$ a comment\n"
        "GRID    7               1.5     0.      0.              12356\n"
        "GRID*   8                               1.5             0.\n"
        "*       0.                              12356\n"
        "GRID,9,,1.5,0.,0.,,12356   $ trailing comment\n"
        "ENDDATA\nGRID    99\n"
    )
    cards = read_deck(deck).cards
    assert [c.field(0) for c in cards] == ["7", "8", "9"]  # nothing after ENDDATA
    assert {c.fields[1:] for c in cards} == {("", "1.5", "0.", "0.", "", "12356")}
    assert cards[1].where == "d.bdf:6"


def test_continuations_plus_star_blank_and_comma(tmp_path):
    deck = tmp_path / "d.bdf"
    deck.write_text(
        "CONM2   1       2               3.                                      +A\n"
        "+A      10.     0.      20.\n"
        "CONM2,2,2,,3.\n,10.,0.,20.\n"
        "CONM2   3       2               3.\n"
        "        10.     0.      20.\n"
    )
    cards = read_deck(deck).cards  # no BEGIN BULK: all bulk data
    assert len(cards) == 3
    for c in cards:
        assert (c.real(3, "M"), c.real(8, "I11"), c.real(10, "I22")) == (3.0, 10.0, 20.0)


def test_include_is_read_in_place_relative_to_its_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "part.bdf").write_text("GRID    2               1.\n")
    (tmp_path / "main.bdf").write_text("BEGIN BULK\nGRID    1\nINCLUDE 'sub/part.bdf'\nGRID    3\nENDDATA\n")
    cards = read_deck(tmp_path / "main.bdf").cards
    assert [c.field(0) for c in cards] == ["1", "2", "3"]
    assert cards[1].file == "part.bdf"


@pytest.mark.parametrize(
    ("text", "error"),
    [
        ("INCLUDE 'nowhere.bdf'\n", r"INCLUDE \(d.bdf:1\): no file 'nowhere.bdf'"),
        ("+       1.\n", r"bulk data \(d.bdf:1\): a continuation line with no card"),
    ],
)
def test_bad_decks_are_refused_with_file_and_line(tmp_path, text, error):
    (tmp_path / "d.bdf").write_text(text)
    with pytest.raises(InputError, match=error):
        read_deck(tmp_path / "d.bdf")


@pytest.mark.parametrize(
    ("text", "value"),
    [("1.5", 1.5), ("1.5E3", 1500.0), ("1.5D3", 1500.0), ("1.5+3", 1500.0), ("-2.-4", -2e-4), ("7.", 7.0)],
)
def test_nastran_reals(text, value):
    assert read_real(text) == pytest.approx(value, rel=1e-15)


@given(st.floats(min_value=-1e30, max_value=1e30, allow_nan=False).filter(lambda v: v != 0.0))
def test_a_real_in_bare_exponent_form_reads_back(value):
    mantissa, exponent = f"{value:.6E}".split("E")
    assert read_real(f"{mantissa}{int(exponent):+d}") == pytest.approx(float(f"{value:.6E}"), rel=1e-12)


def test_a_bad_number_names_the_card_and_field(tmp_path):
    (tmp_path / "d.bdf").write_text("CONM2   1       2               abc\n")
    card = read_deck(tmp_path / "d.bdf").cards[0]
    with pytest.raises(InputError, match=r"CONM2 1 \(d.bdf:1\): field 5 \(M\) must be a number; got 'ABC'"):
        card.real(3, "M")
