"""The study's per-sample reduction (rational Krylov by structured solves): it interpolates the full model's
transfer function at its points (checked by python-control's dense solve of the full model, not by the
structured solves it is built from), it stays stable for any sample (the energy metric), its rigid roll is
the full model's, and off its points it stays close over the band."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import load_case
from modal_model.case import case_from_document
from modal_model.statespace.projection import (
    certify_passive,
    energy_metric,
    interpolation_points,
    krylov_reduce,
)
from tests.helpers import full_model

ATLAS = load_case("atlas-fire")


def _h(model, omega):
    return np.moveaxis(np.asarray(control.frequency_response(model.ss, omega).complex), -1, 0)


@pytest.fixture(scope="module")
def prony():
    full = full_model(ATLAS, "prony")
    points = interpolation_points(full)
    return full, points, krylov_reduce(full, points)


def test_it_interpolates_every_output_at_its_points(prony):
    full, points, reduced = prony
    chosen = points[:: max(1, points.size // 8)]
    exact, approx = _h(full, chosen), _h(reduced, chosen)
    scale = np.abs(exact).max(axis=0)  # each output's largest gain over the points
    assert (np.abs(approx - exact) <= 1e-7 * scale + 1e-300).all()


def test_off_its_points_it_stays_close_and_is_much_smaller(prony):
    """Between the points, up to 200 Hz (the chug and its harmonics): 1.2e-5 of each output's largest gain
    measured with the 10-point log grid (2e-8 with 24 points, a bigger model for every sample); at the
    300 Hz band edge, between the last resonance point and the log grid's next, 1e-3."""
    full, _points, reduced = prony
    omega = 2 * np.pi * np.geomspace(1.0, 200.0, 97)
    exact, approx = _h(full, omega), _h(reduced, omega)
    scale = np.abs(exact).max(axis=0)
    assert (np.abs(approx - exact) <= 3e-5 * scale).all()
    assert reduced.nstates < full.nstates / 5
    assert reduced.settings["reduction"]["full_states"] == full.nstates


def test_its_rigid_roll_is_the_full_model_s(prony):
    full, _, reduced = prony
    a_full, a_red = np.asarray(full.ss.A), np.asarray(reduced.ss.A)
    n = full.modal.scale.size
    np.testing.assert_array_equal(a_red[:2, :2], a_full[np.ix_([0, n], [0, n])])
    # at low frequency every motion output is the rigid roll's 1/s² (plus what the elastic part adds)
    # (to 1e-5: the reference is a dense solve of the 704-state model, whose round-off at 1 mHz, where the
    # rigid roll's 1/s² dominates, reached 2e-6 of the acceleration's gain on one run)
    low = np.array([2 * np.pi * 1e-3])
    np.testing.assert_allclose(_h(reduced, low), _h(full, low), rtol=1e-5)


@pytest.mark.parametrize(
    ("coupling", "assumption"),
    [("slices", a) for a in ("elastic", "viscoelastic", "prony", "rigid")] + [("continuum", "prony")],
)
def test_the_structured_operators_are_the_state_space_s(coupling, assumption):
    """What the reduction uses instead of the first-order matrix: A_e V from the modal blocks, and the
    resolvent from the condensed solves (the slices) or the n × n modal ones (the continuum grain, rigid),
    against the assembled A_e (a dense product and a dense solve)."""
    case = ATLAS if coupling == "slices" else ATLAS.with_coupling_model(coupling)
    full = full_model(case, assumption)
    assert (full.modal._condensation is not None) == (coupling == "slices" and assumption != "rigid")
    pieces = full.modal
    a, b = np.asarray(full.ss.A), np.asarray(full.ss.B)
    n = pieces.scale.size
    elastic = np.setdiff1d(np.arange(a.shape[0]), [0, n])
    a_e = a[np.ix_(elastic, elastic)]
    v = np.random.default_rng(1).standard_normal((elastic.size, 5))
    product = a_e @ v
    assert np.abs(pieces.elastic_times(v) - product).max() <= 1e-13 * np.abs(product).max()
    s = np.array([0.0, 2j * np.pi * 40.0, -3.0 + 2j * np.pi * 250.0])
    for point, x in zip(s, pieces.elastic_resolvent(s), strict=True):
        dense = np.linalg.solve(point * np.eye(elastic.size) - a_e, b[elastic])
        assert np.abs(x - dense).max() <= 1e-9 * np.abs(dense).max()


