"""Balanced reduction: checked against an independent square-root implementation on scipy's Lyapunov
solvers, the a-priori bound, the exact DC gain and rigid roll, the mode-free exact reference, transients."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import linalg

from modal_model import InputError, load_case
from modal_model.coupled.damping import Damping, ModalRatio
from modal_model.coupled.poles import poles
from modal_model.models import ModelOptions, torsion_model
from modal_model.statespace.dynamic_stiffness import exact_response
from modal_model.statespace.reduction import (
    Reduction,
    auto_bandwidth,
    band_limited,
    frequency_grid,
    modal_realization,
    reduce_elastic,
)
from tests.helpers import CHAIN, full_model

ATLAS = load_case("atlas-fire")
#: The chain with damping of its own (the case has none: an undamped model has no finite Gramians).
DAMPED_CHAIN = load_case(CHAIN).with_section(
    "damping", Damping(vehicle_ratio=0.02, propellant=ModalRatio(0.05))
)


def _h(system, omega: np.ndarray) -> np.ndarray:
    """(frequencies, outputs, inputs) by python-control's dense solve (independent of the modal forms)."""
    return np.moveaxis(np.asarray(control.frequency_response(system, omega).complex), -1, 0)


def square_root_truncation(a, b, c, d, order):
    """Independent balanced truncation: Gramians from scipy's Bartels-Stewart solver, Cholesky factors by
    eigendecomposition, the square-root formulas (Laub, Heath, Paige, Ward 1987)."""
    p = linalg.solve_continuous_lyapunov(a, -b @ b.T)
    q = linalg.solve_continuous_lyapunov(a.T, -c.T @ c)

    def factor(x):
        s, u = linalg.eigh(0.5 * (x + x.T))
        return u * np.sqrt(np.clip(s, 0.0, None))

    lp, lq = factor(p), factor(q)
    z, sigma, yt = linalg.svd(lq.T @ lp)
    scale = 1.0 / np.sqrt(sigma[:order])
    t = lp @ yt.T[:, :order] * scale
    w = lq @ z[:, :order] * scale
    return control.ss(w.T @ a @ t, w.T @ b, c @ t, d), sigma


@pytest.fixture(scope="module")
def chain_elastic():
    full = full_model(DAMPED_CHAIN, "elastic", rigid_roll="exclude")
    return full, modal_realization(full)


def test_slicot_equals_an_independent_square_root_implementation(chain_elastic):
    """The chain's elastic part (58 states) reduced to 12 by SLICOT (through the library) and by the square
    root method on scipy's Lyapunov solver: the same Hankel singular values and transfer function."""
    _full, realization = chain_elastic
    reduced = reduce_elastic(realization, Reduction(tolerance=None, states=12, bandwidth=None))
    omega = frequency_grid(realization.poles)
    peak = np.abs(realization.response(omega)).max(axis=(0, 2))
    c = realization.c / peak[:, None]
    mine, sigma = square_root_truncation(realization.a, realization.b, c, realization.d / peak[:, None], 12)
    np.testing.assert_allclose(reduced.hankel[:20], sigma[:20], rtol=1e-7)
    h_slicot = _h(reduced.system, omega) / peak[None, :, None]
    np.testing.assert_allclose(h_slicot, _h(mine, omega), atol=1e-9 * np.abs(h_slicot).max())


@settings(max_examples=12, deadline=None)
@given(
    st.sampled_from([("chain", "elastic"), ("chain", "rigid"), ("atlas", "rigid")]),
    st.integers(min_value=1, max_value=40),
    st.sampled_from(["truncate", "matchdc"]),
)
def test_the_measured_error_never_exceeds_the_a_priori_bound(model, order, method):
    case = DAMPED_CHAIN if model[0] == "chain" else ATLAS
    realization = modal_realization(full_model(case, model[1], rigid_roll="exclude"))
    order = min(order, realization.a.shape[0] - 1)
    result = reduce_elastic(
        realization, Reduction(tolerance=None, states=order, method=method, bandwidth=None)
    )
    assert result.errors.max() <= result.bound * (1 + 1e-6) + 1e-12
    assert np.linalg.eigvals(np.asarray(result.system.A)).real.max() < 0.0  # every reduced pole stable


def test_singular_perturbation_keeps_the_dc_gain_exact(chain_elastic):
    _, realization = chain_elastic
    zero = np.array([0.0])
    full = realization.response(zero)
    for method in ("matchdc", "truncate"):
        result = reduce_elastic(
            realization, Reduction(tolerance=None, states=6, method=method, bandwidth=None)
        )
        dc = _h(result.system, zero)
        error = np.abs(dc - full).max() / np.abs(full).max()
        assert error < 1e-10 if method == "matchdc" else error > 1e-8  # truncation does not match DC


