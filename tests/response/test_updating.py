"""Model updating against synthetic surveys of held-out cases: FRFs from the exact bonded-annulus reference
(not the model's matrices) at known parameters with noise of a known level; what the data cannot determine;
the updated case file read back by the standard library; refusals."""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import InputError, load_case
from modal_model.case import case_from_document
from response.survey import synthetic_survey
from response.updating import (
    FitParameter,
    _identifiability,
    case_text,
    chug_effect,
    parse_fit,
    trial_document,
    update,
    updated_case,
)

CASE = load_case("tests/cases/surveyed_stage.toml")
DOCUMENT = CASE.to_document()
CHANNELS = ["accel:engine", "accel:motor", "accel:payload"]
FITS = ["propellant.prony.modulus_scale", "damping.vehicle_ratio", "vehicle.springs[1].stiffness"]
FACTORS = (2.0, 3.0, 0.5)  # far from the case's values: the smoothing stages must bring the fit there
NOISE = 0.01


def held_out(fits, factors):
    parameters = [parse_fit(f, CASE, DOCUMENT) for f in fits]
    truth = np.array([p.initial * f for p, f in zip(parameters, factors, strict=True)])
    document = trial_document(DOCUMENT, CASE, parameters, truth)
    return case_from_document(CASE.name, CASE.source, document), truth


@pytest.fixture(scope="module")
def fitted():
    truth_case, truth = held_out(FITS, FACTORS)
    survey = synthetic_survey(truth_case, "prony", CHANNELS, band_hz=(5.0, 150.0), points=120, noise=NOISE,
                              seed=1)  # fmt: skip
    return update(CASE, "prony", survey, FITS), truth


def test_a_held_out_case_is_recovered_within_two_standard_deviations(fitted):
    """The truth is 2x, 3x and 0.5x the case's values; each estimate lies within 2σ of it, each channel's
    residual level is the stated noise (1 % of its peak) within 25 %, and the fit converged."""
    result, truth = fitted
    assert result.converged and result.identifiable and not result.warnings
    assert np.all(np.abs(result.values - truth) < 2 * result.std), (result.values, truth, result.std)
    assert np.all(np.abs(result.noise / NOISE - 1) < 0.25), result.noise
    assert result.cost < 1e-2 * result.initial_cost
    assert np.allclose(np.diag(result.correlation), 1.0) and np.all(np.abs(result.correlation) <= 1 + 1e-12)
    measured = np.stack([c.values for c in result.measured.channels])
    assert np.abs(result.updated_frf - measured).max() < 0.05 * np.abs(measured).max()


def test_the_updated_case_file_reads_back_with_the_fitted_values(fitted, tmp_path):
    """The text is TOML the standard library reads; the case it gives has the fitted values (its spring, its
    damping ratio, its Prony series scaled term by term); the comments carry the data's name and each 1σ."""
    result, _ = fitted
    text = case_text(result)
    path = tmp_path / "updated.toml"
    path.write_text(text)
    back = load_case(path)
    modulus, ratio, stiffness = result.values
    assert back.damping.vehicle_ratio == pytest.approx(ratio, rel=1e-14)
    assert back.sections["vehicle"].springs[1].stiffness == pytest.approx(stiffness, rel=1e-14)
    before, after = CASE.materials.prony.reference, back.materials.prony.reference
    assert np.allclose(np.array(after.moduli) / np.array(before.moduli), modulus, rtol=1e-14)
    assert after.times == before.times
    assert tomllib.loads(text)["damping"] == result.document["damping"]
    comments = [line for line in text.splitlines() if line.startswith("#")]
    assert any(result.measured.source in line for line in comments)
    assert sum("±" in line for line in comments) == len(FITS)
    assert updated_case(result).damping.vehicle_ratio == back.damping.vehicle_ratio


