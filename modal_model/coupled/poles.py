"""The damped poles of a state-space torsion model, and the complex modes behind them.

A lossy propellant law (the Prony series) has no undamped modes worth reporting: its relaxed (G∞) system
frequencies are far from where it resonates (atlas-fire: 225 rad/s relaxed, 255 rad/s damped pole). Its
system frequencies are the natural frequencies ω_n = |λ| and damping ratios ζ = −Re λ / |λ| of the
oscillatory poles λ of A; the real poles are its relaxations. Every report, figure and command that shows
system frequencies of such a law takes them from here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .coupling import SystemModes, _normalize


@dataclass(frozen=True)
class Pole:
    """One pole, or one conjugate pair: natural frequency ω_n [rad/s], damping ratio ζ (None for the
    rigid roll), and what it is ("rigid roll", "oscillatory", "relaxation")."""

    omega_n: float
    damping_ratio: float | None
    kind: str

    @property
    def frequency_hz(self) -> float:
        return self.omega_n / (2.0 * np.pi)


def poles(model) -> list[Pole]:
    """The poles of `model` (a TorsionStateSpace), one per conjugate pair, ascending in ω_n: the rigid roll
    (if the model has it), the oscillatory pairs and the real (relaxation, overdamped) poles."""
    eig = np.linalg.eigvals(np.asarray(model.ss.A))
    zero = np.abs(eig) <= 1e-9 * max(np.abs(eig).max(), 1.0)
    out = [Pole(0.0, None, "rigid roll")] if zero.any() else []
    kept = eig[(eig.imag >= 0.0) & ~zero]
    for lam in sorted(kept, key=abs):
        wn = float(abs(lam))
        zeta = float(-lam.real / wn)
        real = zeta >= 1.0 - 1e-9  # a real pole (its imaginary part round-off): a relaxation
        out.append(Pole(wn, min(zeta, 1.0), "relaxation" if real else "oscillatory"))
    return out


def system_frequencies(model) -> list[Pole]:
    """What a report lists as the system frequencies of `model`'s law: the undamped modes (ω, ζ = None) of
    a law without its own loss, the damped oscillatory poles of one with it; rigid roll excluded."""
    if not model.law.own_loss:
        return [Pole(float(w), None, "undamped mode") for w in model.omega[1:]]
    return [p for p in poles(model) if p.kind == "oscillatory"]


def complex_modes(model, system) -> SystemModes:
    """The damped modes of a full modal `model` (its :attr:`coordinates` map the states to component
    coordinates z) as SystemModes: ω_n of each oscillatory pole, its damping ratio, and the mode's shape
    at the phase of its largest vehicle rotation (real part), normalized like the undamped modes."""
    if model.coordinates is None or model.second_order is None:
        raise ValueError("complex modes need the full modal model (no reduction)")
    lam, v = np.linalg.eig(np.asarray(model.ss.A))
    oscillatory = lam.imag > 1e-9 * np.abs(lam)
    order = np.argsort(np.abs(lam[oscillatory]))
    lam, v = lam[oscillatory][order], v[:, oscillatory][:, order]
    coupled = model.second_order.coupled
    z = (model.coordinates @ v).T  # (modes, coordinates), complex
    theta = z @ coupled.vehicle.T
    peak = theta[np.arange(theta.shape[0]), np.argmax(np.abs(theta), axis=1)]
    z = (z * (np.abs(peak) / peak)[:, None]).real  # rotate each mode to its largest rotation's phase
    if model.settings.get("rigid_roll") != "exclude":  # the rigid roll: state 0, u_0 (z = its shape)
        z = np.vstack([model.coordinates[:, 0], z])
        lam = np.concatenate([[0.0], lam])
    theta = z @ coupled.vehicle.T
    factor = _normalize(theta, np.einsum("ij,jk,ik->i", z, coupled.mass, z))
    z = z * factor[:, None]

    def deflection(r: np.ndarray, k: int) -> np.ndarray:
        return z @ coupled.slices[k].deflection(r).T

    wn = np.abs(lam)
    zeta = np.where(wn > 0, -np.real(lam) / np.where(wn > 0, wn, 1.0), 0.0)
    return SystemModes(
        assumption=model.assumption,
        method="damped poles",
        omega=wn,
        vehicle_shapes=theta * factor[:, None],
        propellant_deflection=deflection,
        system=system,
        settings=model.settings,
        damping_ratio=zeta,
    )
