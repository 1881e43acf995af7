"""Propellant–vehicle system modes by component mode synthesis (report ch. III, eqs 3-24..3-56).

Component coordinates: for every propellant slice the modal coordinates q_n = a_n / R0 (so that the
generalized inertia is I_Fn = M_Fn R0², eq 3-49), and the vehicle's modal coordinates c_i. Kinetic and
strain energies are diagonal in them (eqs 3-40, 3-41). Each slice is bonded to its vehicle station at the
attachment radius r_a (R0 for the vehicle, Ri for the disc-shaft rig): the displacement condition
(eqs 3-24, 3-25, 3-46)

    Σ_n q_n (R0 / r_a) p_n(r_a) − Σ_i c_i ζ_i(s) = 0

is the only independent constraint. Two solutions that must agree:

* ``primal``: the constraint eliminated with an orthonormal null-space basis, then ``eigh`` (used by the
  state-space model);
* ``lagrange``: the report's multiplier form [M]{x} = (1/ω²)[N]{x} (eqs 3-48..3-51) solved through the
  frequency shift η (eqs 3-52..3-54).

Report defects handled here: eq 3-43 prints (ω_i² + ω²) where (ω_i² − ω²) belongs (the vehicle rows of
3-48 follow from the correct sign). The stress-continuity multiplier λ2 (eqs 3-26..3-32) is not an
independent condition: its propellant terms R0 G_F [p_n'(R0) − p_n(R0)/R0] vanish identically for free-free
modes, so all that is left of it is ω² R0 h ρ_s Σ c_i ζ_i(s) = 0, which pins the vehicle at the attachment
for every ω ≠ 0. It is available only as an opt-in (``stress_constraint=True``) with a warning, to show its
effect.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np
from scipy import linalg

from .assembly import CoupledModel, assemble, undamped_modes
from .errors import InputError
from .propellant import ShearModes, check_modes, shear_modes
from .radial_fe import radial_mesh
from .system import (
    ASSUMPTIONS,
    BASES,
    DEFAULT_BASIS,
    DEFAULT_PROPELLANT_MODES,
    Assumption,
    Attachment,
    Basis,
    PropellantVehicle,
    check_basis,
)
from .vehicle import VehicleModes, vehicle_modes
from .viscoelastic import viscoelastic_frequency

__all__ = [
    "ASSUMPTIONS",
    "BASES",
    "DEFAULT_BASIS",
    "DEFAULT_PROPELLANT_MODES",
    "METHODS",
    "Attachment",
    "PropellantVehicle",
    "StressConstraintWarning",
    "SystemModes",
    "couple",
    "fe_reference",
]

Method = Literal["primal", "lagrange", "fe"]
METHODS: tuple[str, ...] = get_args(Method)


class StressConstraintWarning(UserWarning):
    """The report's stress-continuity condition (λ2) is in use: it pins the vehicle at the attachment."""


@dataclass(frozen=True, eq=False)
class ComponentModes:
    """Component modes fed to the synthesis (result object).

    Attributes
    ----------
    propellant : list of ShearModes
        Free-free shear modes of each slice (shapes and generalized inertias).
    propellant_omega : list of numpy.ndarray
        Component frequencies used: elastic, or viscoelastic from eq 2-39 [rad/s].
    vehicle : VehicleModes
        Free-free vehicle modes (without the propellant).
    """

    propellant: list[ShearModes]
    propellant_omega: list[np.ndarray]
    vehicle: VehicleModes


def component_modes(
    system: PropellantVehicle,
    assumption: Assumption,
    propellant_modes: int = DEFAULT_PROPELLANT_MODES["free-free"],
    vehicle_modes_count: int | None = None,
) -> ComponentModes:
    """Free-free component modes of every slice and of the vehicle for the elastic or viscoelastic case."""
    check_modes(propellant_modes)
    props = [shear_modes(s, propellant_modes, "free-free") for s in system.slices]
    if assumption == "viscoelastic":
        omegas = [
            viscoelastic_frequency(m.omega, system.propellant.shear_modulus, system.viscoelastic)
            for m in props
        ]
    else:
        omegas = [m.omega for m in props]
    return ComponentModes(props, omegas, vehicle_modes(system.vehicle, vehicle_modes_count))