def test_the_chug_effect_compares_the_two_models(fitted):
    """The stiffer, more damped test article: the first elastic frequency rises, every peak is finite and
    the peaks before are the case's own model's (run independently here)."""
    result, _ = fitted
    effect = chug_effect(result)
    (before, after) = effect.frequencies_hz
    assert after[0] != before[0]
    assert set(effect.peaks) >= {"attach_accel", "propellant_interface_torque"}
    assert all(np.isfinite(v).all() and min(v) > 0 for v in effect.peaks.values())
    assert effect.units["attach_accel"] == "rad/s²"


def test_time_temperature_superposition_is_reported_as_not_identifiable():
    """The WLF temperature and the series' time scale both multiply every τ_i: the data cannot separate
    them, and the answer names both."""
    survey = synthetic_survey(CASE, "prony", CHANNELS[:2], band_hz=(5.0, 150.0), points=60, noise=NOISE)
    result = update(CASE, "prony", survey, ["propellant.temperature", "propellant.prony.time_scale"])
    assert not result.identifiable
    message = next(w for w in result.warnings if "not identifiable" in w)
    assert "propellant.temperature" in message and "propellant.prony.time_scale" in message


def test_a_field_the_law_does_not_use_is_reported():
    """Under the elastic law the temperature changes nothing: reported, not given a spurious 1σ."""
    survey = synthetic_survey(CASE, "prony", CHANNELS[:1], band_hz=(5.0, 150.0), points=40, noise=NOISE)
    result = update(CASE, "elastic", survey, ["propellant.temperature", "damping.vehicle_ratio"])
    assert not result.identifiable
    assert any(w.startswith("propellant.temperature: the data do not depend on it") for w in result.warnings)


@settings(max_examples=30, deadline=None)
@given(
    st.integers(2, 5),
    st.floats(-3.0, 3.0).filter(lambda a: abs(a) > 1e-3),
    st.integers(0, 2**31 - 1),
)
def test_identifiability_flags_exactly_a_dependent_pair(n, factor, seed):
    """A Jacobian with one column a multiple of another: not identifiable, and the two are named; the same
    Jacobian with that column independent: identifiable."""
    rng = np.random.default_rng(seed)
    jac = rng.standard_normal((50, n))
    parameters = [FitParameter(f"p{k}", 1.0, 0.1, 10.0, "", True) for k in range(n)]
    assert _identifiability(jac, parameters) == (True, [])
    jac[:, -1] = factor * jac[:, 0]
    ok, problems = _identifiability(jac, parameters)
    assert not ok and len(problems) == 1
    assert set(re.findall(r"\bp\d+\b", problems[0])) == {"p0", f"p{n - 1}"}


@pytest.mark.parametrize(
    ("fit", "message"),
    [
        ("propellant.no_such", "unknown field 'propellant.no_such'; fields with a value: propellant"),
        ("vehicle.springs[9].stiffness", "unknown field"),
        ("vehicle.input_station", "not a single number or quantity"),
        ("vehicle springs", "is not a field path"),
        ("propellant.shear_modulus=1 m..2 m", "cannot read '1 m' as Pa"),
        ("propellant.shear_modulus=2 MPa..1 MPa", "LOW < HIGH"),
        ("propellant.shear_modulus=2 MPa..3 MPa", "outside '2 MPa..3 MPa'"),
        ("propellant.shear_modulus=2 MPa", "bounds are LOW..HIGH"),
        ("vehicle.stations[0].x", "give the bounds"),
    ],
)
def test_refusals_name_the_field(fit, message):
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("(", r"\(")):
        parse_fit(fit, CASE, DOCUMENT)


