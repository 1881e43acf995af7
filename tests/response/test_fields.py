"""Case-file fields by path: read, written into a copy (arrays by index, counted from 0), listed; a
dispersion study varies an array entry through the same paths."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from modal_model import InputError, load_case
from modal_model.case import case_from_document
from modal_model.units import number_and_unit
from response.fields import field_value, split_path, summarize, value_fields, write_field
from response.study.variations import parse_variation

DOCUMENT = load_case("atlas-fire").to_document()


def test_paths_split_into_keys_and_indices():
    assert split_path("vehicle.springs[2].stiffness", "w") == ["vehicle", "springs", 2, "stiffness"]
    assert split_path("a", "w") == ["a"]
    for bad in ("", "a..b", "a[x]", "a[2", "2a", "a.b[-1]"):
        with pytest.raises(InputError, match="is not a field path"):
            split_path(bad, "w")


def test_an_array_entry_is_read_and_written_into_a_copy():
    """The third spring (3-4) is 12.1e9 in*lbf/rad in the file; writing it changes a copy only, whose case
    has the new value and every other spring as before."""
    assert float(field_value(DOCUMENT, "vehicle.springs[2].stiffness", "w").split()[0]) == pytest.approx(
        12.1e9 * 0.1129848290276167
    )
    copy = dict(DOCUMENT)
    write_field(copy, "vehicle.springs[2].stiffness", "1e9 N*m/rad")
    assert DOCUMENT["vehicle"]["springs"][2]["stiffness"] != "1e9 N*m/rad"
    case = case_from_document("x", "builtin:atlas-fire", copy)
    original = load_case("atlas-fire").sections["vehicle"].springs
    springs = case.sections["vehicle"].springs
    assert springs[2].stiffness == 1e9
    assert [s.stiffness for k, s in enumerate(springs) if k != 2] == [
        s.stiffness for k, s in enumerate(original) if k != 2
    ]


def test_the_list_of_fields_folds_arrays():
    paths = value_fields(DOCUMENT)
    assert "vehicle.springs[38].stiffness" in paths and "propellant.shear_modulus" in paths
    assert "vehicle.input_station" not in paths  # a name, not a value
    assert "vehicle.springs[0..38].stiffness" in summarize(paths)


@given(st.integers(0, 38), st.floats(1e3, 1e12))
def test_a_dispersion_study_varies_an_array_entry(index, stiffness):
    variation = parse_variation(
        f"vehicle.springs[{index}].stiffness=uniform({stiffness} N*m/rad, {2 * stiffness} N*m/rad)", DOCUMENT
    )
    copy = dict(DOCUMENT)
    variation.write(copy, stiffness)
    written = number_and_unit(copy["vehicle"]["springs"][index]["stiffness"])
    assert written.to("N*m/rad").magnitude == pytest.approx(stiffness, rel=1e-14)
    assert DOCUMENT["vehicle"]["springs"][index] != copy["vehicle"]["springs"][index]


def test_unknown_entries_are_refused_with_the_fields_there_are():
    message = r"unknown field 'vehicle.springs\[39\].stiffness'; .*springs\[0..38\]"
    with pytest.raises(InputError, match=message):
        field_value(DOCUMENT, "vehicle.springs[39].stiffness", "--fit")
    with pytest.raises(InputError, match="--vary: unknown field"):
        parse_variation("vehicle.springs[39].stiffness=normal(1 N*m/rad, 1 N*m/rad)", DOCUMENT)
