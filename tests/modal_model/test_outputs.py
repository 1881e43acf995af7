"""The outputs' seam: one test-only row of the output table (the roll rate at the input station) reaches the
state space, the exact mode-free reference and the FMU's modelDescription with no other change."""

from __future__ import annotations

import control
import fmpy
import numpy as np

from modal_model import load_case
from modal_model.coupled.damping import UNDAMPED
from modal_model.statespace import outputs as table
from modal_model.statespace.dynamic_stiffness import exact_response
from modal_model.statespace.outputs import OutputSpec
from tests.helpers import CHAIN, full_model

INPUT_RATE = OutputSpec(
    key="input_rate_test",
    motion=True,
    unit="rad/s",
    description="roll rate at the input station {station} (a test's row)",
    label="roll rate at the input station",
    row=lambda r, s: ("rate", r.at_input),
    exact=lambda v, s: 1j * v.omega * v.station(v.signals.input_station),
)


def test_one_more_row_reaches_the_state_space_the_reference_and_the_fmu(monkeypatch, tmp_path):
    from fmu_build.builder import build_fmu

    monkeypatch.setattr(table, "OUTPUTS", (*table.OUTPUTS, INPUT_RATE))
    case = load_case(CHAIN)
    model = full_model(case, "elastic", undamped=True)
    assert model.output_units["input_rate_test"] == "rad/s"
    f = np.geomspace(5.0, 300.0, 80)
    exact = exact_response(
        case.system, case.signals, f, lambda w: np.full(w.shape, case.propellant.shear_modulus), UNDAMPED
    )
    h = np.asarray(control.frequency_response(model.ss, 2 * np.pi * f).complex)
    k = list(model.output_units).index("input_rate_test")
    rate, angle = h[k, 0], h[list(model.output_units).index(case.signals.input_angle), 0]
    np.testing.assert_allclose(rate, 1j * 2 * np.pi * f * angle, rtol=1e-9)  # the state space's own rate
    error = np.abs(rate - exact["input_rate_test"]) / np.abs(exact["input_rate_test"]).max()
    assert error.max() < 1e-3
    fmu = build_fmu(model, tmp_path / "rate.fmu", backend="native")
    variable = next(
        v for v in fmpy.read_model_description(str(fmu)).modelVariables if v.name == "input_rate_test"
    )
    assert (
        variable.causality == "output" and variable.unit == "rad/s" and "a test's row" in variable.description
    )
