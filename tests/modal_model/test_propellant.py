"""Exact shear modes: limits, boundary conditions, orthogonality, quadrature, root finding."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize, special

from modal_model import BOUNDARIES, HollowCylinder, InputError, shear_modes
from modal_model.propellant.shear_modes import dimensionless_roots, secular_function
from tests.helpers import gauss_legendre

ATLAS = HollowCylinder(0.37719, 0.1143, 1.4224, 1757.67, 1.37895e6)


def cylinder(ratio: float, outer: float = 1.0) -> HollowCylinder:
    return HollowCylinder(outer, ratio * outer, 0.7, 1500.0, 1.0e6)


def test_free_free_starts_with_rigid_rotation():
    modes = shear_modes(ATLAS, 5)
    assert modes.eigenvalues[0] == 0.0 and modes.rigid.tolist() == [True, False, False, False, False]
    r = np.linspace(ATLAS.inner_radius, ATLAS.outer_radius, 7)
    np.testing.assert_allclose(modes.shape(r)[0], r / ATLAS.outer_radius, rtol=1e-15)
    # Its generalized inertia is the rigid polar inertia π l δ (R0⁴ − Ri⁴)/2.
    assert modes.generalized_inertia[0] == pytest.approx(ATLAS.polar_inertia, rel=1e-14)


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_no_rigid_mode_when_a_face_is_pinned(boundary):
    modes = shear_modes(ATLAS, 4, boundary)
    assert (modes.eigenvalues > 0).all() == (boundary != "free-free")


@pytest.mark.parametrize(("boundary", "order"), [("free-free", 2), ("pinned-free", 2), ("free-pinned", 1)])
def test_tiny_bore_tends_to_solid_cylinder(boundary, order):
    """Ri → 0: the outer condition alone decides, λ R0 → zeros of J2 (free) or J1 (pinned R0).

    The inner face perturbs the limit by O((λRi)²) when pinned and O((λRi)⁴) when free.
    """
    rho = 1e-4
    t = dimensionless_roots(rho, boundary, 9)
    if boundary == "pinned-free":  # the nearly rigid first mode comes first (see next test)
        t = t[1:]
    np.testing.assert_allclose(t[:8] / (1 - rho), special.jn_zeros(order, 8), rtol=1e-6)


@pytest.mark.parametrize("rho", [1e-4, 1e-3, 1e-2])
def test_pinned_small_bore_has_nearly_rigid_first_mode(rho):
    """Small-argument Bessel expansions give λ1 R0 → 2√2 Ri/R0: pinning a tiny bore barely constrains."""
    t1 = dimensionless_roots(rho, "pinned-free", 1)[0]
    assert t1 / (1 - rho) == pytest.approx(2 * np.sqrt(2) * rho, rel=2 * rho)


def test_thin_ring_tends_to_plane_shear_wave():
    """Ri → R0: free-free λ_n (R0 − Ri) → nπ, pinned-free and free-pinned → (n − ½)π."""
    rho = 0.9999
    n = np.arange(1, 11)
    np.testing.assert_allclose(dimensionless_roots(rho, "free-free", 10), n * np.pi, rtol=1e-6)
    for boundary in ("pinned-free", "free-pinned"):
        np.testing.assert_allclose(dimensionless_roots(rho, boundary, 10), (n - 0.5) * np.pi, rtol=1e-4)


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_boundary_conditions_and_normalization(builtin_cylinder, boundary):
    c = builtin_cylinder
    modes = shear_modes(c, 12, boundary)
    faces = np.array([c.inner_radius, c.outer_radius])
    strain = modes.shear_strain(faces)
    p = modes.shape(faces)
    scale = np.abs(modes.shear_strain(np.linspace(c.inner_radius, c.outer_radius, 200))).max(axis=1)
    inner_free, outer_free = {"free-free": (1, 1), "free-pinned": (1, 0), "pinned-free": (0, 1)}[boundary]
    for face, free in enumerate((inner_free, outer_free)):
        if free:  # zero shear stress: p' = p / r (eq 2-17)
            assert np.all(np.abs(strain[:, face]) <= 1e-11 * np.maximum(scale, 1.0 / c.outer_radius))
        else:  # p = 0 (eq A-4)
            assert np.all(np.abs(p[:, face]) <= 1e-11)
    np.testing.assert_allclose(modes.shape(np.array([modes.normalization_radius]))[:, 0], 1.0, rtol=1e-12)


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_shapes_solve_bessel_equation(boundary):
    """p'' + p'/r + (λ² − 1/r²) p = 0 (eq 2-15), p'' by a central difference of the analytic slope."""
    modes = shear_modes(ATLAS, 6, boundary)
    r = np.linspace(ATLAS.inner_radius * 1.05, ATLAS.outer_radius * 0.95, 9)
    h = 1e-5
    p2 = (modes.slope(r + h) - modes.slope(r - h)) / (2 * h)
    residual = p2 + modes.slope(r) / r + (modes.eigenvalues[:, None] ** 2 - 1 / r**2) * modes.shape(r)
    scale = modes.eigenvalues[:, None] ** 2 * np.abs(modes.shape(r)).max(axis=1, keepdims=True) + 1.0
    assert np.abs(residual / scale).max() < 1e-6


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_orthogonality_and_closed_form_mass(builtin_cylinder, boundary):
    """∫ r p_m p_n dr = 0 for m ≠ n (eq B-8); diagonal equals the Lommel closed form (eq B-9)."""
    c = builtin_cylinder
    modes = shear_modes(c, 15, boundary)
    r, w = gauss_legendre(c.inner_radius, c.outer_radius, 600)
    p = modes.shape(r)
    gram = (p * (w * r)) @ p.T
    diag = np.sqrt(np.outer(np.diag(gram), np.diag(gram)))
    off = np.abs(gram / diag - np.eye(modes.n_modes)).max()
    assert off < 1e-10
    quadrature_mass = 2 * np.pi * c.length * c.density * np.diag(gram)
    np.testing.assert_allclose(modes.generalized_mass, quadrature_mass, rtol=1e-11)
    np.testing.assert_allclose(modes.generalized_inertia, modes.generalized_mass * c.outer_radius**2)