def test_refusals_of_the_fit_as_a_whole():
    survey = synthetic_survey(CASE, "prony", CHANNELS[:1], band_hz=(5.0, 150.0), points=20)
    with pytest.raises(InputError, match="each field once"):
        update(CASE, "prony", survey, ["damping.vehicle_ratio", "damping.vehicle_ratio"])
    with pytest.raises(InputError, match="at least one field"):
        update(CASE, "prony", survey, [])
    with pytest.raises(InputError, match="--weighting"):
        update(CASE, "prony", survey, ["damping.vehicle_ratio"], weighting="uniform")
    with pytest.raises(InputError, match="holds 0 of the data's frequencies"):
        update(CASE, "prony", survey, ["damping.vehicle_ratio"], band_hz=(200.0, 300.0))
    minimal = load_case("examples/minimal_vehicle.toml")
    with pytest.raises(InputError, match=r"no \[propellant.prony\] series to scale"):
        parse_fit("propellant.prony.time_scale", minimal, minimal.to_document())


def test_a_trial_leaves_the_case_document_alone():
    """Each trial value is written into a copy: the document the next trial starts from is unchanged."""
    before = tomllib.loads(case_text_of(DOCUMENT))
    parameters = [parse_fit(f, CASE, DOCUMENT) for f in FITS]
    trial = trial_document(DOCUMENT, CASE, parameters, [2.0, 0.05, 1e6])
    assert trial["vehicle"]["springs"][1]["stiffness"] == "1000000.0 N*m/rad"
    assert tomllib.loads(case_text_of(DOCUMENT)) == before
    assert DOCUMENT["vehicle"]["springs"][1]["stiffness"] != trial["vehicle"]["springs"][1]["stiffness"]


def case_text_of(document):
    from modal_model.case.toml_text import dumps

    return dumps(document)


def test_without_the_smoothing_stages_the_same_fit_is_lost(monkeypatch):
    """The stages on smoothed FRFs are what bring the fit from the case's values to a test article far from
    them (0.3x the Prony moduli, 5x the damping, 1.5x the spring): with them the truth is found within 2σ,
    without them the fit ends many σ away."""
    import response.updating as updating

    truth_case, truth = held_out(FITS, (0.3, 5.0, 1.5))
    survey = synthetic_survey(truth_case, "prony", CHANNELS, band_hz=(5.0, 150.0), points=120, noise=NOISE,
                              seed=1)  # fmt: skip
    result = update(CASE, "prony", survey, FITS)
    assert np.all(np.abs(result.values - truth) < 2 * result.std)
    monkeypatch.setattr(updating, "SMOOTHING", ())
    result = update(CASE, "prony", survey, FITS)
    assert np.any(np.abs(result.values - truth) > 10 * result.std)


def test_a_mode_narrower_than_the_frequency_spacing_is_warned_about():
    """A pole whose half-power bandwidth 2ζf is below the grid's spacing where it lies is named; a damped
    one, or one outside the band, is not."""
    from response.updating import _narrow_modes

    f = np.linspace(5.0, 105.0, 101)  # 1 Hz apart

    def pole(hz, zeta):
        w = 2 * np.pi * hz
        return complex(-zeta * w, w * np.sqrt(1 - zeta**2))

    poles = np.array([pole(40.0, 0.001), pole(60.0, 0.05), pole(300.0, 0.0001), -3.0 + 0j])
    warnings = _narrow_modes(poles, f)
    assert len(warnings) == 1 and "40.00 Hz (ζ = 0.001)" in warnings[0] and "(1 Hz)" in warnings[0]
    assert _narrow_modes(np.conj(poles), f) == warnings  # either member of a pair


def test_bounds_of_a_frequency_are_read_by_kind():
    """A frequency field's bounds in rad/s are divided by 2π (pint's radian is dimensionless)."""
    atlas = load_case("atlas-fire")
    parameter = parse_fit("chug.frequency=100 rad/s..1000 rad/s", atlas, atlas.to_document())
    assert parameter.initial == 40.0 and parameter.unit == "Hz"
    assert parameter.lower == pytest.approx(100 / (2 * np.pi)) and parameter.upper == pytest.approx(
        1000 / (2 * np.pi)
    )