@dataclass(frozen=True, eq=False)
class SystemModes:
    """System frequencies and mode shapes (result object).

    Attributes
    ----------
    assumption, method : str
    omega : numpy.ndarray
        System natural frequencies ω [rad/s], ascending, rigid roll first.
    vehicle_shapes : numpy.ndarray
        Vehicle rotation at the stations in each system mode (eq 3-56), shape (n_modes, n_stations),
        kinetic-energy normalized (total generalized inertia 1 kg·m²), largest vehicle entry positive.
    propellant_deflection : callable
        ``propellant_deflection(r, k)`` -> circumferential deflection ρ(r) [m] of slice k in each system mode
        (eq 3-55), shape (n_modes, len(r)), same normalization.
    system : PropellantVehicle
    settings : dict
        Numbers of component modes, mesh, η: what produced these modes.
    """

    assumption: str
    method: str
    omega: np.ndarray
    vehicle_shapes: np.ndarray
    propellant_deflection: Callable[[np.ndarray, int], np.ndarray] = field(repr=False)
    system: PropellantVehicle = field(repr=False)
    settings: dict = field(default_factory=dict)

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def rigid(self) -> np.ndarray:
        """True for rigid-body (zero-frequency) modes."""
        return self.omega <= 1e-6 * max(float(self.omega.max()), 1.0)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)


def _normalize(vehicle_part: np.ndarray, modal_mass: np.ndarray) -> np.ndarray:
    """Per-mode factors: unit generalized inertia, sign so that the largest vehicle rotation is positive."""
    scale = 1.0 / np.sqrt(modal_mass)
    peak = vehicle_part[np.arange(vehicle_part.shape[0]), np.argmax(np.abs(vehicle_part), axis=1)]
    return scale * np.where(peak < 0.0, -1.0, 1.0)


def _constraint_matrix(
    system: PropellantVehicle, comps: ComponentModes, stress_constraint: bool
) -> tuple[np.ndarray, list[slice]]:
    """Rows G of G z = 0 over z = [q_slice0, q_slice1, ..., c]; column blocks per slice."""
    n_p = [m.n_modes for m in comps.propellant]
    n_v = comps.vehicle.n_modes
    blocks, start = [], 0
    for n in n_p:
        blocks.append(slice(start, start + n))
        start += n
    r_a, r_0 = system.radius, system.propellant.outer_radius
    rows = []
    for k, (att, modes) in enumerate(zip(system.attachments, comps.propellant, strict=True)):
        row = np.zeros(start + n_v)
        row[blocks[k]] = (r_0 / r_a) * modes.shape(np.array([r_a]))[:, 0]
        row[start:] = -comps.vehicle.at(att.station)
        rows.append(row)
    if stress_constraint:
        for att in system.attachments:
            row = np.zeros(start + n_v)
            row[start:] = comps.vehicle.at(att.station)
            rows.append(row)
    return np.array(rows), blocks


def _diagonal_model(comps: ComponentModes) -> tuple[np.ndarray, np.ndarray]:
    inertia = np.concatenate(
        [m.generalized_inertia for m in comps.propellant] + [comps.vehicle.generalized_inertia]
    )
    omega = np.concatenate([*comps.propellant_omega, comps.vehicle.omega])
    return inertia, inertia * omega**2


def synthesis_matrices(
    system: PropellantVehicle, comps: ComponentModes, stress_constraint: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[slice]]:
    """Diagonal component inertia and stiffness and the constraint rows: (m, k, G, slice blocks)."""
    m, k = _diagonal_model(comps)
    g, blocks = _constraint_matrix(system, comps, stress_constraint)
    return m, k, g, blocks


