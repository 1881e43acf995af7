"""Modes identified from measured FRFs: a global pole-residue least-squares fit (variable projection).

All channels are fitted together, each in its own quantity (a receptance model times (iω)^p, p = 0, 1, 2
for an angle, a rate, an acceleration: dividing the data instead would blow its noise up at low
frequency), with one set of poles s_r = −ζ_r ω_r + iω_r sqrt(1 − ζ_r²) shared by every channel (a modal
model has them):

    H_c(ω) = (iω)^p_c { Σ_r [ R_cr / (iω − s_r) + conj(R_cr) / (iω − conj(s_r)) ] + U_c − L_c / ω² }

with a residue R_cr per channel and mode, and per channel the upper residual U_c (modes above the band) and
the lower one L_c (below it: the rigid roll's −1/(J ω²)). For given poles the residues are linear: they are
solved by least squares inside the objective, so the nonlinear search runs over the 2 N pole parameters
only (variable projection; scipy.optimize.least_squares). Each channel is weighted by its largest
magnitude, so that every sensor counts the same. The starting poles are the N highest peaks of the mode
indicator Σ_c |H_c|² / max|H_c|², with ζ from each peak's half-power width.

Why this and not LSCF: the band and the number of modes are the caller's (a correlation knows how many
modes it pairs), the fit is global over channels (the shapes come out consistent), and the residuals keep
the rigid roll and the modes outside the band from biasing the poles, which a denominator polynomial
fitted at a high order (LSCF with a stabilization diagram) handles only through the choice of stable poles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, signal

from modal_model import InputError

from .measured import MeasuredFRF

#: The smallest and largest damping ratio the fit may take.
DAMPING_BOUNDS = (1e-5, 0.5)


@dataclass(frozen=True, eq=False)
class IdentifiedModes:
    """Modes identified from measured FRFs (result object).

    Attributes
    ----------
    frequency_hz, damping_ratio : numpy.ndarray
        Per mode, increasing in frequency: the undamped natural frequency ω_r / 2π [Hz] and ζ_r.
    residues : numpy.ndarray
        Complex, channels × modes, in receptance [rad/(N·m·s)]: the mode's shape at each channel times its
        participation at the input (what a MAC compares).
    channels : tuple of str
    band_hz : tuple of float
    fit_error : float
        ||fit − data|| / ||data||, each channel weighted by its largest magnitude.
    method : str
    """

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    residues: np.ndarray = field(repr=False)
    channels: tuple[str, ...]
    band_hz: tuple[float, float]
    fit_error: float
    method: str = "global pole-residue least squares (variable projection), upper and lower residuals"


#: The power of iω that turns an angle into each quantity.
POWER = {"angle": 0, "rate": 1, "accel": 2}


def _basis(omega: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Real-linear basis (frequencies × (2 N + 2)): each mode's Re and Im residue, then U and L."""
    s = 1j * omega[:, None]
    first = 1.0 / (s - poles[None]) + 1.0 / (s - poles.conj()[None])
    second = 1j / (s - poles[None]) - 1j / (s - poles.conj()[None])
    return np.hstack([first, second, np.ones((omega.size, 1)), -1.0 / omega[:, None] ** 2 + 0j])


def _poles(theta: np.ndarray) -> np.ndarray:
    n = theta.size // 2
    omega, zeta = np.exp(theta[:n]), theta[n:]
    return -zeta * omega + 1j * omega * np.sqrt(1.0 - zeta**2)


