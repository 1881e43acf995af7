"""The independent radial FE model, and the Bessel solution's agreement with it under mesh refinement."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import BOUNDARIES, HollowCylinder, InputError, radial_fe_modes, shear_modes
from modal_model.grain.radial_fe import radial_mesh


def relative_error(fe, exact):
    elastic = exact.eigenvalues > 0
    return np.abs(fe.eigenvalues[elastic] - exact.eigenvalues[elastic]) / exact.eigenvalues[elastic]


@pytest.mark.parametrize("boundary", BOUNDARIES)
@pytest.mark.parametrize(("degree", "rate"), [(1, 2), (2, 4), (3, 6)])
def test_fe_converges_to_bessel_roots_at_the_theoretical_rate(builtin_cylinder, boundary, degree, rate):
    """Eigenvalue error of degree-p elements falls like h^(2p): halving h divides it by 2^(2p).

    Allowance 0.75: the nearly rigid pinned-free mode of the small-bore neoprene disc has a 1/r layer at
    Ri and reaches the cubic rate (5.3, 5.6 measured) only past 20 elements.
    """
    exact = shear_modes(builtin_cylinder, 6, boundary)
    errors = [
        relative_error(
            radial_fe_modes(builtin_cylinder, 6, boundary, n_elements=n, degree=degree), exact
        ).max()
        for n in (20, 40, 80)
    ]
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(observed > rate - 0.75), (errors, observed)


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_fine_mesh_matches_roots_shapes_and_masses(builtin_cylinder, boundary):
    c = builtin_cylinder
    exact = shear_modes(c, 9, boundary)
    fe = radial_fe_modes(c, 9, boundary, n_elements=160, degree=3)
    # 1e-8: eigh's round-off floor for the nearly rigid pinned-free mode, ~1e4 below the mesh's top one.
    assert relative_error(fe, exact).max() < 1e-8
    np.testing.assert_allclose(fe.shapes, exact.shape(fe.nodes), atol=1e-5)
    np.testing.assert_allclose(fe.generalized_mass, exact.generalized_mass, rtol=1e-7)


def test_free_free_rigid_rotation_is_exact_in_fe():
    c = HollowCylinder(0.4, 0.1, 1.0, 1700.0, 1.4e6)
    mesh = radial_mesh(c, 10, 2)
    rigid = mesh.nodes / c.outer_radius
    assert np.abs(mesh.stiffness @ rigid).max() < 1e-9 * np.abs(mesh.stiffness).max()
    # and its kinetic energy is that of the rigid polar inertia
    assert rigid @ mesh.mass @ rigid * c.outer_radius**2 == pytest.approx(c.polar_inertia, rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(ratio=st.floats(0.01, 0.99), boundary=st.sampled_from(BOUNDARIES))
def test_fe_agrees_on_random_geometries(ratio, boundary):
    c = HollowCylinder(1.0, ratio, 1.0, 1.0, 1.0)
    exact = shear_modes(c, 6, boundary)
    fe = radial_fe_modes(c, 6, boundary, n_elements=100, degree=3)
    # 1e-5 allows for the small-bore pinned-free layer (worst measured: 7e-6 at Ri/R0 = 0.01); a missed
    # or spurious root would be an O(1) error.
    assert relative_error(fe, exact).max() < 1e-5


def test_bad_mesh_is_rejected():
    c = HollowCylinder(1.0, 0.5, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="degree"):
        radial_mesh(c, 10, 4)
    with pytest.raises(InputError, match="n_elements"):
        radial_mesh(c, 0, 2)
    with pytest.raises(InputError, match="modes"):
        radial_fe_modes(c, 100, n_elements=5, degree=1)