@pytest.mark.parametrize("assumption", ["elastic", "prony", "rigid"])
def test_the_rigid_roll_is_kept_exactly(assumption):
    """The reduced model's rigid pair is the full model's, bit for bit: angle per torque → −1/(J ω²) with J
    the vehicle's inertia plus the propellant's π δ l (R0⁴ − Ri⁴)/2 (closed form)."""
    full = full_model(ATLAS, assumption)
    reduced = torsion_model(ATLAS, assumption)
    assert reduced.nstates < full.nstates and list(reduced.state_units)[:2] == ["mode0_x", "mode0_v"]
    (i, j), (k, m) = full.stepper().rigid[0], reduced.stepper().rigid[0]
    a_full, a_reduced = np.asarray(full.ss.A), np.asarray(reduced.ss.A)
    assert a_reduced[k, m] == a_full[i, j] and np.count_nonzero(a_reduced[k]) == 1 and not a_reduced[m].any()
    np.testing.assert_array_equal(np.asarray(reduced.ss.B)[[k, m]], np.asarray(full.ss.B)[[i, j]])
    np.testing.assert_array_equal(np.asarray(reduced.ss.C)[:, [k, m]], np.asarray(full.ss.C)[:, [i, j]])
    p = ATLAS.propellant
    j = (
        ATLAS.vehicle.total_inertia
        + p.density * np.pi * p.length * (p.outer_radius**4 - p.inner_radius**4) / 2
    )
    w = np.array([2 * np.pi * 0.01])
    angle = _h(reduced.ss, w)[0, 0, 0]
    assert -angle.real * w[0] ** 2 * j == pytest.approx(1.0, rel=1e-4)


@pytest.mark.parametrize(
    ("case", "assumption"), [(ATLAS, "elastic"), (DAMPED_CHAIN, "elastic"), (ATLAS, "prony")]
)
def test_reduced_response_is_within_the_tolerance_of_the_exact_reference(case, assumption):
    """Against the mode-free Bessel dynamic stiffness (no modes, no reduction): the reduced model is off by
    no more than the full model's own error plus the tolerance, on every output (the chain: two slices of
    different length)."""
    tolerance = 1e-5
    full = full_model(case, assumption)
    reduced = torsion_model(case, assumption, ModelOptions(reduction=Reduction(tolerance=tolerance)))
    f = np.geomspace(2.0, 250.0, 120)
    law = case.system.law(assumption)
    g0 = case.propellant.shear_modulus
    exact = exact_response(case.system, case.signals, f, lambda w: law.complex_modulus(w, g0), case.damping)
    w = 2 * np.pi * f
    h_full, h_reduced = _h(full.ss, w)[:, :, 0], _h(reduced.ss, w)[:, :, 0]
    for i, name in enumerate(full.output_units):
        if name in ("attach_angle", "booster_angle"):
            continue  # dominated by the rigid roll 1/(J s²): both are exact there; checked through twist
        scale = np.abs(h_full[:, i]).max()
        own = np.abs(h_full[:, i] - exact[name]).max()
        assert np.abs(h_reduced[:, i] - exact[name]).max() <= own + 1.01 * tolerance * scale, name


@pytest.mark.parametrize("assumption", ["elastic", "prony"])
def test_chug_and_step_transients_stay_within_the_tolerance(assumption):
    tolerance = 1e-6
    full = full_model(ATLAS, assumption)
    reduced = torsion_model(ATLAS, assumption, ModelOptions(reduction=Reduction(tolerance=tolerance)))
    h = 5e-4
    t = np.arange(0.0, 1.0, h)
    chug = (
        1e4
        * np.sin(2 * np.pi * 40 * t)
        * np.clip((t - 0.05) / 0.075, 0, 1)
        * np.exp(-np.clip(t - 0.5, 0, None) / 0.2)
    )
    step = np.where(t > 0.01, 1e4, 0.0)
    for u in (chug, step):
        y_full, y = full.stepper().simulate(u, h), reduced.stepper().simulate(u, h)
        # relative to each output's peak; the rigid roll's angles grow without bound under a step: its own
        # part is exact, so the comparison holds for every output
        scale = np.abs(y_full).max(axis=0)
        assert (np.abs(y - y_full).max(axis=0) <= 2 * tolerance * scale + 1e-300).all()


