"""Appendix C: asymptotic approximations of the free-free shear modes.

J_n(x) ≈ cos(x − π/4 − nπ/2) / sqrt(πx/2) and Y_n(x) ≈ sin(...) / sqrt(πx/2) (eqs C-3, C-4) turn the
secular equation into (eq C-15, the pole-free form of C-16)

    (λ² R0 Ri + 4) sin λ(Ri − R0) + 2λ (R0 − Ri) cos λ(Ri − R0) = 0

and the generalized mass into eq C-12. Errata: C-9 and C-12 print λ where the propellant length l
belongs (derivation from C-2, which has 2π l δ); we use l. The approximation is only offered as an
explicitly requested alternative: its accuracy against the exact solution is in docs/VALIDATION.md.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, require
from .shear_modes import HollowCylinder, ShearModes, check_modes, find_roots, rigid_rotation


def asymptotic_secular_function(t: np.ndarray, radius_ratio: np.ndarray | float) -> np.ndarray:
    """Eq C-15 in t = λ (R0 − Ri), divided by (λ² R0 Ri + 4) to stay O(1).

    With q = R0 Ri / (R0 − Ri)² = ρ / (1 − ρ)²: 2t cos t / (q t² + 4) − sin t.
    """
    rho = np.asarray(radius_ratio, dtype=float)
    q = rho / (1.0 - rho) ** 2
    t = np.asarray(t, dtype=float)
    return 2.0 * t * np.cos(t) / (q * t**2 + 4.0) - np.sin(t)


class _AsymptoticShapes:
    """p(r) ≈ sqrt(R0/r) u(r)/u(R0), u(r) = 2 sin λ(Ri − r) − λRi cos λ(Ri − r) (end of App. C)."""

    def __init__(self, cylinder: HollowCylinder, lam: np.ndarray):
        self.cylinder = cylinder
        self.elastic = lam > 0.0
        self.lam = lam[self.elastic][:, None]

    def u(self, r: np.ndarray) -> np.ndarray:
        arg = self.lam * (self.cylinder.inner_radius - r)
        return 2.0 * np.sin(arg) - self.lam * self.cylinder.inner_radius * np.cos(arg)

    def du(self, r: np.ndarray) -> np.ndarray:
        arg = self.lam * (self.cylinder.inner_radius - r)
        return -2.0 * self.lam * np.cos(arg) - self.lam**2 * self.cylinder.inner_radius * np.sin(arg)

    def __call__(self, r: np.ndarray, derivative: bool) -> np.ndarray:
        c = self.cylinder
        out = np.empty((self.elastic.size, r.size))
        out[~self.elastic] = rigid_rotation(c, r, derivative)
        scale = np.sqrt(c.outer_radius) / self.u(np.array([c.outer_radius]))
        rr = r[None, :]
        if derivative:
            out[self.elastic] = scale * (self.du(rr) / np.sqrt(rr) - 0.5 * self.u(rr) / rr**1.5)
        else:
            out[self.elastic] = scale * self.u(rr) / np.sqrt(rr)
        return out

    def generalized_mass(self) -> np.ndarray:
        """Eq C-12 with l in place of the printed λ in the prefactor (C-9)."""
        c = self.cylinder
        lam = self.lam[:, 0]
        ri = c.inner_radius
        two_u = 2.0 * lam * (ri - c.outer_radius)
        k_r = (2.0 * np.sin(0.5 * two_u) - lam * ri * np.cos(0.5 * two_u)) ** 2  # eq C-10
        bracket = (
            ri * (1.0 - np.cos(two_u))
            + (4.0 / lam - lam * ri**2) * np.sin(two_u) / 4.0
            - (two_u / 4.0) * (4.0 / lam + lam * ri**2)
        )
        out = np.empty(self.elastic.size)
        out[~self.elastic] = c.polar_inertia / c.outer_radius**2
        out[self.elastic] = 2.0 * np.pi * c.length * c.density * c.outer_radius / k_r * bracket
        return out


def asymptotic_shear_modes(
    cylinder: HollowCylinder, n_modes: int = 9, boundary: str = "free-free"
) -> ShearModes:
    """Free-free shear modes from the Appendix C asymptotic approximations (roots C-16, mass C-12).

    Parameters
    ----------
    cylinder : HollowCylinder
        Geometry and elastic shear modulus.
    n_modes : int
        Number of modes, the rigid rotation (exact, λ = 0) first.
    boundary : {"free-free"}
        Appendix C treats the free-free case only; other values raise :class:`InputError`.

    Returns
    -------
    ShearModes
        With ``method == "asymptotic"``.
    """
    require(cylinder, HollowCylinder, "cylinder", "a HollowCylinder")
    if boundary != "free-free":
        raise InputError(
            "boundary", f"the Appendix C approximation exists for free-free only; got {boundary!r}"
        )
    n_modes = check_modes(n_modes)
    lam = np.zeros(n_modes)
    if n_modes > 1:
        roots = find_roots(asymptotic_secular_function, cylinder.radius_ratio, n_modes - 1)
        lam[1:] = roots / cylinder.thickness
    shapes = _AsymptoticShapes(cylinder, lam)
    return ShearModes(
        cylinder, "free-free", "asymptotic", lam, shapes.generalized_mass(), cylinder.outer_radius, shapes
    )
