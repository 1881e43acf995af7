"""Viscoelastic propellant through the frequency correspondence principle (report eqs 2-30..2-39).

Mode shapes are the elastic ones; frequencies follow (ω_v / ω_e)² = 1 + G1(ω_v) / G0 (eq 2-39) with the
storage modulus G1 = K1 ω^κ (eq 2-37) and, optionally, the loss modulus G2 = K2 ω^ε (eq 2-38), which the
report neglects and we expose as a modal loss factor for damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..errors import InputError, require
from ..units import require_finite


@dataclass(frozen=True)
class ViscoelasticModulus:
    """Power-law storage and loss moduli, ω in rad/s, all SI.

    Parameters
    ----------
    storage_coefficient : float
        K1 [Pa·s^κ], so that G1 = K1 ω^κ [Pa].
    storage_exponent : float
        κ >= 0.
    loss_coefficient : float
        K2 [Pa·s^ε], G2 = K2 ω^ε; 0 (the report's assumption) means no loss.
    loss_exponent : float
        ε >= 0.
    """

    storage_coefficient: float
    storage_exponent: float
    loss_coefficient: float = 0.0
    loss_exponent: float = 0.0

    def __post_init__(self) -> None:
        require_finite(self.storage_coefficient, "storage_coefficient", positive=False, minimum=0.0)
        require_finite(self.storage_exponent, "storage_exponent", positive=False, minimum=0.0)
        require_finite(self.loss_coefficient, "loss_coefficient", positive=False, minimum=0.0)
        require_finite(self.loss_exponent, "loss_exponent", positive=False, minimum=0.0)

    def storage(self, omega: np.ndarray | float) -> np.ndarray:
        """G1(ω) = K1 ω^κ [Pa] (eq 2-37)."""
        return self.storage_coefficient * np.asarray(omega, dtype=float) ** self.storage_exponent

    def loss(self, omega: np.ndarray | float) -> np.ndarray:
        """G2(ω) = K2 ω^ε [Pa] (eq 2-38)."""
        return self.loss_coefficient * np.asarray(omega, dtype=float) ** self.loss_exponent


def _frequency_ratio(b: float, kappa: float) -> float:
    """The root s = ω_v/ω_e >= 1 of s² − b s^κ − 1 = 0 continuous with s = 1 at b = 0."""
    if b == 0.0:
        return 1.0
    if kappa == 1.0:
        return 0.5 * (b + np.sqrt(b * b + 4.0))
    if kappa == 2.0:
        if b >= 1.0:
            raise InputError(
                "viscoelastic", f"no viscoelastic frequency: K1 ω_e²/G0 = {b:.4g} >= 1 with κ = 2"
            )
        return 1.0 / np.sqrt(1.0 - b)

    def g(s: float) -> float:
        return s * s - b * s**kappa - 1.0

    if kappa < 2.0:
        # g(1) = −b < 0 and g >= 0 once s >= sqrt(2) and s^(2−κ) >= 2b; g has one sign change on s > 0.
        upper = max(np.sqrt(2.0), (2.0 * b) ** (1.0 / (2.0 - kappa)))
    else:
        # κ > 2: g rises to a maximum at s* and falls; 0 or 2 roots. Take the lower (elastic-continuous) one.
        s_star = (2.0 / (b * kappa)) ** (1.0 / (kappa - 2.0))
        if s_star <= 1.0 or g(s_star) < 0.0:
            raise InputError(
                "viscoelastic", f"no viscoelastic frequency for κ = {kappa} > 2 at K1 ω_e^κ/G0 = {b:.4g}"
            )
        upper = s_star
    return optimize.brentq(g, 1.0, upper, xtol=1e-15, rtol=4 * np.finfo(float).eps)


def _angular(value: object, field: str) -> np.ndarray:
    """Frequencies [rad/s] as a float array, or InputError."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, f"must be numbers in rad/s; got {value!r}") from None


def _check(shear_modulus: object, modulus: object) -> None:
    require_finite(shear_modulus, "shear_modulus")
    require(modulus, ViscoelasticModulus, "modulus", "a ViscoelasticModulus")


def viscoelastic_frequency(
    omega_elastic: np.ndarray | float, shear_modulus: float, modulus: ViscoelasticModulus
) -> np.ndarray:
    """Viscoelastic natural frequencies from the correspondence principle (eq 2-39, the SEARCH2 equation).

    Solves ω_v² = ω_e² (1 + K1 ω_v^κ / G0) exactly. With s = ω_v/ω_e and b = K1 ω_e^κ / G0 this is
    s² − b s^κ − 1 = 0, which has exactly one positive root for 0 <= κ < 2 (closed form for κ = 1). For
    κ = 2 a root exists only if b < 1; for κ > 2 there are 0 or 2, and the lower one, continuous with the
    elastic frequency as K1 → 0, is returned. No root raises :class:`InputError`.

    Parameters
    ----------
    omega_elastic : array_like
        Elastic frequencies ω_e [rad/s] >= 0 (0, the rigid rotation, maps to 0).
    shear_modulus : float
        G0 [Pa], the zero-frequency modulus.
    modulus : ViscoelasticModulus
        K1, κ (K2, ε unused here).

    Returns
    -------
    numpy.ndarray
        ω_v [rad/s], same shape as `omega_elastic`.
    """
    omega_e = _angular(omega_elastic, "omega_elastic")
    _check(shear_modulus, modulus)
    kappa = modulus.storage_exponent
    out = np.zeros_like(omega_e)
    for index, w in np.ndenumerate(omega_e):
        if w > 0.0:
            b = modulus.storage_coefficient * w**kappa / shear_modulus
            out[index] = w * _frequency_ratio(b, kappa)
    return out


def loss_factor(omega: np.ndarray | float, shear_modulus: float, modulus: ViscoelasticModulus) -> np.ndarray:
    """Modal loss factor η = G2(ω) / (G0 + G1(ω)) at the viscoelastic frequency ω [rad/s].

    The effective storage modulus of eq 2-39 is G0 + G1(ω); a mode then dissipates like a damping ratio
    ζ ≈ η / 2. The rigid rotation stores no strain energy, so its η is irrelevant (reported as 0).

    Parameters
    ----------
    omega : float or numpy.ndarray
        [rad/s].
    shear_modulus : float
        G0 [Pa].
    modulus : ViscoelasticModulus

    Returns
    -------
    numpy.ndarray
    """
    omega = _angular(omega, "omega")
    _check(shear_modulus, modulus)
    eta = modulus.loss(omega) / (shear_modulus + modulus.storage(omega))
    return np.where(omega > 0.0, eta, 0.0)
