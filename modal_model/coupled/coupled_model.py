"""The coupled model's types and what every coupling kind builds it from: the model in component
coordinates (:class:`CoupledModel`, each bond a :class:`BondedSlice`), the vehicle's coordinates, the law's
Maxwell branches on the propellant's stiffness, a slice's modal blocks, the bare vehicle's rows, and the
system's undamped modes. The kinds themselves: :mod:`modal_model.coupled.slices` and
:mod:`modal_model.coupled.grain_coupling`, registered in :mod:`modal_model.coupled.kinds`."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from ..grain.continuum import GrainReduction
from ..grain.fixed_interface import FixedInterfaceModes
from ..propellant.laws import PropellantLaw
from ..propellant.shear_modes import HollowCylinder, ShearModes, bond_radius
from ..vehicle import TorsionVehicle, vehicle_modes
from .damping import Damping, vehicle_damping_matrix
from .system import PropellantVehicle


@dataclass(frozen=True, eq=False)
class BondedSlice:
    """One slice expressed in the coupled model's coordinates z (result object).

    Attributes
    ----------
    station : str
        The vehicle station it is bonded to.
    cylinder : HollowCylinder
        The slice (its own length).
    bond : {"outer", "inner"}
    twist : numpy.ndarray
        Row: φ(r_f) − φ(a) = twist · z, the free face's rotation relative to the bonded face [rad].
    momentum : numpy.ndarray
        Row: the slice's angular momentum H = 2π l δ ∫ r² ρ̇ dr = momentum · ż [kg·m²·rad/s]; the torque
        through the bond is momentum · z̈.
    deflection : callable
        ``deflection(r)`` -> matrix (len(r), n): ρ(r) = deflection(r) @ z [m].
    modes : ShearModes, FixedInterfaceModes or None
        The component shapes (None for the rigid assumption).
    reaction : tuple of numpy.ndarray, optional
        The continuum grain's stations: the bond torque is not this station's own momentum rate but what
        the vehicle's equilibrium leaves for the bond, torque = applied − (a · z̈ + c · ż + k · z) with
        (a, c, k) these rows (the station's inertia, damping and stiffness rows of the bare vehicle).
    """

    station: str
    cylinder: HollowCylinder
    bond: str
    twist: np.ndarray
    momentum: np.ndarray
    deflection: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    modes: ShearModes | FixedInterfaceModes | GrainReduction | None = None
    reaction: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def bond_radius(self) -> float:
        return bond_radius(self.cylinder, self.bond)  # type: ignore[arg-type]

    @property
    def bond_area_moment(self) -> float:
        """2π a² l [m³]: bond shear stress = bond torque / this."""
        return 2.0 * np.pi * self.bond_radius**2 * self.cylinder.length


@dataclass(frozen=True, eq=False, kw_only=True)
class CoupledModel:
    """M z̈ + C ż + K z = forces, subject to G z = 0 (result object).

    Attributes
    ----------
    assumption, basis : str
    law : PropellantLaw
    mass, stiffness, damping : numpy.ndarray
        (n, n), SI in the coordinates' own units.
    constraint : numpy.ndarray
        G, shape (n_c, n): the free-free bond; empty for the other bases.
    vehicle : numpy.ndarray
        V, shape (n_stations, n): station rotations θ = V z.
    slices : tuple of BondedSlice
    relaxation : tuple of (float, numpy.ndarray)
        The prony assumption's Maxwell branches: (τ_i [s], the stiffness it adds: a vector k_j g_i / G0 per
        propellant coordinate j, zero elsewhere, or, for the continuum grain, the matrix K_e g_i / G0 over
        the coordinates). A branch acts through internal coordinates b_i: force K (z − b_i),
        τ_i ḃ_i = z − b_i. Empty for the other assumptions.
    momentum : numpy.ndarray or None
        Row: the whole propellant's angular momentum (the torque through all the bonds is momentum · z̈);
        None: the slices' sum.
    grain : GrainReduction or None
        The continuum grain's reduction, and `grain_coordinates` Q (its coordinates q = Q z): the field
        :attr:`grain_field` = basis Q over every FE degree of freedom follows on first use (for fields along
        the grain; the mesh stays here).
    settings : dict
        What produced it (basis, numbers of modes).
    """

    law: PropellantLaw
    basis: str
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    constraint: np.ndarray
    vehicle: np.ndarray
    slices: tuple[BondedSlice, ...]
    relaxation: tuple[tuple[float, np.ndarray], ...] = ()
    settings: dict = field(default_factory=dict)
    momentum: np.ndarray | None = None
    grain: GrainReduction | None = field(default=None, repr=False)
    grain_coordinates: np.ndarray | None = field(default=None, repr=False)

    @functools.cached_property
    def grain_field(self) -> np.ndarray | None:
        """(n_dofs, n): the grain's field ψ = grain_field @ z at every FE degree of freedom (formed when a
        field is asked for: a study's samples read only rows of it, :func:`grain_rows`)."""
        if self.grain is None or self.grain_coordinates is None:
            return None
        return self.grain.basis @ self.grain_coordinates

    @property
    def assumption(self) -> str:
        return self.law.name

    @property
    def size(self) -> int:
        return int(self.mass.shape[0])

    @property
    def propellant_momentum(self) -> np.ndarray:
        """Row H · ż of the whole propellant's angular momentum."""
        return self.momentum if self.momentum is not None else sum(s.momentum for s in self.slices)