@pytest.mark.parametrize("boundary", BOUNDARIES)
@pytest.mark.parametrize("ratio", [0.01, 0.3, 0.99])
def test_roots_equal_brentq(boundary, ratio):
    """The vectorized refinement agrees with scipy's brentq to 1e-13 relative."""
    roots = dimensionless_roots(ratio, boundary, 50)
    assert np.all(np.diff(roots) > 0)
    step = np.pi / 16
    for t in roots:
        ref = optimize.brentq(
            lambda x: secular_function(x, ratio, boundary),
            t - min(step, t / 2),
            t + min(step, t),
            xtol=1e-15 * t,
            rtol=1e-15,
        )
        assert t == pytest.approx(ref, rel=1e-13)


def test_frequencies_scale_with_wave_speed_and_size():
    base = shear_modes(ATLAS, 6)
    stiffer = shear_modes(
        HollowCylinder(
            ATLAS.outer_radius, ATLAS.inner_radius, ATLAS.length, ATLAS.density, 4 * ATLAS.shear_modulus
        ),
        6,
    )
    np.testing.assert_allclose(stiffer.omega, 2 * base.omega, rtol=1e-13)
    bigger = shear_modes(
        HollowCylinder(
            2 * ATLAS.outer_radius, 2 * ATLAS.inner_radius, ATLAS.length, ATLAS.density, ATLAS.shear_modulus
        ),
        6,
    )
    np.testing.assert_allclose(bigger.eigenvalues, base.eigenvalues / 2, rtol=1e-13)


# Measured over 2,000 ratios × 50 roots (docs/VALIDATION.md): one root in each of these windows.
WINDOW_OFFSET = {"free-free": (0.0, 1.0), "free-pinned": (-0.5, 0.5), "pinned-free": (-1.0, -0.25)}


