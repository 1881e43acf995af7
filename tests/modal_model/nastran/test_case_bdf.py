"""``[vehicle] bdf``: a case whose vehicle is a NASTRAN deck, and what it refuses."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from modal_model import InputError, load_case
from tests.helpers import run

EXAMPLE = Path("examples/stick_vehicle.toml")


def test_the_example_reads_in_si():
    case = load_case(EXAMPLE)
    v = case.vehicle
    assert v.names == ["10", "20", "30", "40", "50"]  # 25 condensed, 41 joined to 40
    lbf_in_s2 = 4.4482216152605 * 0.0254
    assert v.inertias[0] == pytest.approx(354.0 * lbf_in_s2, rel=1e-12)
    assert v.positions[3] == pytest.approx(200 * 0.0254)
    assert case.system.attachments[0].station == "40"
    assert case.to_document()["vehicle"]["bdf"].endswith("stick_vehicle.bdf")


def copy_example(tmp_path: Path, change) -> Path:
    shutil.copy(EXAMPLE.with_suffix(".bdf"), tmp_path / "stick_vehicle.bdf")
    text = change(EXAMPLE.read_text())
    (tmp_path / "case.toml").write_text(text)
    return tmp_path / "case.toml"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda t: t.replace('length_unit   = "in"\n', ""), r"vehicle.length_unit: is required with bdf"),
        (
            lambda t: t.replace('mass_unit     = "lbf*s**2/in"', 'mass_unit = "in"'),
            r"vehicle.mass_unit: must be a unit of mass",
        ),
        (lambda t: t.replace('"stick_vehicle.bdf"', '"nowhere.bdf"'), r"vehicle.bdf: no file 'nowhere.bdf'"),
        (
            lambda t: t.replace('axis          = "x"', 'axis = "roll"'),
            r"vehicle.axis: must be one of x, y, z",
        ),
        (
            lambda t: t.replace('input_station = "10"', 'input_station = "100"'),
            r"unknown station '100'; did you mean '10'",
        ),
        (
            lambda t: t.replace('input_station = "10"', 'input_station = "25"'),
            r"grid 25 has no roll inertia and was condensed",
        ),
        (
            lambda t: t.replace("input_name", "stations = []\ninput_name"),
            r"vehicle.stations: the deck \(bdf\) gives the vehicle",
        ),
    ],
)
def test_bad_deck_keys_name_the_field(tmp_path, change, message):
    with pytest.raises(InputError, match=message):
        load_case(copy_example(tmp_path, change))


def test_a_bad_card_stops_the_command_with_one_line(tmp_path, capsys):
    path = copy_example(tmp_path, lambda t: t)
    deck = tmp_path / "stick_vehicle.bdf"
    deck.write_text(deck.read_text().replace("ENDDATA", "CBUSH   77      78      10      20\nENDDATA"))
    code, out, err = run(capsys, "case", str(path))
    assert code == 2 and out == ""
    assert err.strip().count("\n") == 0 and "CBUSH 77 (stick_vehicle.bdf:44)" in err, err


def test_a_rigid_propellant_on_a_grid_equals_mystran_with_its_inertia_added(tmp_path):
    """A hand-written deck as a case's vehicle, the propellant rigid at grid 3: the system's frequencies
    equal MYSTRAN's on the same deck with the propellant's polar inertia added to grid 3's CONM2."""
    import numpy as np

    from modal_model.coupled.assembly import assemble, undamped_modes
    from tests.modal_model.nastran.test_stick import BASE, ELEMENTS
    from tests.nastran_tools import mystran_frequencies, write_deck

    bulk = BASE + ELEMENTS["CBAR/PBAR"]
    write_deck(tmp_path / "stick.bdf", bulk, 4)
    case_text = EXAMPLE.read_text()
    case_text = case_text.replace('"stick_vehicle.bdf"', '"stick.bdf"').replace('"in"', '"m"')
    case_text = case_text.replace('"lbf*s**2/in"', '"kg"').replace('"40"', '"3"').replace('"10"', '"1"')
    (tmp_path / "case.toml").write_text(case_text)
    case = load_case(tmp_path / "case.toml")
    j_p = case.propellant.polar_inertia
    omega, _ = undamped_modes(assemble(case.system, "rigid", "fixed-interface"))
    loaded = bulk.replace("CONM2,13,3,,1.,,,,,\n,20.", f"CONM2,13,3,,1.,,,,,\n,{20.0 + j_p:.12g}")
    assert loaded != bulk
    theirs = mystran_frequencies(write_deck(tmp_path / "loaded.bdf", loaded, 4))
    np.testing.assert_allclose(theirs[1:], omega[1:] / (2 * np.pi), rtol=1e-6)
