"""Ports: more inputs and outputs at any station, from the case file and the command line's forms."""

from __future__ import annotations

import copy

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import InputError, load_case
from modal_model.case import case_from_document, read_document
from modal_model.coupled.damping import UNDAMPED
from modal_model.statespace.dynamic_stiffness import exact_response
from tests.helpers import full_model

#: atlas-fire: the booster input at 24, the attachment 29; 19 is the roll-control station of the examples.
PORTS = {
    "input": [{"name": "roll_control_torque", "station": "19"}],
    "output": [
        {"name": "gyro_angle", "quantity": "angle", "station": "19"},
        {"name": "gyro_rate", "quantity": "rate", "station": "19"},
        {"name": "booster_accel", "quantity": "accel", "station": "24"},
        {"name": "adapter_twist", "quantity": "twist", "stations": ["29", "19"]},
    ],
}


def atlas_with(ports: dict):
    name, source, document = read_document("atlas-fire")
    document = copy.deepcopy(document) | {"ports": ports}
    return case_from_document(name, source, document)


@pytest.fixture(scope="module")
def case():
    return atlas_with(PORTS)


def _h(model, f):
    """(outputs, inputs, frequencies) with python-control's dense solve: independent of the modal stepper."""
    return np.asarray(control.frequency_response(model.ss, 2 * np.pi * f).complex)


@pytest.mark.parametrize("assumption", ["elastic", "prony"])
def test_reciprocity_between_two_stations(case, assumption):
    """Torque at 24 -> angle at 19 equals torque at 19 -> angle at 24, damped, to 1e-10 (Maxwell–Betti:
    symmetric mass, stiffness, damping and Maxwell branches). The two stations' own responses differ, so a
    mixed-up row or column would fail."""
    model = full_model(case, assumption)
    f = np.array([3.0, 20.0, 40.0, 47.0, 90.0])
    h = _h(model, f)
    out, inp = list(model.output_units), list(model.input_units)
    forward = h[out.index("gyro_angle"), inp.index("booster_torque")]
    backward = h[out.index("booster_angle"), inp.index("roll_control_torque")]
    np.testing.assert_allclose(forward, backward, rtol=1e-10)
    own = h[out.index("gyro_angle"), inp.index("roll_control_torque")]
    assert np.abs(own / forward - 1).min() > 0.01


def test_ports_against_the_exact_dynamic_stiffness(case):
    """Every port output for a unit torque at either input, undamped elastic, against the closed-form
    (Bessel) slices on the lumped vehicle, no modes anywhere: within 1e-3 away from resonances."""
    model = full_model(case, "elastic", undamped=True)
    f = np.array([2.0, 12.0, 25.0, 60.0])
    g0 = case.propellant.shear_modulus
    h = _h(model, f)
    out = list(model.output_units)
    for j, name in enumerate(model.input_units):
        exact = exact_response(case.system, case.signals, f, lambda w: np.full(w.shape, g0), UNDAMPED, name)
        for port in ("gyro_angle", "gyro_rate", "booster_accel", "adapter_twist", "attach_angle"):
            np.testing.assert_allclose(h[out.index(port), j], exact[port], rtol=1e-3, err_msg=(name, port))


def test_port_outputs_at_the_default_stations_equal_the_default_outputs():
    """angle/rate/accel at the attachment 29 and the twist 29-24 are the default outputs' rows; the port
    input at the booster station is the default input's column (B and D)."""
    c = atlas_with(
        {
            "input": [{"name": "second_booster_torque", "station": "24"}],
            "output": [{"name": f"p_{q}", "quantity": q, "station": "29"} for q in ("angle", "rate", "accel")]
            + [{"name": "p_twist", "quantity": "twist", "stations": ["29", "24"]}],
        }
    )
    model = full_model(c, "elastic")
    out = list(model.output_units)
    c_matrix, d_matrix, b_matrix = (np.asarray(x) for x in (model.ss.C, model.ss.D, model.ss.B))
    for port, default in (("angle", "attach_angle"), ("rate", "attach_rate"), ("accel", "attach_accel")):
        np.testing.assert_array_equal(c_matrix[out.index(f"p_{port}")], c_matrix[out.index(default)])
        np.testing.assert_array_equal(d_matrix[out.index(f"p_{port}")], d_matrix[out.index(default)])
    np.testing.assert_allclose(c_matrix[out.index("p_twist")], c_matrix[out.index("twist")], atol=1e-15)
    np.testing.assert_array_equal(b_matrix[:, 1], b_matrix[:, 0])
    np.testing.assert_array_equal(d_matrix[:, 1], d_matrix[:, 0])


