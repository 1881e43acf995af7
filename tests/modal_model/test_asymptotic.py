"""Appendix C asymptotic approximation: transcription of C-12 and C-15, and accuracy against exact."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import HollowCylinder, InputError, asymptotic_shear_modes, shear_modes
from tests.helpers import gauss_legendre


def test_c12_equals_quadrature_of_c9(builtin_cylinder):
    """C-12 is the integral of C-9 done by hand; check it, with l in the prefactor, by quadrature."""
    c = builtin_cylinder
    modes = asymptotic_shear_modes(c, 8)
    r, w = gauss_legendre(c.inner_radius, c.outer_radius, 800)
    p = modes.shape(r)
    quadrature = 2 * np.pi * c.length * c.density * ((p**2) * (w * r)).sum(axis=1)
    np.testing.assert_allclose(modes.generalized_mass, quadrature, rtol=1e-10)


def test_asymptotic_roots_satisfy_c16():
    c = HollowCylinder(0.37719, 0.1143, 1.4224, 1757.67, 1.37895e6)
    lam = asymptotic_shear_modes(c, 9).eigenvalues[1:]
    lhs = np.tan(lam * (c.inner_radius - c.outer_radius)) + 2 * lam * c.thickness / (
        4 + c.outer_radius * c.inner_radius * lam**2
    )
    assert np.abs(lhs).max() < 1e-10


def test_asymptotic_shape_is_normalized_and_free_at_outer_radius():
    c = HollowCylinder(0.37719, 0.1143, 1.4224, 1757.67, 1.37895e6)
    modes = asymptotic_shear_modes(c, 6)
    np.testing.assert_allclose(modes.shape(np.array([c.outer_radius]))[:, 0], 1.0, rtol=1e-13)
    # Slope by finite difference agrees with the analytic derivative.
    r = np.linspace(c.inner_radius * 1.1, c.outer_radius * 0.9, 5)
    h = 1e-6
    fd = (modes.shape(r + h) - modes.shape(r - h)) / (2 * h)
    np.testing.assert_allclose(modes.slope(r), fd, rtol=1e-6, atol=1e-6)


def test_accuracy_improves_with_mode_number(builtin_cylinder):
    """The approximation is asymptotic in λRi: its root error falls as the mode number grows."""
    exact = shear_modes(builtin_cylinder, 20).eigenvalues[1:]
    approx = asymptotic_shear_modes(builtin_cylinder, 20).eigenvalues[1:]
    error = np.abs(approx - exact) / exact
    assert error[-1] < error[0]
    assert error[-1] < 1e-3


def test_free_free_only():
    c = HollowCylinder(1.0, 0.5, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="free-free only"):
        asymptotic_shear_modes(c, 3, "pinned-free")
