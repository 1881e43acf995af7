"""Modes from measured FRFs (response/identification.py) against a free-free torsion chain whose modes are
known from its own eigenproblem (scipy's generalized symmetric solver, not the fit), its FRFs by direct
solves of K - ω²M + iωC at each frequency."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg

from modal_model import InputError
from response.identification import identify_modes, mac
from response.measured import MeasuredChannel, MeasuredFRF

INERTIA = np.diag([2.0, 1.0, 1.5, 0.8])
STIFFNESS = (4e5, 2.5e5, 3e5)
ZETA = np.array([0.0, 0.02, 0.03, 0.015])  # the rigid roll first


def _chain(noise: float = 0.0, seed: int = 0, channels=((0, "accel"), (1, "angle"), (3, "rate"))):
    k = np.zeros((4, 4))
    for i, value in enumerate(STIFFNESS):
        k[i : i + 2, i : i + 2] += value * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w2, phi = linalg.eigh(k, INERTIA)
    w = np.sqrt(np.clip(w2, 0.0, None))
    c = INERTIA @ phi @ np.diag(2 * ZETA * w) @ phi.T @ INERTIA  # modal damping, mass-normalized shapes
    f = np.linspace(5.0, 150.0, 600)
    omega = 2 * np.pi * f
    theta = np.array([np.linalg.solve(k - o**2 * INERTIA + 1j * o * c, np.eye(4)[:, 0]) for o in omega])
    rng = np.random.default_rng(seed)
    power = {"angle": 0, "rate": 1, "accel": 2}
    measured = []
    for dof, quantity in channels:
        values = (1j * omega) ** power[quantity] * theta[:, dof]
        scale = noise * np.abs(values).max() / np.sqrt(2)
        values = values + scale * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
        measured.append(MeasuredChannel(str(dof + 1), quantity, values))
    shapes = phi[[d for d, _ in channels]][:, 1:] * phi[0, 1:]  # shape at the channel x at the input
    return MeasuredFRF(f, tuple(measured)), w[1:] / (2 * np.pi), shapes


def test_a_noise_free_chain_gives_its_modes_exactly():
    """Three elastic modes beside the rigid roll (the lower residual), mixed quantities: frequencies and
    damping ratios to 1e-8, the residues the shapes (MAC 1 on the diagonal, the others below 0.5)."""
    measured, frequency, shapes = _chain()
    modes = identify_modes(measured, 3)
    assert np.abs(modes.frequency_hz / frequency - 1).max() < 1e-8
    assert np.abs(modes.damping_ratio - ZETA[1:]).max() < 1e-8
    matrix = mac(modes.residues, shapes)
    assert np.diag(matrix).min() > 1 - 1e-10 and (matrix - np.diag(np.diag(matrix))).max() < 0.5
    assert modes.fit_error < 1e-10 and modes.channels == ("accel:1", "angle:2", "rate:4")


def test_with_noise_the_estimates_stay_close():
    """1 % complex noise of each channel's peak: frequencies within 1e-3, damping within 10 %, MAC > 0.99."""
    measured, frequency, shapes = _chain(noise=0.01, seed=3)
    modes = identify_modes(measured, 3)
    assert np.abs(modes.frequency_hz / frequency - 1).max() < 1e-3
    assert np.abs(modes.damping_ratio / ZETA[1:] - 1).max() < 0.1
    assert np.diag(mac(modes.residues, shapes)).min() > 0.99


def test_a_mode_the_indicator_hides_is_found_in_the_misfit():
    """With only the input station's angle measured next to a channel near a node, the mode indicator can
    show fewer peaks than modes; the fit adds a pole where its misfit peaks and still finds all three."""
    measured, frequency, _ = _chain(channels=((0, "angle"),))
    modes = identify_modes(measured, 3)
    assert np.abs(modes.frequency_hz / frequency - 1).max() < 1e-6


def test_too_few_frequencies_are_refused():
    measured, _, _ = _chain()
    with pytest.raises(InputError, match="too few"):
        identify_modes(measured, 3, band_hz=(50.0, 52.0))


def test_the_atlas_survey_with_one_mode_above_the_band():
    """The synthetic atlas-fire survey (exact bonded-annulus reference, four channels, 5-100 Hz): fitted
    with one mode more than the band holds, which settles above it and stands for the modes there, the
    three in-band modes are the full modal model's poles (its eigenvalues: another computation) within
    1e-4 in frequency and 2 % in damping; with the band's three only, a constant residual cannot hold the
    111 Hz mode next to the edge and the fit is far worse."""
    from modal_model import load_case
    from modal_model.models import full_torsion_model
    from response.survey import synthetic_survey

    case = load_case("atlas-fire")
    survey = synthetic_survey(
        case, "prony", ["accel:29", "accel:19", "accel:1", "angle:36"], band_hz=(5, 100)
    )
    poles = np.linalg.eigvals(np.asarray(full_torsion_model(case, "prony").ss.A))
    poles = poles[
        (poles.imag > 2 * np.pi * 5) & (poles.imag < 2 * np.pi * 100) & (-poles.real < 0.3 * np.abs(poles))
    ]
    poles = poles[np.argsort(np.abs(poles))]
    modes = identify_modes(survey, poles.size + 1)
    assert modes.frequency_hz[-1] > 100.0 and modes.fit_error < 1e-2
    assert np.abs(modes.frequency_hz[:-1] / (np.abs(poles) / (2 * np.pi)) - 1).max() < 1e-4
    assert np.abs(modes.damping_ratio[:-1] / (-poles.real / np.abs(poles)) - 1).max() < 0.02
    assert identify_modes(survey, poles.size).fit_error > 10 * modes.fit_error