def _solve(
    omega: np.ndarray, data: np.ndarray, powers: np.ndarray, poles: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each channel's residues and residuals for these poles (least squares; channels × unknowns), and the
    misfit (channels × frequencies, complex)."""
    basis = _basis(omega, poles)
    coefficients, misfit = [], []
    for row, power in zip(data, powers, strict=True):
        scaled = basis * (1j * omega[:, None]) ** power
        stacked = np.vstack([scaled.real, scaled.imag])  # real unknowns; the data's real and imaginary parts
        solution, *_ = np.linalg.lstsq(stacked, np.concatenate([row.real, row.imag]), rcond=None)
        coefficients.append(solution)
        misfit.append(scaled @ solution - row)
    return np.array(coefficients), np.array(misfit)


def _starting_poles(omega: np.ndarray, data: np.ndarray, modes: int, margin: int = 0) -> np.ndarray:
    """(log ω, ζ) of the `modes` highest peaks of the mode indicator of `data` (fewer if it has fewer),
    none within `margin` points of the band's ends."""
    indicator = (np.abs(data) ** 2).sum(axis=0)
    peaks, _ = signal.find_peaks(indicator)
    peaks = peaks[(peaks >= margin) & (peaks < omega.size - margin)]
    peaks = np.sort(peaks[np.argsort(indicator[peaks])[-modes:]])
    theta = []
    for p in peaks:
        half = indicator[p] / 2.0
        left, right = p, p
        while left > 0 and indicator[left] > half:
            left -= 1
        while right < omega.size - 1 and indicator[right] > half:
            right += 1
        width = max(omega[right] - omega[left], 2.0 * (omega[1] - omega[0]))
        theta.append((omega[p], np.clip(width / (2.0 * omega[p]), *DAMPING_BOUNDS)))
    theta = np.array(theta).reshape(-1, 2)
    return np.concatenate([np.log(theta[:, 0]), theta[:, 1]])


def _fit(omega: np.ndarray, data: np.ndarray, powers: np.ndarray, theta0: np.ndarray) -> np.ndarray:
    n = theta0.size // 2
    lower = np.concatenate([np.full(n, np.log(omega[0] / 2)), np.full(n, DAMPING_BOUNDS[0])])
    upper = np.concatenate([np.full(n, np.log(omega[-1] * 2)), np.full(n, DAMPING_BOUNDS[1])])
    fit = optimize.least_squares(
        lambda theta: _flat(_solve(omega, data, powers, _poles(theta))[1]),
        np.clip(theta0, lower, upper),
        bounds=(lower, upper),
        x_scale="jac",
        xtol=1e-12,
        ftol=1e-12,
    )
    return fit.x


def _flat(misfit: np.ndarray) -> np.ndarray:
    return np.concatenate([misfit.real.ravel(), misfit.imag.ravel()])


def identify_modes(
    measured: MeasuredFRF, modes: int, band_hz: tuple[float, float] | None = None
) -> IdentifiedModes:
    """The `modes` modes of `measured` in `band_hz` (module docstring).

    Raises
    ------
    InputError
        For a band with fewer than 4 frequencies per mode, or fewer peaks than `modes`.
    """
    f = measured.frequency_hz
    band = (float(f[0]), float(f[-1])) if band_hz is None else (float(band_hz[0]), float(band_hz[1]))
    keep = (f >= band[0]) & (f <= band[1])
    if modes < 1 or keep.sum() < 4 * modes + 4:
        raise InputError(
            "band", f"{keep.sum()} frequencies in {band[0]:g}-{band[1]:g} Hz; too few for {modes} modes"
        )
    omega = 2.0 * np.pi * f[keep]
    raw = np.array([c.values[keep] for c in measured.channels])
    powers = np.array([POWER[c.quantity] for c in measured.channels])
    scale = np.abs(raw).max(axis=1, keepdims=True)
    data = raw / scale
    theta = _fit(omega, data, powers, _starting_poles(omega, data, modes))
    while theta.size // 2 < modes:  # a mode the indicator hides (a node, a neighbour): where the misfit peaks
        found = theta.size // 2
        # not at the band's ends, where a misfit peaks for the modes outside it
        extra = _starting_poles(omega, _solve(omega, data, powers, _poles(theta))[1], 1, omega.size // 20)
        if extra.size == 0:
            raise InputError("--modes", f"the data shows {found} modes in the band; asked for {modes}")
        theta = _fit(
            omega, data, powers, np.concatenate([theta[:found], extra[:1], theta[found:], extra[1:]])
        )
    poles = _poles(theta)
    order = np.argsort(np.abs(poles))
    coefficients, misfit = _solve(omega, data, powers, poles)
    residues = (coefficients[:, :modes] + 1j * coefficients[:, modes : 2 * modes]) * scale  # channels × modes
    norm = np.linalg.norm(_flat(data))
    return IdentifiedModes(
        frequency_hz=np.abs(poles[order]) / (2.0 * np.pi),
        damping_ratio=-poles[order].real / np.abs(poles[order]),
        residues=residues[:, order],
        channels=tuple(c.name for c in measured.channels),
        band_hz=band,
        fit_error=float(np.linalg.norm(_flat(misfit)) / norm),
    )


def mac(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The modal assurance criterion of each column of `first` against each of `second` (complex shapes
    over the same channels): |φ_aᴴ φ_b|² / ((φ_aᴴ φ_a)(φ_bᴴ φ_b)), in [0, 1]."""
    cross = np.abs(first.conj().T @ second) ** 2
    return cross / np.outer(np.sum(np.abs(first) ** 2, axis=0), np.sum(np.abs(second) ** 2, axis=0))