def test_the_default_signals_stay_first_and_unchanged(case):
    plain = full_model(load_case("atlas-fire"), "elastic")
    model = full_model(case, "elastic")
    n = len(plain.output_units)
    assert list(model.output_units)[:n] == list(plain.output_units)
    assert list(model.input_units) == ["booster_torque", "roll_control_torque"]
    np.testing.assert_array_equal(np.asarray(model.ss.C)[:n], np.asarray(plain.ss.C))
    np.testing.assert_array_equal(np.asarray(model.ss.B)[:, :1], np.asarray(plain.ss.B))


def test_command_line_ports_equal_case_file_ports(case):
    c = load_case("atlas-fire").with_ports(
        ["roll_control_torque=19"],
        ["gyro_angle=angle:19", "gyro_rate=rate:19", "booster_accel=accel:24", "adapter_twist=twist:29,19"],
    )
    assert c.signals == case.signals
    document = c.to_document()
    written = document["ports"]
    assert written["input"] == PORTS["input"]
    assert [(p["name"], p["quantity"], p["stations"]) for p in written["output"]] == [
        (p["name"], p["quantity"], p.get("stations", [p.get("station")])) for p in PORTS["output"]
    ]
    # and the document rebuilds the same signals (what a dispersion sample does)
    assert case_from_document(c.name, c.source, document).signals == case.signals


BAD = [
    ({"input": [{"name": "roll", "station": "99"}]}, "ports.input[0].station", "unknown station"),
    ({"input": [{"name": "2roll", "station": "19"}]}, "ports.input[0].name", "identifier"),
    ({"input": [{"name": "roll"}]}, "ports.input[0].station", "missing"),
    ({"output": [{"name": "g", "quantity": "jerk", "station": "19"}]}, "ports.output[0].quantity", "angle"),
    ({"output": [{"name": "g", "quantity": "twist", "station": "19"}]}, "ports.output[0].stations", "two"),
    (
        {"output": [{"name": "g", "quantity": "twist", "stations": ["19", "19"]}]},
        "ports.output[0].stations",
        "different",
    ),
    (
        {"output": [{"name": "g", "quantity": "rate", "stations": ["19", "29"]}]},
        "ports.output[0].stations",
        "one",
    ),
    ({"output": [{"name": "twist", "quantity": "rate", "station": "19"}]}, "ports", "used twice"),
    ({"input": [{"name": "attach_rate", "station": "19"}]}, "ports", "used twice"),
    ({"output": [{"name": "propellant_twist_36", "quantity": "angle", "station": "19"}]}, "ports", "twice"),
    ({"inputs": []}, "ports.inputs", "did you mean 'input'"),
    ({"output": {"name": "g"}}, "ports.output", "array of tables"),
]


@pytest.mark.parametrize(("ports", "field", "fragment"), BAD)
def test_bad_ports_name_the_field(ports, field, fragment):
    with pytest.raises(InputError) as info:
        atlas_with(ports)
    assert info.value.field == field and fragment in info.value.message, str(info.value)


@pytest.mark.parametrize(
    ("inputs", "outputs", "fragment"),
    [
        (["roll"], [], "NAME=STATION"),
        (["roll=99"], [], "unknown station"),
        ([], ["g=rate"], "NAME=QUANTITY:STATION"),
        ([], ["g=spin:19"], "must be one of"),
        (["roll=19", "roll=29"], [], "used twice"),
    ],
)
def test_bad_command_line_ports(inputs, outputs, fragment):
    with pytest.raises(InputError) as info:
        load_case("atlas-fire").with_ports(inputs, outputs)
    assert fragment in info.value.message and info.value.field in ("--input-port", "--output-port", "ports")


@settings(max_examples=20, deadline=None)
@given(st.sampled_from(["1", "7", "19", "24", "29", "33", "40"]), st.sampled_from(["1", "12", "19", "36"]))
def test_a_port_input_acts_where_it_is_placed(at, watch):
    """For any two stations: the static flexibility (rigid roll excluded) from a port torque at `at` to a
    port angle at `watch` equals the one from `watch` to `at` (reciprocity of the elastic part)."""
    c = load_case("atlas-fire").with_ports(
        [f"t_in={at}", f"t_back={watch}"], [f"a_at=angle:{at}", f"a_watch=angle:{watch}"]
    )
    model = full_model(c, "rigid", rigid_roll="exclude")
    h = _h(model, np.array([0.5]))[:, :, 0]
    out, inp = list(model.output_units), list(model.input_units)
    forward = h[out.index("a_watch"), inp.index("t_in")]
    backward = h[out.index("a_at"), inp.index("t_back")]
    assert abs(forward - backward) <= 1e-9 * max(abs(forward), 1e-30)
