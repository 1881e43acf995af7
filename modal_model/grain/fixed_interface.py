"""The fixed-interface (Craig–Bampton) basis of one bonded propellant slice, with its residual inertia vector.

A slice bonded at radius a turns rigidly with its bond face (the constraint mode ρ = r θ, which carries no
strain), plus deformation with the bond held: ρ(r) = r θ + Σ a_n φ_n(r). The deformation shapes are

* the exact Bessel shear modes p_n with the bonded face pinned and the other face free
  (:func:`modal_model.propellant.shear_modes.shear_modes`, free-pinned for a case bond, pinned-free for a bore
  bond);
* one residual vector ψ: the static deflection of the slice, bond held, under the inertia load of a unit
  angular acceleration of the bond, less its part in the kept modes. In the fixed-interface modes that
  static deflection is Σ_n p_n L_n / (M_n ω_n²) (L_n = 2π l δ ∫ r² p_n dr, the load's projection), so

      ψ = Σ_{N < n <= N + M} p_n L_n / (M_n ω_n²),      M = 400 further exact modes.

  It carries the quasi-static response of every mode left out, which the truncated modal sum lacks (the
  mode-acceleration correction, as a shape); it is M- and K-orthogonal to the kept modes and its mass,
  stiffness and coupling are exact sums over true modes (no subtraction of nearly equal numbers: the
  closed-form static deflection g(r) = r³ − (a² + r_f⁴/a²) r + r_f⁴/r minus its kept part loses every
  digit for the disc rig's small bore). The terms fall as n⁻⁶ (mass) and n⁻⁴ (stiffness), so the 400
  suffice. Without ψ the system converges as about N⁻³; with it, far faster (docs/VALIDATION.md
  section 2).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from ..propellant.shear_modes import (
    Bond,
    HollowCylinder,
    ShearModes,
    fixed_interface_boundary,
    free_radius,
    shear_modes,
)

#: Further exact modes summed into the residual vector.
RESIDUAL_TERMS = 400


@dataclass(frozen=True, eq=False)
class FixedInterfaceModes:
    """Deformation shapes of one bonded slice with the bond held (result object).

    Attributes
    ----------
    cylinder : HollowCylinder
    bond : {"outer", "inner"}
    shear : ShearModes
        The N exact fixed-interface shear modes (normalized to 1 at the free face).
    omega : numpy.ndarray
        Elastic frequencies [rad/s] of the shapes: the N modes, then ψ's Rayleigh quotient
        sqrt(K_ψ / M_ψ) (above ω_N).
    generalized_mass : numpy.ndarray
        M_n = 2π l δ ∫ r φ_n² dr [kg].
    rigid_coupling : numpy.ndarray
        L_n = 2π l δ ∫ r² φ_n dr [kg·m]: the mass coupling with the rigid rotation.
    residual : ShearModes or None
        The further modes ψ is summed from, and ``weights`` their coefficients (ψ's normalization: the
        generalized mass of the first mode).
    free_face : numpy.ndarray or None
        Every shape at the free face (ψ's too), evaluated once per cross-section: what a slice's twist
        reads, for every law's model.
    """

    cylinder: HollowCylinder
    bond: Bond
    shear: ShearModes
    omega: np.ndarray
    generalized_mass: np.ndarray
    rigid_coupling: np.ndarray
    residual: ShearModes | None = None
    weights: np.ndarray | None = None
    free_face: np.ndarray | None = None

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def generalized_stiffness(self) -> np.ndarray:
        """K_n = M_n ω_n² [N/m] (elastic)."""
        return self.generalized_mass * self.omega**2

    def shape(self, r: np.ndarray) -> np.ndarray:
        """φ_n(r), shape (n_modes, len(r)); the modes are 1 at the free face."""
        r = np.atleast_1d(np.asarray(r, dtype=float))
        modes = self.shear.shape(r)
        if self.residual is None:
            return modes
        return np.vstack([modes, (self.weights @ self.residual.shape(r))[None, :]])


def fixed_interface_modes(
    cylinder: HollowCylinder, bond: Bond, n_modes: int, *, residual: bool = True
) -> FixedInterfaceModes:
    """The fixed-interface basis of a slice: N exact shear modes, plus the residual vector ψ by default.

    Parameters
    ----------
    cylinder : HollowCylinder
        The slice (its own length; G0 its elastic modulus).
    bond : {"outer", "inner"}
        The bonded face.
    n_modes : int
        Fixed-interface shear modes N (>= 1); the basis has N + 1 shapes with the residual vector.
    residual : bool
        Add ψ (default). Without it, the plain Craig–Bampton basis of N modes.

    Returns
    -------
    FixedInterfaceModes

    Notes
    -----
    Shapes and frequencies do not depend on the length l; masses and couplings are proportional to it. The
    basis is therefore computed once per cross-section (the 412 Bessel roots behind a residual vector are most
    of the cost) and scaled to each slice: the Atlas slices share one cross-section.
    """
    unit = _unit_length_modes(dataclasses.replace(cylinder, length=1.0), bond, n_modes, residual)
    length = cylinder.length

    def scaled(modes: ShearModes) -> ShearModes:
        coupling = None if modes.rigid_coupling is None else modes.rigid_coupling * length
        return dataclasses.replace(
            modes,
            cylinder=cylinder,
            generalized_mass=modes.generalized_mass * length,
            rigid_coupling=coupling,
        )

    return dataclasses.replace(
        unit,
        cylinder=cylinder,
        shear=scaled(unit.shear),
        generalized_mass=unit.generalized_mass * length,
        rigid_coupling=unit.rigid_coupling * length,
        residual=None if unit.residual is None else scaled(unit.residual),
    )


def _with_free_face(basis: FixedInterfaceModes) -> FixedInterfaceModes:
    """The basis with its shapes at the free face (:attr:`FixedInterfaceModes.free_face`)."""
    face = free_radius(basis.cylinder, basis.bond)
    return dataclasses.replace(basis, free_face=basis.shape(np.array([face]))[:, 0])


@functools.lru_cache(maxsize=32)
def _unit_length_modes(
    cylinder: HollowCylinder, bond: Bond, n_modes: int, residual: bool
) -> FixedInterfaceModes:
    boundary = fixed_interface_boundary(bond)
    if not residual:
        modes = shear_modes(cylinder, n_modes, boundary)
        basis = FixedInterfaceModes(
            cylinder, bond, modes, modes.omega, modes.generalized_mass, modes.rigid_coupling
        )
        return _with_free_face(basis)
    every = shear_modes(cylinder, n_modes + RESIDUAL_TERMS, boundary)
    modes, tail = every.subset(slice(0, n_modes)), every.subset(slice(n_modes, None))
    coefficients = tail.rigid_coupling / (tail.generalized_mass * tail.omega**2)
    m_psi = np.sum(coefficients**2 * tail.generalized_mass)
    weights = coefficients * np.sqrt(modes.generalized_mass[0] / m_psi)
    mass = np.sum(weights**2 * tail.generalized_mass)
    stiffness = np.sum(weights**2 * tail.generalized_mass * tail.omega**2)
    basis = FixedInterfaceModes(
        cylinder,
        bond,
        modes,
        np.append(modes.omega, np.sqrt(stiffness / mass)),
        np.append(modes.generalized_mass, mass),
        np.append(modes.rigid_coupling, weights @ tail.rigid_coupling),
        tail,
        weights,
    )
    return _with_free_face(basis)
