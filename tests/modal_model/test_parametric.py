"""One reduced model over a box of parameters (temperature, damping ratios), affine in each: against full
models built at points it never saw, stable everywhere, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.models import ModelOptions, full_torsion_model
from modal_model.tunable import parametric_model

LOW, HIGH = 233.15, 333.15
CASE = load_case("atlas-fire")


@pytest.fixture(scope="module")
def model():
    return parametric_model(CASE, "prony", {"temperature": (LOW, HIGH)}, training=5, held_out=3)


def _dense_response(ss, omega):
    a, b, c, d = (np.asarray(x) for x in (ss.A, ss.B, ss.C, ss.D))
    eye = np.eye(a.shape[0])
    return np.stack([c @ np.linalg.solve(1j * w * eye - a, b) + d for w in omega])


def _error(exact, ours):
    return (np.abs(exact - ours).max(axis=(0, 2)) / np.abs(exact).max(axis=(0, 2))).max()


def test_against_the_full_model_at_a_temperature_it_never_saw(model):
    """−7.3 degC: neither a training nor a held-out temperature; the full model built there, its transfer
    function by a dense solve of the first-order matrices (not the structured solves the model used)."""
    t = 265.85
    assert np.min(np.abs(np.concatenate([model.training.ravel(), model.held_out.ravel()]) - t)) > 1.0
    omega = 2 * np.pi * np.geomspace(5.0, 200.0, 40)
    exact = _dense_response(full_torsion_model(CASE.with_temperature(t), "prony").ss, omega)
    error = _error(exact, _dense_response(model.at(t).ss, omega))
    # 5 training and 3 held-out temperatures (the command uses 7 and 20): between the held-out ones the
    # error is larger than at them (observed 3.5x here), so the measure is of the right order, not a bound
    assert error < 5 * model.errors.max(), (error, model.errors)
    assert error < 2e-2


def test_two_damping_ratios_against_the_full_model_at_a_point_it_never_saw():
    """The elastic law over the vehicle's and the propellant's damping ratios: at (0.013, 0.071), neither
    trained nor held out, the full model built with those ratios (dense solve) within the measured error's
    order; the start values are the case's (0.02, 0.05)."""
    ranges = {"vehicle_damping_ratio": (0.005, 0.05), "propellant_damping_ratio": (0.01, 0.1)}
    model = parametric_model(CASE, "elastic", ranges, training=4, held_out=3)
    assert [p.start for p in model.parameters] == [0.02, 0.05]
    point = {"vehicle_damping_ratio": 0.013, "propellant_damping_ratio": 0.071}
    import dataclasses

    from modal_model.coupled.damping import ModalRatio

    damping = dataclasses.replace(CASE.damping, vehicle_ratio=0.013, propellant=ModalRatio(0.071))
    omega = 2 * np.pi * np.geomspace(5.0, 200.0, 40)
    exact = _dense_response(full_torsion_model(CASE.with_section("damping", damping), "elastic").ss, omega)
    ours = _dense_response(model.at(point).ss, omega)
    assert _error(exact, ours) < max(5 * model.errors.max(), 1e-8), (_error(exact, ours), model.errors)
    low = _dense_response(
        model.at({"vehicle_damping_ratio": 0.005, "propellant_damping_ratio": 0.01}).ss, omega
    )
    assert _error(exact, low) > 0.1  # the ratios matter: the peaks move by far more than the error


def test_stable_across_the_range(model):
    for t in np.linspace(LOW, HIGH, 7):
        assert np.linalg.eigvals(np.asarray(model.at(t).ss.A)).real.max() < 1e-9
    rigid = np.asarray(model.at(LOW).ss.A)[:2, :2]
    assert rigid[0, 1] == 1.0 and not rigid[1].any()  # the rigid roll's exact double integrator kept


@pytest.mark.parametrize(
    ("law", "ranges", "message"),
    [
        ("elastic", {"temperature": (LOW, HIGH)}, "not a parameter of the elastic law"),
        ("prony", {"temperature": (HIGH, LOW)}, "needs min < max"),
        ("prony", {"temperature": (213.15, HIGH)}, "outside the WLF data"),
        ("prony", {"propellant_damping_ratio": (0.01, 0.1)}, "takes no propellant damping"),
        ("elastic", {"vehicle_damping_ratio": (0.01, 1.5)}, r"outside \[0, 1\)"),
        ("elastic", {"stiffness": (1.0, 2.0)}, "unknown parameter 'stiffness'"),
        ("rigid", {"propellant_damping_ratio": (0.01, 0.1)}, "takes no propellant damping"),
    ],
)
def test_refusals(law, ranges, message):
    with pytest.raises(InputError, match=message):
        parametric_model(CASE, law, ranges, training=3, held_out=1)


def test_an_undamped_model_has_no_damping_parameter():
    with pytest.raises(InputError, match="undamped"):
        parametric_model(
            CASE, "elastic", {"vehicle_damping_ratio": (0.01, 0.05)}, options=ModelOptions(undamped=True)
        )


def test_outside_its_range_it_is_refused(model):
    with pytest.raises(InputError, match="outside the model's range"):
        model.at(HIGH + 1.0)
    assert model.at(-40 + 273.15).nstates == model.states  # -40 degC in K is 233.14999999999998: inside


def test_greedy_training_adds_the_worst_candidate(monkeypatch):
    from modal_model.statespace import parametric

    monkeypatch.setattr(parametric, "CANDIDATES", 4)
    grown = parametric_model(
        CASE, "prony", {"temperature": (LOW, HIGH)}, training=6, tolerance=1e-12, held_out=2
    )
    candidates = np.linspace(LOW, HIGH, 6)[1:-1]
    added = sorted(set(grown.training.ravel()) - set(np.linspace(LOW, HIGH, 5)))
    assert len(grown.training) == 6 and len(added) == 1 and np.min(np.abs(candidates - added[0])) < 1e-9
    assert grown.settings["training_points"] == 6


def test_a_law_with_outputs_that_are_zero_still_measures_its_error():
    """The rigid law's propellant twists are zero rows: the measure stays finite (and small)."""
    model = parametric_model(CASE, "rigid", {"vehicle_damping_ratio": (0.01, 0.05)}, training=2, held_out=2)
    assert np.all(np.isfinite(model.errors)) and model.errors.max() < 1e-6
