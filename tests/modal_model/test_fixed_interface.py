"""Fixed-interface basis: closed-form couplings and residual vector against independent integrals and FE,
convergence of both bases to the FE reference, structural feedthrough."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import BOUNDARIES, HollowCylinder, load_case, shear_modes
from modal_model.coupled.assembly import assemble, undamped_modes
from modal_model.coupled.coupling import couple, fe_reference
from modal_model.grain.fixed_interface import fixed_interface_modes
from modal_model.grain.radial_fe import radial_mesh
from tests.helpers import gauss_legendre


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_rigid_coupling_closed_form_equals_quadrature(builtin_cylinder, boundary):
    c = builtin_cylinder
    modes = shear_modes(c, 12, boundary)
    r, w = gauss_legendre(c.inner_radius, c.outer_radius, 600)
    quadrature = 2 * np.pi * c.length * c.density * (modes.shape(r) * r**2 * w).sum(axis=1)
    scale = np.abs(quadrature).max()
    np.testing.assert_allclose(modes.rigid_coupling, quadrature, rtol=0, atol=1e-12 * scale)
    if boundary == "free-free":  # orthogonal to the rigid rotation p = r / R0 (eq B-8), which carries J_p/R0
        assert modes.rigid_coupling[0] == pytest.approx(c.polar_inertia / c.outer_radius, rel=1e-14)
        assert np.abs(modes.rigid_coupling[1:]).max() < 1e-10 * scale


@pytest.mark.parametrize("bond", ["outer", "inner"])
def test_residual_vector_against_a_radial_fe_model(builtin_cylinder, bond):
    """ψ interpolated on a fine cubic FE mesh: its mass, stiffness and rigid coupling (FE matrices, not the
    closed forms) and its orthogonality to the kept modes."""
    c = builtin_cylinder
    basis = fixed_interface_modes(c, bond, 6)
    mesh = radial_mesh(c, 400, 3, 0.5 if bond == "inner" else 0.0)
    shapes = basis.shape(mesh.nodes)
    psi = shapes[-1]
    m = mesh.mass @ psi
    # 1e-5: ψ sums 400 modes, the finest of which the mesh resolves only roughly (their weights are tiny)
    assert psi @ m == pytest.approx(basis.generalized_mass[-1], rel=1e-5)
    assert psi @ mesh.stiffness @ psi == pytest.approx(basis.generalized_stiffness[-1], rel=1e-5)
    assert m @ mesh.nodes == pytest.approx(basis.rigid_coupling[-1], rel=1e-5)  # ⟨ψ, r⟩_M = L_ψ
    gram = shapes[:-1] @ m
    assert np.abs(gram).max() < 1e-6 * np.sqrt(basis.generalized_mass[:-1] * basis.generalized_mass[-1]).max()
    assert basis.omega[-1] > basis.omega[-2]  # the left-out modes lie above the kept ones


@pytest.mark.parametrize("bond", ["outer", "inner"])
def test_kept_modes_plus_residual_are_the_closed_form_static_deflection(bond):
    """Σ_kept p_n L_n/(M_n ω_n²) + ψ = the static deflection of the slice, bond held, under a unit angular
    acceleration: G (ρ'' + ρ'/r − ρ/r²) = δ r, ρ(a) = 0, ρ' = ρ/r at r_f, i.e. (δ / 8G) g(r) with
    g = r³ − (a² + r_f⁴/a²) r + r_f⁴/r (solved by hand; independent of the Bessel modes)."""
    c = load_case("atlas-fire").propellant
    a, r_f = (c.outer_radius, c.inner_radius) if bond == "outer" else (c.inner_radius, c.outer_radius)
    r = np.linspace(c.inner_radius, c.outer_radius, 40)
    g = r**3 - (a**2 + r_f**4 / a**2) * r + r_f**4 / r
    basis = fixed_interface_modes(c, bond, 6)
    coefficients = basis.rigid_coupling[:-1] / basis.generalized_stiffness[:-1]
    psi = basis.shape(r)[-1]
    # ψ is normalized; its static amplitude is L_ψ / K_ψ like any mode's.
    static = (
        coefficients @ basis.shape(r)[:-1] + psi * basis.rigid_coupling[-1] / basis.generalized_stiffness[-1]
    )
    expected = -c.density / (8 * c.shear_modulus) * g  # d'Alembert: the load opposes the acceleration
    np.testing.assert_allclose(static, expected, rtol=0, atol=1e-6 * np.abs(expected).max())


@settings(max_examples=15, deadline=None)
@given(ratio=st.floats(0.05, 0.9), bond=st.sampled_from(["outer", "inner"]), n=st.integers(1, 30))
def test_residual_vector_is_positive_definite_and_above_the_kept_modes(ratio, bond, n):
    c = HollowCylinder(1.0, ratio, 0.7, 1800.0, 2e6)
    basis = fixed_interface_modes(c, bond, n)
    assert basis.n_modes == n + 1
    assert basis.generalized_mass[-1] > 0 and basis.generalized_stiffness[-1] > 0
    assert basis.omega[-1] > basis.omega[-2]


@pytest.mark.parametrize("name", ["atlas-fire", "disc-shaft-neoprene"])
def test_both_bases_converge_to_the_fe_reference(name):
    system = load_case(name).system
    reference = fe_reference(system, n_elements=80, degree=3).omega[1:9]
    fixed = couple(system, "elastic").omega[1:9]  # the default: 12 modes and the residual vector
    assert np.abs(fixed / reference - 1).max() < 1e-5
    errors = {}
    for basis, counts in (("fixed-interface", (8, 12, 16)), ("free-free", (10, 20, 40))):
        errors[basis] = [
            np.abs(
                couple(system, "elastic", basis=basis, propellant_modes=n).omega[1:9] / reference - 1
            ).max()
            for n in counts
        ]
        assert errors[basis][0] > errors[basis][1] > errors[basis][2]
    assert max(errors["fixed-interface"]) < min(errors["free-free"]) / 10


def test_plain_craig_bampton_converges_slower_than_with_the_residual_vector():
    system = load_case("atlas-fire").system
    reference = fe_reference(system, n_elements=60, degree=3).omega[1:9]

    def error(n, residual):
        model = assemble(system, "elastic", propellant_modes=n, residual=residual)
        return np.abs(undamped_modes(model)[0][1:9] / reference - 1).max()

    plain = [error(n, False) for n in (10, 20, 40)]
    rate = np.log(plain[0] / plain[2]) / np.log(4.0)
    assert 2.5 < rate < 3.5  # about N⁻³ (docs/VALIDATION.md section 2)
    assert error(10, True) < plain[2] / 100


def test_stiff_fixed_interface_propellant_tends_to_rigid():
    atlas = load_case("atlas-fire").system
    c = atlas.propellant
    stiff = HollowCylinder(c.outer_radius, c.inner_radius, c.length, c.density, c.shear_modulus * 1e6)
    system = dataclasses.replace(atlas, propellant=stiff)
    np.testing.assert_allclose(
        couple(system, "elastic").omega[1:8], couple(atlas, "rigid").omega[1:8], rtol=1e-5
    )