@settings(max_examples=60, deadline=None)
@given(ratio=st.floats(0.01, 0.99), boundary=st.sampled_from(BOUNDARIES))
def test_root_count_windows(ratio, boundary):
    t = dimensionless_roots(ratio, boundary, 50)
    k = np.arange(1, 51)
    lo, hi = WINDOW_OFFSET[boundary]
    assert np.all(t > (k + lo) * np.pi) and np.all(t < (k + hi) * np.pi)
    assert np.all(np.diff(t) > 0)


@settings(max_examples=40, deadline=None)
@given(ratio=st.floats(0.01, 0.99), boundary=st.sampled_from(("pinned-free", "free-pinned")))
def test_pinning_a_face_interlaces_with_free_free(ratio, boundary):
    """One added constraint shifts each eigenvalue up by at most one place (Courant–Fischer)."""
    free = np.concatenate([[0.0], dimensionless_roots(ratio, "free-free", 51)])
    pinned = dimensionless_roots(ratio, boundary, 50)
    assert np.all(free[:50] < pinned) and np.all(pinned < free[1:51])


@settings(max_examples=40, deadline=None)
@given(ratio=st.floats(0.01, 0.98), boundary=st.sampled_from(BOUNDARIES))
def test_thinner_wall_raises_every_eigenvalue(ratio, boundary):
    """At fixed R0, a larger bore raises every λ_k R0 (measured over 2,000 ratios, see VALIDATION)."""
    lo = dimensionless_roots(ratio, boundary, 20) / (1 - ratio)
    hi_ratio = ratio + 0.01
    hi = dimensionless_roots(hi_ratio, boundary, 20) / (1 - hi_ratio)
    assert np.all(hi > lo)


def test_vectorized_roots_equal_scalar_ones():
    ratios = np.array([[0.02, 0.5], [0.77, 0.95]])
    batch = dimensionless_roots(ratios, "free-free", 9)
    assert batch.shape == (2, 2, 9)
    for index in np.ndindex(ratios.shape):
        np.testing.assert_array_equal(batch[index], dimensionless_roots(ratios[index], "free-free", 9))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"inner_radius": 0.5, "outer_radius": 0.5}, "inner_radius"),
        ({"inner_radius": 0.6}, "inner_radius"),
        ({"length": 0.0}, "length"),
        ({"density": float("nan")}, "density"),
        ({"shear_modulus": -1.0}, "shear_modulus"),
        ({"outer_radius": float("inf")}, "outer_radius"),
    ],
)
def test_bad_cylinder_is_rejected(kwargs, field):
    args = {"outer_radius": 0.5, "inner_radius": 0.1, "length": 1.0, "density": 1.0, "shear_modulus": 1.0}
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        HollowCylinder(**args)
    assert info.value.field == field


def test_bad_mode_request_is_rejected():
    with pytest.raises(InputError, match="modes"):
        shear_modes(ATLAS, 0)
    with pytest.raises(InputError, match="boundary"):
        shear_modes(ATLAS, 3, "clamped-free")


@pytest.mark.parametrize("order", [0, 1, 2])
def test_fast_bessel_pair_equals_scipy_jv_yv(order):
    """j0/j1/y0/y1 plus the order-2 recurrence match jv/yv to 1e-12 of the envelope sqrt(2/(πx))."""
    from modal_model.propellant.shear_modes import bessel_jy

    x = np.concatenate([np.geomspace(1e-8, 1.0, 500), np.linspace(1.0, 5000.0, 20000)])
    j, y = bessel_jy(order, x)
    envelope = np.maximum(np.sqrt(2 / (np.pi * x)), np.abs(special.yv(order, x)))
    assert (np.abs(j - special.jv(order, x)) / envelope).max() < 1e-12
    assert (np.abs(y - special.yv(order, x)) / envelope).max() < 1e-12
