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
