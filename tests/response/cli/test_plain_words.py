"""The smaller things a new user hit (issue 29, item 6), each held by a test: units and no internal keys in
what the commands print, "did you mean" for a station, an inconsistent inertia column refused, the state
count said truthfully, the temperature with units in a script, every model option recorded as it acted."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from modal_model import InputError, load_case
from modal_model.case import case_from_document
from tests.helpers import CHAIN, run


def _chain() -> dict:
    return tomllib.loads(Path(CHAIN).read_text())


def test_case_prints_the_chug_with_units_and_the_damping_in_words(capsys):
    code, out, _ = run(capsys, "case", "atlas-fire")
    assert code == 0
    chug = next(line for line in out.splitlines() if line.startswith("chug"))
    assert "frequency 40 Hz (251.3 rad/s)" in chug and "amplitude 10000 N·m" in chug and "hold 0.5 s" in chug
    damping = next(line for line in out.splitlines() if line.startswith("damping"))
    assert "vehicle_ratio" not in damping and "ζ 0.02" in damping and "ζ 0.05 on every shear mode" in damping
    code, out, _ = run(capsys, "case", "atlas-fire", "--json")
    assert json.loads(out)["chug"]["frequency_hz"] == 40.0


def test_case_without_an_input_station_says_so(capsys, tmp_path):
    text = Path(CHAIN).read_text().replace('input_station = "a"\n', "")
    (tmp_path / "c.toml").write_text(text)
    code, out, _ = run(capsys, "case", str(tmp_path / "c.toml"))
    assert code == 0 and "None" not in out and "no input station" in out


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("vehicle", "input_station"), "bb", "vehicle.input_station"),
        (("coupling", "stations"), ["b", "cc"], "coupling.stations"),
    ],
)
def test_a_mistyped_station_gets_did_you_mean(path, value, field):
    document = _chain()
    document[path[0]][path[1]] = value
    with pytest.raises(InputError) as caught:
        case_from_document("chain", CHAIN, document)
    assert caught.value.field == field and "did you mean" in caught.value.message


def test_a_mistyped_station_in_a_spring_or_an_option(capsys):
    document = _chain()
    document["vehicle"]["springs"][1]["between"] = ["b", "cc"]
    with pytest.raises(InputError, match="did you mean 'c'"):
        case_from_document("chain", CHAIN, document)
    code, _, err = run(capsys, "statespace", CHAIN, "--assumption", "rigid", "--attachment", "bb")
    assert code == 2 and "--attachment" in err and "did you mean 'b'" in err


def test_an_inertia_column_the_cylinder_contradicts_is_refused():
    """The chain's column adds 11.0 kg·m² of propellant for a cylinder of 10.996: accepted; 3000 at one
    station, as a user wrote, is refused naming the field and both values."""
    document = _chain()
    case_from_document("chain", CHAIN, document).system  # noqa: B018 (builds: accepted)
    document["vehicle"]["stations"][2]["inertia_with_propellant"] = "3000 kg*m^2"
    with pytest.raises(InputError) as caught:
        case_from_document("chain", CHAIN, document).system  # noqa: B018
    assert caught.value.field == "vehicle.stations.inertia_with_propellant"
    assert "10.9956" in caught.value.message and "3002.3" in caught.value.message


def test_statespace_says_when_every_state_was_kept(capsys):
    code, out, _ = run(capsys, "statespace", CHAIN, "--assumption", "rigid")
    assert code == 0 and "reduced from" not in out and "all 6 states kept" in out


def test_temperature_in_a_script_takes_units():
    case = load_case("atlas-fire")
    assert case.with_temperature("-20 degC").temperature == pytest.approx(253.15, abs=1e-12)
    assert case.with_temperature(253.15).temperature == 253.15
    with pytest.raises(InputError, match="temperature"):
        case.with_temperature("-20")


def test_summary_records_the_options_as_they_acted(capsys, tmp_path):
    out = tmp_path / "o"
    code, _, err = run(
        capsys, "compare", CHAIN, "--out", str(out), "--no-sweep", "--duration", "0.2 s", "--attachment", "c"
    )
    assert code == 0, err
    options = json.loads((out / "summary.json").read_text())["options"]
    assert options["basis"] == "fixed-interface" and options["vehicle_modes"] == 3
    assert options["attachment"] == "c" and options["section_torques"] is True
    report = (out / "report.md").read_text()
    assert "attachment station (the attach_* outputs and the vehicle twist) is c" in report
    assert "| propellant twist | b | — |" in report


def test_compare_refuses_section_torques_it_always_has(capsys, tmp_path):
    code, _, err = run(capsys, "compare", CHAIN, "--out", str(tmp_path / "o"), "--section-torques")
    assert code == 2 and "--section-torques" in err and not (tmp_path / "o").exists()


def test_another_attachment_station_moves_the_attach_outputs():
    """With the attachment at c, attach_accel and the twist are an acceleration port at c and the angle at c
    minus the input's, in the default model (the same model otherwise)."""
    import control
    import numpy as np

    from modal_model.models import ModelOptions
    from tests.helpers import full_model

    case = load_case(CHAIN)
    moved = full_model(case, "elastic", attachment="c")
    ports = full_model(case.with_ports(outputs=["acc_c=accel:c", "twist_c=twist:c,a"]), "elastic")
    omega = 2 * np.pi * np.array([3.0, 30.0, 300.0])

    def h(model, name):
        k = list(model.output_units).index(name)
        return np.asarray(control.frequency_response(model.ss, omega).complex)[k, 0]

    np.testing.assert_allclose(h(moved, "attach_accel"), h(ports, "acc_c"), rtol=1e-9)
    np.testing.assert_allclose(h(moved, "twist"), h(ports, "twist_c"), rtol=1e-9)
    assert np.abs(h(ports, "attach_accel") / h(ports, "acc_c") - 1).max() > 0.01  # b and c differ
    assert ModelOptions(attachment="c").describe()["attachment"] == "c"
