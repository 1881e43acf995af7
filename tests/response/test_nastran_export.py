"""The coupled model written for NASTRAN: MYSTRAN runs the SOL 103 decks; the SOL 111 and DMIG decks are
evaluated from their cards (tests.nastran_tools) against the direct solve of the component model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from modal_model import load_case
from modal_model.coupled.assembly import assemble, undamped_modes
from modal_model.nastran.stick import DeckUnits, read_stick
from response.nastran_export import nastran_deck
from tests.helpers import direct_response, full_model, run
from tests.nastran_tools import DeckMatrices, mystran_frequencies

MINIMAL = "examples/minimal_vehicle.toml"


def system_hz(case, law):
    omega, _ = undamped_modes(assemble(case.system, law, "fixed-interface"))
    return omega / (2 * np.pi)


@pytest.mark.parametrize(
    ("name", "law"),
    [
        ("atlas-fire", "elastic"),
        ("atlas-fire", "viscoelastic"),
        ("atlas-fire", "rigid"),
        (MINIMAL, "elastic"),
        (MINIMAL, "rigid"),
    ],
)
def test_mystran_gives_the_system_frequencies(tmp_path, name, law):
    case = load_case(name)
    deck = tmp_path / "coupled.bdf"
    deck.write_text(nastran_deck(case, law).text)
    theirs, ours = mystran_frequencies(deck), system_hz(case, law)
    assert theirs.size == ours.size
    assert (theirs[0] / ours[1]) ** 2 < 1e-8  # the rigid roll: an eigenvalue at round-off
    np.testing.assert_allclose(theirs[1:], ours[1:], rtol=1e-6)  # the F06 prints 7 digits


def test_round_trip_gives_the_same_vehicle(tmp_path):
    """The rigid law's deck read back is the vehicle with the propellant's inertia, to round-off."""
    case = load_case("atlas-fire")
    path = tmp_path / "rigid.bdf"
    path.write_text(nastran_deck(case, "rigid").text)
    back = read_stick(path, "x", DeckUnits(1.0, 1.0)).vehicle
    loaded = case.system.rigid_vehicle()
    np.testing.assert_allclose(back.inertias, loaded.inertias, rtol=1e-12)  # thirteen digits written
    from scipy import linalg

    def hz(v):
        omega2 = linalg.eigh(v.stiffness_matrix(), v.mass_matrix(), eigvals_only=True)
        return np.sqrt(np.clip(omega2, 0, None))

    np.testing.assert_allclose(hz(back)[1:], hz(loaded)[1:], rtol=1e-12)


@pytest.mark.parametrize(("name", "grain"), [("atlas-fire", "continuum"), ("atlas-fire-star", "solid")])
def test_the_grain_superelement_in_dmig(tmp_path, name, grain):
    case = load_case(name).with_coupling_model(grain)
    if grain == "solid":  # a coarse mesh given outright: the deck, not the mesh, is under test
        coupling = case.sections["coupling"]
        coarse = dataclasses.replace(coupling.solid, radial_elements=2, angular_elements=2, axial_elements=8)
        case = case.with_section("coupling", dataclasses.replace(coupling, solid=coarse))
    path = tmp_path / "grain.bdf"
    path.write_text(nastran_deck(case, "elastic").text)
    assert "K2GG = KPROP" in path.read_text()
    ours = DeckMatrices(path).frequencies_hz()
    np.testing.assert_allclose(ours[1:], system_hz(case, "elastic")[1:], rtol=1e-8)


@pytest.mark.parametrize("law", ["elastic", "prony"])
def test_sol111_deck_gives_the_frequency_response(tmp_path, law):
    """Unit torque at the input station: the deck's roll there equals the direct solve with damping (the
    Prony law's bushings interpolated in their tables)."""
    case = load_case("atlas-fire")
    deck = nastran_deck(case, law, sol=111)
    path = tmp_path / "fr.bdf"
    path.write_text(deck.text)
    matrices = DeckMatrices(path)
    f = np.array([25.0, 39.0, 46.0, 70.0])
    grid = deck.grids[case.signals.input_station]
    got = np.array([matrices.response(x, grid) for x in f])
    ref = direct_response(full_model(case, law).second_order, 2 * np.pi * f, "booster_angle")
    np.testing.assert_allclose(got, ref, rtol=1e-6 if law == "prony" else 1e-8)


def test_sol112_carries_the_chug(tmp_path):
    from modal_model.nastran.bulk import read_deck, read_real
    from response.signals import Chug

    case = load_case(MINIMAL)
    path = tmp_path / "chug.bdf"
    chug = Chug(frequency=30.0, amplitude=500.0)
    path.write_text(nastran_deck(case, "elastic", sol=112, chug=chug, duration=1.0, step=1e-3).text)
    cards = read_deck(path).cards
    table = next(c for c in cards if c.name == "TABLED1")
    t, torque = np.array([read_real(v) for v in table.fields[8:-1]]).reshape(-1, 2).T
    assert t.size == 1001 and t[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(torque, chug.torque(t), rtol=1e-9, atol=1e-9 * 500)
    tstep = next(c for c in cards if c.name == "TSTEP")
    assert (tstep.integer(1, "N"), tstep.real(2, "DT")) == (1000, 1e-3)


def test_command_writes_the_deck_and_refuses_what_it_cannot(tmp_path, capsys):
    out = tmp_path / "deck.bdf"
    code, _, err = run(capsys, "nastran", MINIMAL, "--assumption", "rigid", "-o", str(out))
    assert code == 0 and "SOL 103" in out.read_text() and "wrote" in err
    band = ["--sol", "111", "--frequency-range", "10 Hz", "300 rad/s", "--points", "50"]
    code, _, err = run(capsys, "nastran", MINIMAL, "--assumption", "elastic", *band, "-o", str(out))
    from modal_model.nastran.bulk import read_deck

    freq = next(c for c in read_deck(out).cards if c.name == "FREQ2")
    assert code == 0 and freq.real(2, "F2") == pytest.approx(300 / (2 * np.pi), rel=1e-11)
    assert freq.integer(3, "NF") == 49
    for argv, message in [
        (["--assumption", "prony", "--sol", "103"], "no real modes"),
        (["--assumption", "elastic", "--chug-frequency", "40 Hz"], "--chug-frequency: sets the chug"),
        (["--assumption", "elastic", "--frequency-range", "1", "10"], "SOL 111 only"),
        (["--assumption", "elastic", "--points", "50"], "--points: sets the band of SOL 111 only"),
    ]:
        bad = tmp_path / "bad.bdf"
        code, _, err = run(capsys, "nastran", "atlas-fire", *argv, "-o", str(bad))
        assert code == 2 and message in err and not bad.exists(), err