def test_the_energy_metric_makes_the_elastic_part_dissipative(prony):
    """Π A_e + A_eᵀ Π ≤ 0 with Π from energy_metric applied to the identity: why the projection is stable."""
    full, _, _ = prony
    pieces = full.modal
    n = pieces.scale.size
    a = np.asarray(full.ss.A)
    elastic = np.setdiff1d(np.arange(a.shape[0]), [0, n])
    pi = energy_metric(pieces, np.eye(elastic.size))
    assert np.allclose(pi, pi.T, atol=1e-9 * np.abs(pi).max())
    assert np.linalg.eigvalsh(0.5 * (pi + pi.T)).min() > 0
    a_e = a[np.ix_(elastic, elastic)]
    flow = pi @ a_e + a_e.T @ pi
    assert np.linalg.eigvalsh(0.5 * (flow + flow.T)).max() <= 1e-9 * np.abs(flow).max()


@given(
    modulus=st.floats(120.0, 300.0),
    temperature=st.floats(-30.0, 60.0),
    stiffness=st.floats(0.85, 1.15),
)
@settings(max_examples=6, deadline=None)
def test_a_sample_far_from_the_nominal_is_stable_with_the_nominal_s_points(
    prony, modulus, temperature, stiffness
):
    _, points, _ = prony
    document = ATLAS.to_document()
    document["propellant"]["shear_modulus"] = f"{modulus!r} psi"
    document["propellant"]["temperature"] = f"{temperature!r} degC"
    case = case_from_document(ATLAS.name, ATLAS.source, document)
    section = case.sections["vehicle"]
    springs = tuple(dataclasses.replace(s, stiffness=s.stiffness * stiffness) for s in section.springs)
    case = case.with_section("vehicle", dataclasses.replace(section, springs=springs))
    full = full_model(case, "prony")
    reduced = krylov_reduce(full, points)
    lam = np.linalg.eigvals(np.asarray(reduced.ss.A)[2:, 2:])
    assert lam.real.max() < 0
    omega = 2 * np.pi * np.array([20.0, 40.0, 80.0])
    exact, approx = _h(full, omega), _h(reduced, omega)
    assert (np.abs(approx - exact) <= 1e-5 * np.abs(exact).max(axis=0)).all()


@given(
    rate=st.floats(-50.0, 50.0),
    margin=st.floats(1e-3, 1.0),
    seed=st.integers(0, 2**16),
)
@settings(max_examples=40, deadline=None)
def test_the_passivity_certificate_is_the_generalized_eigenvalue_s(rate, margin, seed):
    """G positive definite, H with H + Hᵀ congruent to diag(λ) in the G metric (largest λ = `rate`):
    certified for rates above the largest generalized eigenvalue λ_max(H + Hᵀ, G) (scipy's, an independent
    solver), refused below."""
    from scipy import linalg

    rng = np.random.default_rng(seed)
    n = 12
    root = rng.standard_normal((n, n)) + n * np.eye(n)
    gram = root @ root.T
    spectrum = np.append(rate - np.abs(rng.standard_normal(n - 1)) * 100.0, rate)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    sym = root @ q @ np.diag(spectrum) @ q.T @ root.T  # congruent to diag(spectrum) in the G metric
    skew = rng.standard_normal((n, n))
    h_r = 0.5 * sym + (skew - skew.T)  # H + Hᵀ = sym whatever its skew part
    largest = linalg.eigh(h_r + h_r.T, gram, eigvals_only=True)[-1]
    assert largest == pytest.approx(rate, abs=1e-8 * (1.0 + abs(rate)) * 100.0)
    assert certify_passive(gram, h_r, largest + margin)
    assert not certify_passive(gram, h_r, largest - margin)


def test_every_reduced_law_is_certified_passive_damped_or_not():
    """The energy metric's promise, checked on the reduced models themselves (undamped too, where the
    eigenvalues sit on the axis and a pole check would call round-off unstable)."""
    for undamped in (False, True):
        for assumption in ("elastic", "viscoelastic", "prony", "rigid"):
            nominal = full_model(ATLAS, assumption)
            full = full_model(ATLAS, assumption, undamped=undamped)
            reduced = krylov_reduce(full, interpolation_points(nominal))
            assert reduced.settings["reduction"]["passive"] is True, (assumption, undamped)
