"""The viscoelastic root of eq 2-39 (the report's SEARCH2 equation) and the loss factor."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import InputError, ViscoelasticModulus, loss_factor, viscoelastic_frequency

G0 = 1.379e6


def residual(omega_v, omega_e, modulus):
    """ω_v² − ω_e² (1 + K1 ω_v^κ / G0), relative to ω_v²."""
    return (omega_v**2 - omega_e**2 * (1 + modulus.storage(omega_v) / G0)) / omega_v**2


@settings(max_examples=80, deadline=None)
@given(
    omega_e=st.floats(1.0, 1e4),
    k1_over_g0=st.floats(0.0, 10.0),
    kappa=st.floats(0.0, 1.95),
)
def test_root_solves_eq_2_39_and_exceeds_elastic(omega_e, k1_over_g0, kappa):
    modulus = ViscoelasticModulus(k1_over_g0 * G0 / omega_e**kappa * 0.3, kappa)
    omega_v = viscoelastic_frequency(omega_e, G0, modulus)
    assert abs(residual(omega_v, omega_e, modulus)) < 1e-12
    assert omega_v >= omega_e


def test_kappa_one_closed_form_and_report_case():
    """κ = 1 is a quadratic: ω_v = (b + sqrt(b² + 4)) ω_e / 2 with b = K1 ω_e / G0."""
    modulus = ViscoelasticModulus(2.47 * 6894.757, 1.0)  # 2.47 psi·s
    omega_e = np.array([0.0, 407.0268, 715.236])
    omega_v = viscoelastic_frequency(omega_e, G0, modulus)
    b = modulus.storage_coefficient * omega_e / G0
    np.testing.assert_allclose(omega_v, 0.5 * (b + np.sqrt(b * b + 4)) * omega_e, rtol=1e-14)
    assert omega_v[0] == 0.0  # rigid rotation stays at zero


def test_no_storage_gives_elastic_frequency():
    omega_e = np.array([10.0, 100.0])
    np.testing.assert_array_equal(viscoelastic_frequency(omega_e, G0, ViscoelasticModulus(0.0, 1.0)), omega_e)


def test_larger_storage_coefficient_raises_frequency():
    omega_e = 400.0
    low, high = (viscoelastic_frequency(omega_e, G0, ViscoelasticModulus(k, 0.7)) for k in (1e3, 1e4))
    assert high > low > omega_e


def test_kappa_two_and_above():
    # κ = 2: s² (1 − b) = 1, a root only for b < 1.
    m = ViscoelasticModulus(0.5 * G0 / 100.0**2, 2.0)
    assert viscoelastic_frequency(100.0, G0, m) == pytest.approx(100.0 / np.sqrt(0.5), rel=1e-14)
    with pytest.raises(InputError, match="no viscoelastic frequency"):
        viscoelastic_frequency(100.0, G0, ViscoelasticModulus(2.0 * G0 / 100.0**2, 2.0))
    # κ = 3, small coefficient: two roots, the lower (elastic-continuous) one is returned.
    m3 = ViscoelasticModulus(1e-3 * G0 / 100.0**3, 3.0)
    omega_v = viscoelastic_frequency(100.0, G0, m3)
    assert abs(residual(omega_v, 100.0, m3)) < 1e-12 and omega_v < 1.01 * 100.0
    with pytest.raises(InputError, match="κ = 3"):
        viscoelastic_frequency(100.0, G0, ViscoelasticModulus(1.0 * G0 / 100.0**3, 3.0))


def test_loss_factor():
    m = ViscoelasticModulus(1000.0, 1.0, 200.0, 1.0)
    omega = np.array([0.0, 100.0])
    np.testing.assert_allclose(loss_factor(omega, G0, m), [0.0, 200.0 * 100 / (G0 + 1000.0 * 100)])


@pytest.mark.parametrize(
    "field", ["storage_coefficient", "storage_exponent", "loss_coefficient", "loss_exponent"]
)
def test_negative_constants_rejected(field):
    args = {"storage_coefficient": 1.0, "storage_exponent": 1.0}
    args[field] = -1.0
    with pytest.raises(InputError, match=field):
        ViscoelasticModulus(**args)