def test_the_record_says_what_the_reduction_did():
    model = torsion_model(ATLAS, "prony")
    r = model.settings["reduction"]
    assert r["full_states"] == 704 and r["states"] == model.nstates < 100
    assert r["max_measured_error_relative"] <= r["tolerance"] == 1e-6 <= r["bound_relative"] * 10
    assert set(r["measured_error_relative"]) == set(model.output_units)
    fastest = np.abs(np.linalg.eigvals(np.asarray(model.ss.A))).max()
    assert fastest < 0.2 * np.abs(np.linalg.eigvals(np.asarray(full_model(ATLAS, "prony").ss.A))).max()


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"tolerance": 0.0}, "(0, 1)"),
        ({"tolerance": 1.0}, "(0, 1)"),
        ({"tolerance": None, "states": 0}, ">= 1"),
        ({"tolerance": 1e-3, "states": 10}, "not both"),
        ({"method": "hankel"}, "must be one of"),
    ],
)
def test_bad_reductions(kwargs, fragment):
    with pytest.raises(InputError, match=fragment):
        Reduction(**kwargs)
    with pytest.raises(InputError, match="between 3 and"):
        torsion_model(ATLAS, "rigid", ModelOptions(reduction=Reduction(tolerance=None, states=81)))
    with pytest.raises(InputError, match="damped model"):
        torsion_model(ATLAS, "elastic", ModelOptions(undamped=True, reduction=Reduction()))


def test_modes_far_above_the_band_leave_the_states():
    """The elastic Atlas model's default reduction (truncate): the modes above the automatic band that cost
    it little are dropped before the balanced reduction (the fastest pole falls, the feedthrough stays the
    full model's: no new algebraic loop), and inside the band the reduced model is within the tolerance of
    the full model (python-control's dense solve, independent of the modal forms)."""
    full = full_model(ATLAS, "elastic")
    reduced = torsion_model(ATLAS, "elastic")
    record = reduced.settings["reduction"]
    band = record["bandwidth_rad_s"]
    assert band == pytest.approx(auto_bandwidth(np.linalg.eigvals(np.asarray(full.ss.A)), 40.0))
    light = sorted(p.omega_n for p in poles(full) if p.kind == "oscillatory" and p.damping_ratio < 0.3)
    assert band == pytest.approx(10 * 1.15 * light[5])  # ten times the sweep's top (above the chug's)
    assert record["states_removed_above_band"] > 0 and record["max_measured_error_above_band_relative"] > 0
    fastest = [np.abs(np.linalg.eigvals(np.asarray(m.ss.A))).max() for m in (full, reduced)]
    assert fastest[1] < 0.5 * fastest[0] and fastest[1] < 1.5 * band
    np.testing.assert_array_equal(np.asarray(reduced.ss.D), np.asarray(full.ss.D))
    w = np.geomspace(1.0, band, 400)
    h_full, h_reduced = _h(full.ss, w)[:, :, 0], _h(reduced.ss, w)[:, :, 0]
    for i, name in enumerate(full.output_units):
        if name in ("attach_angle", "booster_angle"):
            continue  # the rigid roll's 1/(J s²), exact in both, dominates them
        scale = np.abs(h_full[:, i]).max()
        assert np.abs(h_reduced[:, i] - h_full[:, i]).max() <= 1.05e-6 * scale, name


def test_a_static_residualization_keeps_every_dc_gain():
    """matchdc's band: the dropped modes' DC contribution joins the feedthrough, so H(0) is the full
    elastic part's to rounding, and inside the band the error stays within the budget."""
    realization = modal_realization(full_model(ATLAS, "elastic", rigid_roll="exclude"))
    band = 5000.0
    omega = frequency_grid(realization.poles)
    inside = omega[omega <= band]
    scale = 1.0 / np.abs(realization.response(inside)).max(axis=(0, 2))
    kept = band_limited(realization, band, scale, 5e-7)
    dropped = band_limited(realization, band, scale, 5e-7, static=False)
    assert kept.a.shape[0] <= dropped.a.shape[0] < realization.a.shape[0]  # static residuals cost less
    dc_full, dc_kept = realization.response(np.zeros(1)), kept.response(np.zeros(1))
    np.testing.assert_allclose(dc_kept, dc_full, rtol=1e-9, atol=1e-12 * np.abs(dc_full).max())
    for smaller in (kept, dropped):
        error = np.abs(smaller.response(inside) - realization.response(inside)).max(axis=(0, 2)) * scale
        assert error.max() <= 5e-7 * (1 + 1e-9)
    model = torsion_model(ATLAS, "elastic", ModelOptions(reduction=Reduction(method="matchdc")))
    assert model.settings["reduction"]["states_removed_above_band"] > 0


def test_a_bandwidth_given_or_none():
    none = torsion_model(ATLAS, "rigid", ModelOptions(reduction=Reduction(bandwidth=None)))
    assert none.settings["reduction"]["bandwidth_rad_s"].startswith("none")
    given = torsion_model(ATLAS, "rigid", ModelOptions(reduction=Reduction(bandwidth=2000.0)))
    assert given.settings["reduction"]["bandwidth_rad_s"] == 2000.0
    assert given.nstates <= none.nstates
    with pytest.raises(InputError, match=r"reduction\.bandwidth"):
        Reduction(bandwidth=-5.0)
    with pytest.raises(InputError, match=r"reduction\.bandwidth"):
        Reduction(bandwidth="fast")