@dataclass(frozen=True)
class VehicleBasis:
    """The vehicle's lowest `modes` free-free modes and, for each station of `static_at`, the static shape
    of a unit torque there balanced by the rigid roll's inertia relief, M-orthogonal to the modes: the
    residual flexibility the truncated modes had where forces enter (modal truncation augmentation), so
    the quasi-static response at those stations stays exact.
    """

    modes: int
    static_at: tuple[str, ...] = ()


def vehicle_coordinates(vehicle: TorsionVehicle, count: int | VehicleBasis | None) -> np.ndarray:
    """T_v (n_stations, n_v): the identity for all stations, else the lowest `count` free-free modes (with
    a :class:`VehicleBasis`, its static shapes too)."""
    n = len(vehicle.stations)
    if count is None:
        return np.eye(n)
    if not isinstance(count, VehicleBasis):
        return vehicle_modes(vehicle, count).shapes.T  # validates count
    shapes = vehicle_modes(vehicle, count.modes).shapes.T
    m, k = vehicle.inertias, vehicle.stiffness_matrix()
    total = m.sum()
    index = vehicle.index
    # K + m mᵀ / J is positive definite; for a self-equilibrated f its solution is K⁺ f with mᵀu = 0.
    regular = k + np.outer(m, m) / total * (np.abs(k).max() / m.max())
    columns = [shapes]
    for station in dict.fromkeys(count.static_at):
        force = -m / total
        force[index[station]] += 1.0
        u = linalg.solve(regular, force, assume_a="pos")
        before = np.sqrt(u @ (m * u))
        basis = np.hstack(columns)
        u -= basis @ np.linalg.solve(basis.T @ (m[:, None] * basis), basis.T @ (m * u))
        if np.sqrt(u @ (m * u)) > 1e-8 * before:  # else the modes already hold it
            columns.append((u / np.abs(u).max())[:, None])
    return np.hstack(columns)


def place_block(rows: int, columns: int, offset: int, block: np.ndarray) -> np.ndarray:
    """A (rows, columns) zero matrix with `block` in the columns offset..offset + block.shape[1]."""
    out = np.zeros((rows, columns))
    out[:, offset : offset + block.shape[1]] = block
    return out


def law_branches(
    system: PropellantVehicle, law: PropellantLaw, elastic_stiffness: np.ndarray
) -> tuple[tuple[float, np.ndarray], ...]:
    """The law's Maxwell branches on the model's propellant stiffness at G0 (a vector per coordinate or a
    matrix): each adds g_i / G0 of it (correspondence principle: a homogeneous propellant's stiffness in
    any fixed shapes scales with its modulus)."""
    g0 = system.propellant.shear_modulus
    return tuple((tau, elastic_stiffness * fraction) for tau, fraction in law.branches(g0))


def slice_blocks(
    system: PropellantVehicle, law: PropellantLaw, damping: Damping, modes, share: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One slice's modal stiffness under the law, its damping per coordinate and its stiffness at G0,
    each per unit of the modes' generalized mass (multiply by it)."""
    g0 = system.propellant.shear_modulus
    omega = law.mode_frequencies(modes.omega, g0)
    per_mode = damping.for_law(law).per_mode(system, law, modes, omega, share)
    return omega**2, per_mode, modes.omega**2


def vehicle_rows(system: PropellantVehicle, vehicle: np.ndarray, damping: Damping) -> tuple[np.ndarray, ...]:
    """Vᵀ M, Vᵀ C, Vᵀ K of the bare vehicle (coordinates × stations): the model's vehicle matrices are these
    times V, and a station's column is its inertia, damping and spring row in the model's coordinates."""
    bare = system.vehicle
    return tuple(
        vehicle.T @ matrix
        for matrix in (bare.mass_matrix(), vehicle_damping_matrix(bare, damping), bare.stiffness_matrix())
    )


def undamped_modes(model, *, rigid_roll: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """System frequencies ω [rad/s] (ascending) and mode shapes z (rows), mass-normalized in z.

    `model` is anything with ``mass``, ``stiffness`` and ``constraint`` (a :class:`CoupledModel`, a
    state-space model's second-order form). The bond, where it is a constraint, is eliminated with an
    orthonormal null-space basis (the primal form); then ``eigh(K, M)``. Without a constraint the matrices
    are used as they are (a study builds four models a sample: the identity basis's four dense products
    were a fifth of the time). With `rigid_roll` the lowest mode is the connected free-free system's one
    rigid roll, its frequency set to exactly 0.
    """
    if model.constraint.shape[0]:
        basis = linalg.null_space(model.constraint)
        km = basis.T @ model.stiffness @ basis
        mm = basis.T @ model.mass @ basis
    else:
        basis, km, mm = None, model.stiffness, model.mass
    omega2, y = linalg.eigh(0.5 * (km + km.T), 0.5 * (mm + mm.T))
    if basis is not None:
        y = basis @ y
    if rigid_roll:
        omega2[0] = 0.0  # round-off otherwise
    return np.sqrt(np.clip(omega2, 0.0, None)), y.T
