"""Propellant–vehicle system modes (report ch. III, eqs 3-24..3-56), in either basis, and the FE reference.

Every basis is built once, in :mod:`modal_model.coupled.assembly`; here the coupled model is solved for its
undamped modes. In the report's free-free synthesis (z = [c; q], the bare vehicle's modal coordinates and
each slice's q_n = a_n / R0 with generalized inertia I_Fn = M_Fn R0², eq 3-49; kinetic and strain energies
diagonal, eqs 3-40, 3-41), each slice is bonded to its vehicle station at the attachment radius r_a (R0 for
the vehicle, Ri for the disc-shaft rig) by the displacement condition (eqs 3-24, 3-25, 3-46)

    Σ_n q_n (R0 / r_a) p_n(r_a) − Σ_i c_i ζ_i(s) = 0,

the only independent constraint. Two solutions that must agree:

* ``primal``: the constraint eliminated with an orthonormal null-space basis, then ``eigh`` (what the
  state-space model uses);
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

from ..errors import InputError
from ..grain.radial_fe import radial_mesh
from .assembly import CoupledModel, assemble, undamped_modes
from .system import DEFAULT_BASIS, Basis, PropellantVehicle, check_basis

Method = Literal["primal", "lagrange", "fe"]
METHODS: tuple[str, ...] = get_args(Method)


class StressConstraintWarning(UserWarning):
    """The report's stress-continuity condition (λ2) is in use: it pins the vehicle at the attachment."""


