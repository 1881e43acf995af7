"""One reduced model over a temperature range, linear in 1/a_T: against full models built at temperatures
it never saw, stable everywhere, and its refusals."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.models import full_statespace
from modal_model.statespace.parametric import temperature_model

LOW, HIGH = 233.15, 333.15


@pytest.fixture(scope="module")
def model():
    return temperature_model(load_case("atlas-fire"), "prony", LOW, HIGH, training=5, held_out=3)


def test_against_the_full_model_at_a_temperature_it_never_saw(model):
    """−7.3 degC: neither a training nor a held-out temperature; the full model built there, its transfer
    function by a dense solve of the first-order matrices (not the structured solves the model used)."""
    case = load_case("atlas-fire")
    t = 265.85
    assert np.min(np.abs(np.concatenate([model.training, model.held_out]) - t)) > 1.0
    full = full_statespace(case.with_temperature(t), "prony").ss
    reduced = model.at(t).ss
    omega = 2 * np.pi * np.geomspace(5.0, 200.0, 40)

    def response(ss):
        a, b, c, d = (np.asarray(x) for x in (ss.A, ss.B, ss.C, ss.D))
        eye = np.eye(a.shape[0])
        return np.stack([c @ np.linalg.solve(1j * w * eye - a, b) + d for w in omega])

    exact, ours = response(full), response(reduced)
    error = (np.abs(exact - ours).max(axis=(0, 2)) / np.abs(exact).max(axis=(0, 2))).max()
    # 5 training and 3 held-out temperatures (the command uses 9 and 20): between the held-out ones the
    # error is larger than at them (observed 3.5x here), so the measure is of the right order, not a bound
    assert error < 5 * model.errors.max(), (error, model.errors)
    assert error < 2e-2


def test_stable_across_the_range_and_linear_in_the_inverse_shift(model):
    for t in np.linspace(LOW, HIGH, 7):
        a = model.a0 + model.inverse_shift(t) * model.a_p
        assert np.linalg.eigvals(a).real.max() < 0
    assert model.states == model.a0.shape[0] + 2  # the rigid roll's exact double integrator kept


@pytest.mark.parametrize(
    ("law", "low", "high", "message"),
    [
        ("elastic", LOW, HIGH, "not a parameter of the elastic law"),
        ("prony", HIGH, LOW, "needs min < max"),
        ("prony", 213.15, HIGH, "outside the WLF data"),
    ],
)
def test_refusals(law, low, high, message):
    with pytest.raises(InputError, match=message):
        temperature_model(load_case("atlas-fire"), law, low, high, training=3, held_out=1)


def test_outside_its_range_it_is_refused(model):
    with pytest.raises(InputError, match="outside the model's range"):
        model.at(HIGH + 1.0)


def test_greedy_training_adds_the_worst_candidate(monkeypatch):
    from modal_model.statespace import parametric

    monkeypatch.setattr(parametric, "CANDIDATES", 4)
    case = load_case("atlas-fire")
    grown = temperature_model(case, "prony", LOW, HIGH, training=6, tolerance=1e-12, held_out=2)
    candidates = np.linspace(LOW, HIGH, 6)[1:-1]
    added = sorted(set(grown.training) - set(np.linspace(LOW, HIGH, 5)))
    assert len(grown.training) == 6 and len(added) == 1 and np.min(np.abs(candidates - added[0])) < 1e-9
    assert grown.settings["training"] == 6