def _modes_from_coordinates(
    system: PropellantVehicle,
    comps: ComponentModes,
    assumption: str,
    method: str,
    omega: np.ndarray,
    z: np.ndarray,
    blocks: list[slice],
    settings: dict,
    m: np.ndarray,
) -> SystemModes:
    """Build SystemModes from component coordinates z (n_modes, n_coords); m: diagonal component inertia."""
    n_v = comps.vehicle.n_modes
    c = z[:, -n_v:]
    vehicle_shapes = c @ comps.vehicle.shapes
    factor = _normalize(vehicle_shapes, np.einsum("ij,j,ij->i", z, m, z))
    z = z * factor[:, None]
    vehicle_shapes = vehicle_shapes * factor[:, None]
    r_0 = system.propellant.outer_radius

    def deflection(r: np.ndarray, k: int) -> np.ndarray:
        # ρ(r) = Σ a_n p_n(r) = R0 Σ q_n p_n(r)  (eq 3-55)
        return r_0 * z[:, blocks[k]] @ comps.propellant[k].shape(np.atleast_1d(r))

    return SystemModes(assumption, method, omega, vehicle_shapes, deflection, system, settings)


def _solve_primal(m: np.ndarray, k: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    basis = linalg.null_space(g)
    km = basis.T @ (k[:, None] * basis)
    mm = basis.T @ (m[:, None] * basis)
    omega2, y = linalg.eigh(0.5 * (km + km.T), 0.5 * (mm + mm.T))
    return np.sqrt(np.clip(omega2, 0.0, None)), (basis @ y).T


def _solve_lagrange(
    m: np.ndarray, k: np.ndarray, g: np.ndarray, r_0: float, eta: float
) -> tuple[np.ndarray, np.ndarray]:
    """Eqs 3-48..3-54: [M] x = (1/ω²) [N] x with the shift λ' = 1/(η + ω²), H = (N + ηM)^-1 M."""
    n, n_c = m.size, g.shape[0]
    big_m = np.zeros((n + n_c, n + n_c))
    big_m[:n, :n] = np.diag(m)
    big_n = np.zeros_like(big_m)
    big_n[:n, :n] = np.diag(k)
    # Multiplier columns/rows as in eq 3-50: R0 p_n(R0) for the propellant, −R0 ζ_i(s) for the vehicle.
    big_n[:n, n:] = r_0 * g.T
    big_n[n:, :n] = r_0 * g
    # Equilibrate symmetrically (D A D): H becomes D⁻¹ H D, a similar matrix with the same eigenvalues,
    # but the solve no longer mixes stiffness entries ~1e9 with constraint entries ~1.
    shifted = big_n + eta * big_m
    d = np.ones(n + n_c)
    d[:n] = 1.0 / np.sqrt(np.abs(np.diag(shifted)[:n]))
    d[n:] = 1.0 / np.maximum(np.abs(shifted[n:, :n] * d[:n]).max(axis=1), np.finfo(float).tiny)
    h = linalg.solve(d[:, None] * shifted * d[None, :], d[:, None] * big_m * d[None, :])
    mu, vectors = linalg.eig(h)
    vectors = d[:, None] * vectors
    order = np.argsort(-np.abs(mu))[: n - n_c]  # the n − n_c finite system modes; the rest are λ' = 0
    mu, vectors = mu[order].real, vectors[:n, order].real.T
    omega2 = 1.0 / mu - eta
    ascending = np.argsort(omega2)
    return np.sqrt(np.clip(omega2[ascending], 0.0, None)), vectors[ascending]


def _modes_from_model(
    model: CoupledModel, system: PropellantVehicle, method: str, settings: dict
) -> SystemModes:
    """SystemModes of an assembled (fixed-interface or rigid) model: eigh, then normalized like the others."""
    omega, z = undamped_modes(model)
    vehicle_shapes = z @ model.vehicle.T
    factor = _normalize(vehicle_shapes, np.einsum("ij,jk,ik->i", z, model.mass, z))
    z = z * factor[:, None]

    def deflection(r: np.ndarray, k: int) -> np.ndarray:
        return z @ model.slices[k].deflection(r).T

    return SystemModes(
        model.assumption,
        method,
        omega,
        vehicle_shapes * factor[:, None],
        deflection,
        system,
        settings | model.settings,
    )


def couple(
    system: PropellantVehicle,
    assumption: Assumption = "elastic",
    *,
    basis: Basis = DEFAULT_BASIS,
    method: Method = "primal",
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
    stress_constraint: bool = False,
    eta: float | None = None,
    fe_elements: int = 60,
    fe_degree: int = 3,
) -> SystemModes:
    """System modes of the propellant–vehicle system for one propellant assumption.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : {"elastic", "viscoelastic", "rigid"}
        Shear modes at G0; at the viscoelastic frequencies of eq 2-39 (same shapes); or the propellant's
        inertia lumped at its stations (no propellant coordinates).
    basis : {"fixed-interface", "free-free"}
        The propellant's component modes (:mod:`modal_model.assembly`): fixed-interface (Craig–Bampton,
        the default, converges fast) or the report's free-free synthesis (ch. III).
    method : {"primal", "lagrange", "fe"}
        Null-space elimination of the free-free bond (for the fixed-interface basis: the direct solve, it
        has no constraint); the report's Lagrange multipliers with frequency shift (free-free only); or the
        radial FE propellant assembled into the lumped vehicle with no modal truncation (elastic only,
        any basis).
    propellant_modes : int, optional
        Shear modes per slice (default by basis: :data:`modal_model.system.DEFAULT_PROPELLANT_MODES`; the
        report used 9 free-free modes, the rigid rotation included).
    vehicle_modes_count : int, optional
        Vehicle modes (default all: the lumped vehicle is then represented exactly; the report used 12).
    stress_constraint : bool
        Add the report's λ2 condition (free-free only; not independent, pins the vehicle at the
        attachment; warns).
    eta : float, optional
        Frequency shift η [rad²/s²] of eq 3-52 (lagrange only); default: the square of the lowest
        nonzero component frequency.
    fe_elements, fe_degree : int
        Radial mesh of each slice for ``method="fe"``.

    Returns
    -------
    SystemModes
    """
    assumption = system.check_assumption(assumption)
    basis = check_basis(basis)
    if method not in METHODS:
        raise InputError("method", f"unknown method {method!r}; allowed: {', '.join(METHODS)}")
    if basis == "fixed-interface" and method == "lagrange":
        raise InputError(
            "method",
            "lagrange is the report's multiplier form of the free-free synthesis; use basis free-free",
        )
    if basis == "fixed-interface" and stress_constraint and method != "fe":
        raise InputError(
            "stress-constraint",
            "the report's stress multiplier belongs to the free-free synthesis; use basis free-free",
        )
    if stress_constraint:
        warnings.warn(
            "the stress-continuity multiplier (eqs 3-26..3-32) is not an independent condition for free-free "
            "propellant modes; kept, it pins the vehicle at the attachment station",
            StressConstraintWarning,
            stacklevel=2,
        )
    settings: dict = {"method": method}
    if method == "fe" and assumption != "rigid":
        if assumption != "elastic":
            raise InputError(
                "method",
                "fe is a reference for the elastic assumption only "
                "(the viscoelastic modulus is frequency dependent)",
            )
        return fe_reference(
            system, n_elements=fe_elements, degree=fe_degree, stress_constraint=stress_constraint
        )
    if assumption == "rigid" or basis == "fixed-interface":
        model = assemble(
            system,
            assumption,
            basis,
            propellant_modes=propellant_modes,
            vehicle_modes_count=vehicle_modes_count,
        )
        return _modes_from_model(model, system, "rigid" if assumption == "rigid" else method, settings)
    if propellant_modes is None:
        propellant_modes = DEFAULT_PROPELLANT_MODES["free-free"]
    comps = component_modes(system, assumption, propellant_modes, vehicle_modes_count)
    m, k, g, blocks = synthesis_matrices(system, comps, stress_constraint)
    settings.update(basis="free-free", propellant_modes=propellant_modes, vehicle_modes=comps.vehicle.n_modes)
    if method == "primal":
        omega, z = _solve_primal(m, k, g)
    else:
        if eta is None:
            component = np.concatenate([*comps.propellant_omega, comps.vehicle.omega])
            eta = float(np.min(component[component > 0.0]) ** 2)
        if not np.isfinite(eta) or eta <= 0.0:
            raise InputError("eta", f"the frequency shift must be > 0 (eq 3-53); got {eta!r}")
        settings["eta"] = eta
        omega, z = _solve_lagrange(m, k, g, system.propellant.outer_radius, eta)
    if stress_constraint:
        # The λ2 row carries ω² (eq 3-49): at ω = 0 it is void, so the rigid roll survives it.
        omega, z = _prepend_rigid_roll(comps, omega, z)
    return _modes_from_coordinates(system, comps, assumption, method, omega, z, blocks, settings, m)


def _prepend_rigid_roll(
    comps: ComponentModes, omega: np.ndarray, z: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Add the rigid roll (ω = 0: every slice and the vehicle turn together) in front of the modes."""
    rigid = np.zeros(z.shape[1])
    offset = 0
    for modes in comps.propellant:
        rigid[offset] = 1.0  # q_0 of the rigid rotation: every slice turns with the vehicle
        offset += modes.n_modes
    rigid[offset] = 1.0  # c_0: vehicle rigid roll (ζ_0 = 1)
    return np.concatenate([[0.0], omega]), np.vstack([rigid, z])


def fe_reference(
    system: PropellantVehicle,
    *,
    n_elements: int = 60,
    degree: int = 3,
    stress_constraint: bool = False,
) -> SystemModes:
    """Untruncated reference: radial FE slices assembled into the lumped vehicle (elastic assumption).

    Degrees of freedom: the vehicle station rotations and each slice's nodal deflections, except the
    attachment node, whose deflection is r_a θ(station) (the bond), so the constraint holds exactly.
    Each slice mesh is graded towards the bore when the bond is at Ri (see :func:`radial_mesh`).
    """
    vehicle = system.vehicle
    n_st = len(vehicle.stations)
    meshes = [
        radial_mesh(s, n_elements, degree, 0.5 if system.attachment_radius == "inner" else 0.0)
        for s in system.slices
    ]
    sizes = [mesh.nodes.size for mesh in meshes]
    n_full = n_st + sum(sizes)
    big_m = np.zeros((n_full, n_full))
    big_k = np.zeros_like(big_m)
    big_m[:n_st, :n_st] = vehicle.mass_matrix()
    big_k[:n_st, :n_st] = vehicle.stiffness_matrix()
    # Transformation T: reduced DOFs -> full DOFs. Reduced = vehicle rotations + free slice nodes.
    t_rows = []
    offset = n_st
    index = vehicle.index
    for att, mesh in zip(system.attachments, meshes, strict=True):
        span = slice(offset, offset + mesh.nodes.size)
        big_m[span, span] = mesh.mass
        big_k[span, span] = mesh.stiffness
        attach_node = 0 if system.attachment_radius == "inner" else mesh.nodes.size - 1
        t_rows.append((offset + attach_node, index[att.station], mesh.nodes[attach_node]))
        offset += mesh.nodes.size
    bonded = {row for row, _, _ in t_rows}
    free_nodes = [i for i in range(n_st, n_full) if i not in bonded]
    t = np.zeros((n_full, n_st + len(free_nodes)))
    t[np.arange(n_st), np.arange(n_st)] = 1.0
    for j, i in enumerate(free_nodes):
        t[i, n_st + j] = 1.0
    for row, station, radius in t_rows:
        t[row, station] = radius
    if stress_constraint:
        keep = [j for j in range(t.shape[1]) if j not in {index[a.station] for a in system.attachments}]
        t = t[:, keep]
    kr, mr = t.T @ big_k @ t, t.T @ big_m @ t
    omega2, y = linalg.eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
    full = (t @ y).T
    if stress_constraint:
        full = np.vstack([np.concatenate([np.ones(n_st)] + [mesh.nodes for mesh in meshes]), full])
        omega2 = np.concatenate([[0.0], omega2])
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    vehicle_shapes = full[:, :n_st]
    factor = _normalize(vehicle_shapes, np.einsum("ij,jk,ik->i", full, big_m, full))
    full = full * factor[:, None]
    starts = np.cumsum([n_st, *sizes])

    def deflection(r: np.ndarray, k: int) -> np.ndarray:
        nodal = full[:, starts[k] : starts[k] + sizes[k]]
        return np.array([np.interp(np.atleast_1d(r), meshes[k].nodes, row) for row in nodal])

    settings = {"method": "fe", "elements": n_elements, "degree": degree}
    return SystemModes("elastic", "fe", omega, full[:, :n_st], deflection, system, settings)