@dataclass(frozen=True, eq=False, kw_only=True)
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
    damping_ratio : numpy.ndarray or None
        Damped modes (:func:`modal_model.coupled.poles.complex_modes`): each one's damping ratio, ω then being
        the natural frequency |λ|; None for undamped modes.
    """

    assumption: str
    method: str
    omega: np.ndarray
    vehicle_shapes: np.ndarray
    propellant_deflection: Callable[[np.ndarray, int], np.ndarray] = field(repr=False)
    system: PropellantVehicle = field(repr=False)
    settings: dict = field(default_factory=dict)
    damping_ratio: np.ndarray | None = None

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


def _modal_vehicle(model: CoupledModel) -> np.ndarray:
    """T with z = T z′, z′ = [the vehicle's own modes; q]: the report's component coordinates, in which the
    free-free model's mass and stiffness are diagonal (its vehicle block may be in station coordinates)."""
    n_v = model.settings["vehicle_modes"]
    block = model.stiffness[:n_v, :n_v]
    t = np.eye(model.size)
    if np.count_nonzero(block - np.diag(np.diag(block))):  # station coordinates: to the vehicle's modes
        _, phi = linalg.eigh(block, model.mass[:n_v, :n_v])
        t[:n_v, :n_v] = phi
    return t


def _solve_lagrange(model: CoupledModel, r_0: float, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """Eqs 3-48..3-54: [M] x = (1/ω²) [N] x with the shift λ' = 1/(η + ω²), H = (N + ηM)^-1 M, on the
    free-free model's component matrices (diagonal in the vehicle's modes) and its bond rows."""
    t = _modal_vehicle(model)
    m, k, g = np.diag(t.T @ model.mass @ t), np.diag(t.T @ model.stiffness @ t), model.constraint @ t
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
    return np.sqrt(np.clip(omega2[ascending], 0.0, None)), vectors[ascending] @ t.T


def _modes(
    model: CoupledModel,
    system: PropellantVehicle,
    method: str,
    omega: np.ndarray,
    z: np.ndarray,
    settings: dict,
) -> SystemModes:
    """SystemModes from modes z (rows) of an assembled model, normalized (unit generalized inertia)."""
    vehicle_shapes = z @ model.vehicle.T
    factor = _normalize(vehicle_shapes, np.einsum("ij,jk,ik->i", z, model.mass, z))
    z = z * factor[:, None]

    def deflection(r: np.ndarray, k: int) -> np.ndarray:
        return z @ model.slices[k].deflection(r).T

    return SystemModes(
        assumption=model.assumption,
        method=method,
        omega=omega,
        vehicle_shapes=vehicle_shapes * factor[:, None],
        propellant_deflection=deflection,
        system=system,
        settings=settings | model.settings,
    )


def _rigid_roll(model: CoupledModel) -> np.ndarray:
    """The rigid roll of a free-free model (every slice and the vehicle turn together), in its z."""
    rigid = np.zeros(model.size)
    n_v = model.settings["vehicle_modes"]
    rigid[:n_v] = np.linalg.lstsq(model.vehicle[:, :n_v], np.ones(model.vehicle.shape[0]), rcond=None)[0]
    for s in model.slices:
        rigid[s.momentum.argmax()] = 1.0  # q_0 of each slice's rigid rotation
    return rigid


def couple(
    system: PropellantVehicle,
    assumption: str = "elastic",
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
    """Undamped system modes of the propellant–vehicle system for one propellant law.

    Long because it checks the method against the law and the basis, then runs one of the three methods
    (primal, Lagrange, FE), whose results share one record.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : str
        A propellant law without loss of its own (``elastic``, ``viscoelastic``: shear modes at the law's
        frequencies, same shapes; ``rigid``: the propellant's inertia lumped at its stations). A lossy law
        (prony) has damped poles instead (:mod:`modal_model.coupled.poles`).
    basis : {"fixed-interface", "free-free"}
        The propellant's component modes (:mod:`modal_model.coupled.assembly`): fixed-interface
        (Craig–Bampton, the default, converges fast) or the report's free-free synthesis (ch. III).
    method : {"primal", "lagrange", "fe"}
        Null-space elimination of the free-free bond (for the fixed-interface basis: the direct solve, it
        has no constraint); the report's Lagrange multipliers with frequency shift (free-free only); or the
        radial FE propellant assembled into the lumped vehicle with no modal truncation (elastic only,
        any basis).
    propellant_modes : int, optional
        Shear modes per slice (default by basis: :data:`modal_model.coupled.system.DEFAULT_PROPELLANT_MODES`;
        the report used 9 free-free modes, the rigid rotation included).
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
    law = system.law(assumption)
    basis = check_basis(basis)
    if method not in METHODS:
        raise InputError("method", f"unknown method {method!r}; allowed: {', '.join(METHODS)}")
    if law.own_loss:
        raise InputError(
            "assumption",
            f"{law.name} damps itself: its system has damped poles, not undamped modes "
            "(modal_model.coupled.poles)",
        )
    if method == "lagrange" and basis == "fixed-interface":
        raise InputError(
            "method",
            "lagrange is the report's multiplier form of the free-free synthesis; use basis free-free",
        )
    if stress_constraint and basis == "fixed-interface" and method != "fe":
        raise InputError(
            "stress-constraint",
            "the report's stress multiplier belongs to the free-free synthesis; use basis free-free",
        )
    if method == "fe" and law.name != "elastic":
        raise InputError(
            "method",
            "fe is a reference for the elastic propellant only (another law's modulus is not G0 at every "
            f"frequency; {law.name} has no radial FE counterpart)",
        )
    if stress_constraint:
        warnings.warn(
            "the stress-continuity multiplier (eqs 3-26..3-32) is not an independent condition for free-free "
            "propellant modes; kept, it pins the vehicle at the attachment station",
            StressConstraintWarning,
            stacklevel=2,
        )
    settings: dict = {"method": method}
    if method == "fe":
        return fe_reference(
            system, n_elements=fe_elements, degree=fe_degree, stress_constraint=stress_constraint
        )
    model = assemble(
        system,
        assumption,
        basis,
        propellant_modes=propellant_modes,
        vehicle_modes_count=vehicle_modes_count,
        stress_constraint=stress_constraint and law.deformable,
    )
    if method == "lagrange" and law.deformable:
        if eta is None:
            t = _modal_vehicle(model)
            component = np.sqrt(np.abs(np.diag(t.T @ model.stiffness @ t)) / np.diag(t.T @ model.mass @ t))
            eta = float(np.min(component[component > 1e-6 * component.max()]) ** 2)  # not the rigid roll
        if not np.isfinite(eta) or eta <= 0.0:
            raise InputError("eta", f"the frequency shift must be > 0 (eq 3-53); got {eta!r}")
        settings["eta"] = eta
        omega, z = _solve_lagrange(model, system.propellant.outer_radius, eta)
    else:
        omega, z = undamped_modes(model, rigid_roll=not stress_constraint)
    if stress_constraint and law.deformable:
        # The λ2 row carries ω² (eq 3-49): at ω = 0 it is void, so the rigid roll survives it.
        omega, z = np.concatenate([[0.0], omega]), np.vstack([_rigid_roll(model), z])
    return _modes(model, system, "rigid" if not law.deformable else method, omega, z, settings)


def fe_reference(
    system: PropellantVehicle,
    *,
    n_elements: int = 60,
    degree: int = 3,
    stress_constraint: bool = False,
) -> SystemModes:
    """Untruncated reference: radial FE slices assembled into the lumped vehicle (elastic propellant).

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

    return SystemModes(
        assumption="elastic",
        method="fe",
        omega=omega,
        vehicle_shapes=full[:, :n_st],
        propellant_deflection=deflection,
        system=system,
        settings={"method": "fe", "elements": n_elements, "degree": degree},
    )
