"""The coupled propellant–vehicle model in component coordinates, for each basis and assumption.

Coordinates z = [vehicle coordinates c; the modal coordinates of each slice]. The station rotations are
θ = T_v c, with T_v the identity (all stations, the default: the lumped vehicle itself) or the lowest
free-free vehicle modes (``vehicle_modes_count``).

* **fixed-interface** (Craig–Bampton, the default): a slice bonded at radius a deflects as
  ρ(r) = r θ_s + Σ a_n p_n(r): its rigid rotation with the bond face (the static constraint mode: it
  carries no strain) plus the exact shear modes with the bonded face pinned and the other face free
  (free-pinned for a case bond, pinned-free for a bore bond). The bond holds by construction; the slice
  adds its polar inertia J_p to its station and the mass couplings L_n = 2π l δ ∫ r² p_n dr between θ_s
  and a_n (kinetic energy ½ J_p θ̇_s² + θ̇_s Σ L_n ȧ_n + ½ Σ M_n ȧ_n²); strain energy ½ Σ M_n ω_n² a_n².
  The vehicle modes, where truncated, are those of the vehicle with the propellant's rigid inertia.
* **free-free** (the report, ch. III): each slice in its free-free shear modes q_n = a_n / R0 (generalized
  inertia M_Fn R0², eq 3-49), the bond a constraint G z = 0 (eqs 3-24, 3-25, 3-46). Vehicle modes, where
  truncated, are the bare vehicle's.
* **rigid**: no propellant coordinates; each slice's J_p lumped at its station.
* **continuum** (``coupling_model = "continuum"``, :mod:`modal_model.grain`): the grain as one
  axisymmetric body bonded along the case, in Craig–Bampton coordinates: the station rotations of the
  attachment stations (its constraint modes carry the grain's inertia and its static station-to-station
  stiffness, which is no longer zero: the case twists along the bond) plus fixed-interface modes with one
  residual vector per station. Per-station bond torques come from the vehicle side of the equilibrium.

The viscoelastic assumption (eq 2-39) gives each propellant mode its own viscoelastic frequency, in
either basis. Damping (:mod:`modal_model.damping`): the vehicle's as one physical matrix on the stations,
the propellant's per mode.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from .damping import UNDAMPED, Damping, propellant_modal_damping, vehicle_damping_matrix
from .errors import InputError
from .fixed_interface import FixedInterfaceModes, fixed_interface_modes
from .grain import RADIAL_ELEMENTS, GrainReduction, craig_bampton, grain_mesh, tributary_lengths
from .propellant import HollowCylinder, ShearModes, bond_radius, check_modes, free_radius, shear_modes
from .system import (
    DEFAULT_GRAIN_MODES,
    DEFAULT_PROPELLANT_MODES,
    Assumption,
    Basis,
    PropellantVehicle,
    check_basis,
)
from .vehicle import TorsionVehicle, vehicle_modes
from .viscoelastic import viscoelastic_frequency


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


@dataclass(frozen=True, eq=False)
class CoupledModel:
    """M z̈ + C ż + K z = forces, subject to G z = 0 (result object).

    Attributes
    ----------
    assumption, basis : str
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
        The continuum grain's reduction, and `grain_field` (n_dofs, n): its rotation ψ = grain_field @ z
        at every FE degree of freedom (for fields along the grain; the mesh stays here).
    settings : dict
        What produced it (basis, numbers of modes).
    """

    assumption: str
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
    grain_field: np.ndarray | None = field(default=None, repr=False)

    @property
    def size(self) -> int:
        return int(self.mass.shape[0])

    @property
    def propellant_momentum(self) -> np.ndarray:
        """Row H · ż of the whole propellant's angular momentum."""
        return self.momentum if self.momentum is not None else sum(s.momentum for s in self.slices)


def vehicle_coordinates(vehicle: TorsionVehicle, count: int | None) -> np.ndarray:
    """T_v (n_stations, n_v): the identity for all stations, else the lowest `count` free-free modes."""
    n = len(vehicle.stations)
    if count is None:
        return np.eye(n)
    return vehicle_modes(vehicle, count).shapes.T  # validates count


def _place(rows: int, columns: int, offset: int, block: np.ndarray) -> np.ndarray:
    """A (rows, columns) zero matrix with `block` in the columns offset..offset + block.shape[1]."""
    out = np.zeros((rows, columns))
    out[:, offset : offset + block.shape[1]] = block
    return out


def _component_frequencies(
    system: PropellantVehicle, assumption: Assumption, modes: ShearModes | FixedInterfaceModes
) -> np.ndarray:
    """The frequencies whose squares give each mode's stiffness: elastic (G0), eq 2-39, or relaxed (G∞)."""
    if assumption == "prony":
        return modes.omega * np.sqrt(system.prony.long_term_modulus / system.propellant.shear_modulus)
    if assumption == "viscoelastic":
        return viscoelastic_frequency(modes.omega, system.propellant.shear_modulus, system.viscoelastic)
    return modes.omega


def _propellant_damping(
    system: PropellantVehicle, assumption: Assumption, damping: Damping, modes, omega, share
) -> np.ndarray:
    # prony: damped by the material's own loss, so the [damping] propellant settings do not apply.
    if assumption == "prony":
        return np.zeros(modes.n_modes)
    return propellant_modal_damping(
        damping,
        modes,
        omega,
        system.propellant.shear_modulus,
        system.viscoelastic,
        assumption == "viscoelastic",
        share,
    )


def _relaxation(
    system: PropellantVehicle, assumption: Assumption, elastic_stiffness: np.ndarray
) -> tuple[tuple[float, np.ndarray], ...]:
    """Maxwell branches of the prony assumption: k_j g_i / G0 on each propellant coordinate (correspondence
    principle: a homogeneous propellant's stiffness in any fixed shapes scales with its modulus)."""
    if assumption != "prony":
        return ()
    g0 = system.propellant.shear_modulus
    series = system.prony
    return tuple(
        (tau, elastic_stiffness * g / g0) for g, tau in zip(series.moduli, series.times, strict=True)
    )


def _fixed_interface(
    system: PropellantVehicle,
    assumption: Assumption,
    damping: Damping,
    n_modes: int,
    count: int | None,
    residual: bool = True,
) -> CoupledModel:
    if damping.propellant == "coefficients":
        raise InputError(
            "damping.propellant",
            "'coefficients' are the report's k_n of its free-free modes (eq 3-23); use basis = 'free-free' "
            "or another propellant damping",
        )
    bond = system.attachment_radius
    index = system.vehicle.index
    loaded = system.rigid_vehicle()
    t_v = vehicle_coordinates(loaded, count)
    n_v = t_v.shape[1]
    slices = system.slices
    modes = [fixed_interface_modes(s, bond, n_modes, residual=residual) for s in slices]
    starts = np.cumsum([n_v] + [m.n_modes for m in modes])
    n = int(starts[-1])
    mass = np.zeros((n, n))
    stiffness = np.zeros((n, n))
    prop_damping = np.zeros(n)
    elastic = np.zeros(n)  # propellant stiffness at G0 per coordinate
    mass[:n_v, :n_v] = t_v.T @ loaded.mass_matrix() @ t_v
    stiffness[:n_v, :n_v] = t_v.T @ loaded.stiffness_matrix() @ t_v
    vehicle = _place(len(loaded.stations), n, 0, t_v)
    out = []
    for k, (att, s, m) in enumerate(zip(system.attachments, slices, modes, strict=True)):
        block = slice(int(starts[k]), int(starts[k + 1]))
        omega = _component_frequencies(system, assumption, m)
        theta = vehicle[index[att.station]]
        mass[block, block] = np.diag(m.generalized_mass)
        stiffness[block, block] = np.diag(m.generalized_mass * omega**2)
        elastic[block] = m.generalized_stiffness
        coupling = np.outer(theta[:n_v], m.rigid_coupling)
        mass[:n_v, block] = coupling
        mass[block, :n_v] = coupling.T
        prop_damping[block] = m.generalized_mass * _propellant_damping(
            system, assumption, damping, m, omega, att.share
        )
        r_f = free_radius(s, bond)
        twist = np.zeros(n)
        twist[block] = m.shape(np.array([r_f]))[:, 0] / r_f  # p_n vanishes at the bond
        momentum = s.polar_inertia * theta
        momentum[block] += m.rigid_coupling

        def deflection(r, theta=theta, block=block, m=m):
            r = np.atleast_1d(np.asarray(r, dtype=float))
            rows = r[:, None] * theta[None, :]
            rows[:, block] += m.shape(r).T
            return rows

        out.append(BondedSlice(att.station, s, bond, twist, momentum, deflection, m))
    c = vehicle.T @ vehicle_damping_matrix(system.vehicle, damping) @ vehicle + np.diag(prop_damping)
    settings = {
        "basis": "fixed-interface",
        "propellant_modes": n_modes,
        "residual_vector": residual,
        "vehicle_modes": n_v,
    }
    return CoupledModel(
        assumption,
        "fixed-interface",
        mass,
        stiffness,
        c,
        np.zeros((0, n)),
        vehicle,
        tuple(out),
        _relaxation(system, assumption, elastic),
        settings,
    )


def _free_free(
    system: PropellantVehicle,
    assumption: Assumption,
    damping: Damping,
    n_modes: int,
    count: int | None,
) -> CoupledModel:
    bond = system.attachment_radius
    index = system.vehicle.index
    t_v = vehicle_coordinates(system.vehicle, count)
    n_v = t_v.shape[1]
    slices = system.slices
    modes = [shear_modes(s, n_modes, "free-free") for s in slices]
    n = n_v + n_modes * len(slices)
    mass = np.zeros((n, n))
    stiffness = np.zeros((n, n))
    prop_damping = np.zeros(n)
    elastic = np.zeros(n)
    mass[:n_v, :n_v] = t_v.T @ system.vehicle.mass_matrix() @ t_v
    stiffness[:n_v, :n_v] = t_v.T @ system.vehicle.stiffness_matrix() @ t_v
    vehicle = _place(len(system.vehicle.stations), n, 0, t_v)
    constraint = np.zeros((len(slices), n))
    r_0 = system.propellant.outer_radius
    a = system.radius
    out = []
    for k, (att, s, m) in enumerate(zip(system.attachments, slices, modes, strict=True)):
        block = slice(n_v + k * n_modes, n_v + (k + 1) * n_modes)
        omega = _component_frequencies(system, assumption, m)
        theta = vehicle[index[att.station]]
        inertia = m.generalized_inertia  # q_n = a_n / R0
        mass[block, block] = np.diag(inertia)
        stiffness[block, block] = np.diag(inertia * omega**2)
        elastic[block] = inertia * m.omega**2
        prop_damping[block] = inertia * _propellant_damping(system, assumption, damping, m, omega, att.share)
        # The bond (eq 3-46): Σ q_n (R0 / a) p_n(a) − θ_s = 0.
        constraint[k, block] = (r_0 / a) * m.shape(np.array([a]))[:, 0]
        constraint[k] -= theta
        r_f = free_radius(s, bond)
        faces = m.shape(np.array([r_f, a]))
        twist = np.zeros(n)
        twist[block] = r_0 * (faces[:, 0] / r_f - faces[:, 1] / a)
        # H = J_p q̇_0: by orthogonality with p_0 = r / R0 (eq B-8) only the rigid rotation carries momentum.
        momentum = np.zeros(n)
        momentum[block.start] = s.polar_inertia

        def deflection(r, block=block, m=m):
            r = np.atleast_1d(np.asarray(r, dtype=float))
            rows = np.zeros((r.size, n))
            rows[:, block] = r_0 * m.shape(r).T  # ρ = R0 Σ q_n p_n (eq 3-55)
            return rows

        out.append(BondedSlice(att.station, s, bond, twist, momentum, deflection, m))
    c = vehicle.T @ vehicle_damping_matrix(system.vehicle, damping) @ vehicle + np.diag(prop_damping)
    settings = {"basis": "free-free", "propellant_modes": n_modes, "vehicle_modes": n_v}
    return CoupledModel(
        assumption,
        "free-free",
        mass,
        stiffness,
        c,
        constraint,
        vehicle,
        tuple(out),
        _relaxation(system, assumption, elastic),
        settings,
    )


def grain_reduction(
    system: PropellantVehicle, n_modes: int, radial_elements: int = RADIAL_ELEMENTS
) -> GrainReduction:
    """The system's grain meshed and reduced to its attachment stations (cached: the FE is the cost)."""
    stations = tuple(a.station for a in system.attachments)
    x = tuple(system.grain_station_x().tolist())
    return _reduction(system.grain(), stations, x, n_modes, radial_elements)


@functools.lru_cache(maxsize=8)
def _reduction(grain, stations: tuple[str, ...], station_x: tuple[float, ...], n_modes: int, radial: int):
    x = np.array(station_x)
    return craig_bampton(grain_mesh(grain, radial_elements=radial, breaks=x), stations, x, n_modes)


def _grain_damping(
    system: PropellantVehicle, assumption: Assumption, damping: Damping, red, omega
) -> np.ndarray:
    """The continuum grain's damping in its Craig–Bampton coordinates (no damping for prony, whose loss is
    the material's): modal ratio on the fixed-interface modes; Kelvin–Voigt C = (η_v / G0) K everywhere,
    the constraint modes' deformation included."""
    n = red.n_stations + red.n_modes
    if assumption == "prony" or damping.propellant == "none":
        return np.zeros((n, n))
    if damping.propellant == "ratio":
        return np.diag(np.concatenate([np.zeros(red.n_stations), 2.0 * damping.propellant_ratio * omega]))
    if damping.propellant == "kelvin-voigt":
        return red.stiffness * damping.propellant_viscosity / system.propellant.shear_modulus
    raise InputError(
        "damping.propellant",
        f"{damping.propellant!r} damping is defined per slice mode; the continuum grain takes 'ratio', "
        "'kelvin-voigt' or 'none'",
    )


def _vehicle_rows(system: PropellantVehicle, vehicle: np.ndarray, damping: Damping) -> tuple[np.ndarray, ...]:
    """Vᵀ M, Vᵀ C, Vᵀ K of the bare vehicle (coordinates × stations): the model's vehicle matrices are these
    times V, and a station's column is its inertia, damping and spring row in the model's coordinates."""
    bare = system.vehicle
    return tuple(
        vehicle.T @ matrix
        for matrix in (bare.mass_matrix(), vehicle_damping_matrix(bare, damping), bare.stiffness_matrix())
    )


def _grain_bonds(
    system: PropellantVehicle, red: GrainReduction, field: np.ndarray, rows: tuple, deformable: bool
) -> tuple[BondedSlice, ...]:
    """One bond per attachment station of the continuum grain, ψ = field @ z at the FE dofs: the twist of
    the bore against the bonded face at the station's x (zero for a grain rigid in shear), u_θ = r ψ there,
    and the bond torque from the vehicle's equilibrium at the station (`rows`: :func:`_vehicle_rows`)."""
    fe, grain, index = red.fe, system.grain(), system.vehicle.index
    lengths = tributary_lengths(grain, red.station_x)
    out = []
    for k, station in enumerate(red.stations):
        j = index[station]
        x_s = float(np.clip(red.station_x[k], 0.0, grain.length))
        bore = float(grain.bore(x_s))
        twist = field[fe.at(x_s, bore)] - field[fe.at(x_s, grain.outer_radius)]
        if not deformable:
            twist = np.zeros_like(twist)
        equivalent = HollowCylinder(grain.outer_radius, bore, lengths[k], grain.density, grain.shear_modulus)

        def deflection(r, x_s=x_s):
            r = np.atleast_1d(np.asarray(r, dtype=float))
            return r[:, None] * np.array([field[fe.at(x_s, float(ri))] for ri in r])

        reaction = tuple(m[:, j] for m in rows)
        out.append(
            BondedSlice(
                station, equivalent, "outer", twist, np.zeros(field.shape[1]), deflection, red, reaction
            )
        )
    return tuple(out)


def _continuum(
    system: PropellantVehicle,
    assumption: Assumption,
    damping: Damping,
    n_modes: int,
    count: int | None,
    radial_elements: int,
) -> CoupledModel:
    red = grain_reduction(system, n_modes, radial_elements)
    index = system.vehicle.index
    t_v = vehicle_coordinates(system.rigid_vehicle(), count)
    n_v, n_s = t_v.shape[1], red.n_stations
    n = n_v + red.n_modes
    vehicle = _place(len(system.vehicle.stations), n, 0, t_v)
    # q (the reduction's coordinates) = Q z: the stations' rotations from the vehicle coordinates, then η.
    q = np.zeros((n_s + red.n_modes, n))
    q[:n_s] = vehicle[[index[s] for s in red.stations]]
    q[n_s:, n_v:] = np.eye(red.n_modes)
    if assumption == "viscoelastic":  # eq 2-39 per fixed-interface mode; the static block at G0
        omega = viscoelastic_frequency(red.omega, system.propellant.shear_modulus, system.viscoelastic)
    else:
        omega = red.omega
    scale = system.prony.long_term_modulus / system.propellant.shear_modulus if assumption == "prony" else 1.0
    grain_k = red.stiffness.copy()
    grain_k[n_s:, n_s:] = np.diag(omega**2) * scale
    grain_k[:n_s, :n_s] *= scale
    rows = _vehicle_rows(system, vehicle, damping)
    mass = rows[0] @ vehicle + q.T @ red.mass @ q
    stiffness = rows[2] @ vehicle + q.T @ grain_k @ q
    c = rows[1] @ vehicle + q.T @ _grain_damping(system, assumption, damping, red, omega) @ q
    relaxation = ()
    if assumption == "prony":
        elastic = q.T @ red.stiffness @ q  # at G0: each branch adds its share g_i / G0 of it
        g0, series = system.propellant.shear_modulus, system.prony
        relaxation = tuple(
            (tau, elastic * g / g0) for g, tau in zip(series.moduli, series.times, strict=True)
        )
    field = red.basis @ q
    momentum = np.asarray(red.fe.mass.sum(axis=0)).ravel() @ field  # ∫ δ r² ψ̇ dV
    settings = {
        "basis": "fixed-interface",
        "coupling_model": "continuum",
        "grain_modes": red.n_modes,
        "grain_dofs": red.fe.n_dofs,
        "vehicle_modes": n_v,
    }
    bonds = _grain_bonds(system, red, field, rows, deformable=True)
    return CoupledModel(
        assumption, "fixed-interface", mass, stiffness, c, np.zeros((0, n)), vehicle, bonds, relaxation,
        settings, momentum, red, field,
    )  # fmt: skip


def _rigid_continuum(
    system: PropellantVehicle, damping: Damping, count: int | None, radial_elements: int
) -> CoupledModel:
    """The continuum grain rigid in shear (G → ∞): bonded along the case, it turns all its attachment
    stations together (a constraint G z = 0) and adds its inertia through the constraint modes' mass, which
    a common rotation reduces to the grain's polar inertia. The limit of the elastic continuum (tested)."""
    red = grain_reduction(system, 0, radial_elements)
    t_v = vehicle_coordinates(system.rigid_vehicle(), count)
    n, n_s = t_v.shape[1], red.n_stations
    stations = t_v[[system.vehicle.index[s] for s in red.stations]]  # θ_s = rows · z
    m_ss = red.mass[:n_s, :n_s]
    rows = _vehicle_rows(system, t_v, damping)
    mass = rows[0] @ t_v + stations.T @ m_ss @ stations
    constraint = stations[1:] - stations[0]  # every attachment station turns with the first
    momentum = np.ones(n_s) @ m_ss @ stations
    field = red.basis[:, :n_s] @ stations
    settings = {
        "basis": "fixed-interface",
        "coupling_model": "continuum",
        "propellant_modes": 0,
        "vehicle_modes": n,
    }
    bonds = _grain_bonds(system, red, field, rows, deformable=False)
    return CoupledModel(
        "rigid", "fixed-interface", mass, rows[2] @ t_v, rows[1] @ t_v, constraint, t_v, bonds, (), settings,
        momentum, red, field,
    )  # fmt: skip


def _rigid(system: PropellantVehicle, damping: Damping, count: int | None, basis: Basis) -> CoupledModel:
    loaded = system.rigid_vehicle()
    index = system.vehicle.index
    t_v = vehicle_coordinates(loaded, count)
    n = t_v.shape[1]
    vehicle = t_v
    out = []
    for att, s in zip(system.attachments, system.slices, strict=True):
        theta = vehicle[index[att.station]]

        def deflection(r, theta=theta):
            return np.atleast_1d(np.asarray(r, dtype=float))[:, None] * theta[None, :]  # ρ = r θ

        out.append(
            BondedSlice(
                att.station, s, system.attachment_radius, np.zeros(n), s.polar_inertia * theta, deflection
            )
        )
    c = vehicle.T @ vehicle_damping_matrix(system.vehicle, damping) @ vehicle
    settings = {"basis": basis, "propellant_modes": 0, "vehicle_modes": n}
    return CoupledModel(
        "rigid",
        basis,
        t_v.T @ loaded.mass_matrix() @ t_v,
        t_v.T @ loaded.stiffness_matrix() @ t_v,
        c,
        np.zeros((0, n)),
        vehicle,
        tuple(out),
        (),
        settings,
    )


def assemble(
    system: PropellantVehicle,
    assumption: Assumption,
    basis: Basis = "fixed-interface",
    *,
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
    damping: Damping | None = None,
    residual: bool = True,
    grain_radial_elements: int = RADIAL_ELEMENTS,
) -> CoupledModel:
    """The coupled model of `system` for one assumption in one basis.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : {"elastic", "viscoelastic", "prony", "rigid"}
        prony: the modal stiffnesses at G∞ plus one Maxwell branch per term on every propellant coordinate
        (:attr:`CoupledModel.relaxation`); the [damping] propellant settings do not apply to it.
    basis : {"fixed-interface", "free-free"}
        The propellant's component basis (the rigid assumption has none: the basis is only recorded).
    propellant_modes : int, optional
        Shear modes per slice (default :data:`modal_model.system.DEFAULT_PROPELLANT_MODES` of the basis).
    vehicle_modes_count : int, optional
        Vehicle coordinates: default all stations (the lumped vehicle exactly), else its lowest modes.
    damping : Damping, optional
        Default: undamped.
    residual : bool
        Fixed-interface basis: add each slice's residual inertia vector (default; False gives the plain
        Craig–Bampton basis, for the convergence study).
    grain_radial_elements : int
        The continuum grain's mesh: elements across the wall (the mesh-convergence study).

    Returns
    -------
    CoupledModel
    """

    assumption = system.check_assumption(assumption)
    basis = check_basis(basis)
    damping = UNDAMPED if damping is None else damping
    if assumption == "rigid" and system.coupling_model == "continuum":
        return _rigid_continuum(system, damping, vehicle_modes_count, grain_radial_elements)
    if assumption == "rigid":
        return _rigid(system, damping, vehicle_modes_count, basis)
    if system.coupling_model == "continuum":
        n_modes = check_modes(DEFAULT_GRAIN_MODES if propellant_modes is None else propellant_modes)
        return _continuum(system, assumption, damping, n_modes, vehicle_modes_count, grain_radial_elements)
    n_modes = check_modes(DEFAULT_PROPELLANT_MODES[basis] if propellant_modes is None else propellant_modes)
    if basis == "fixed-interface":
        return _fixed_interface(system, assumption, damping, n_modes, vehicle_modes_count, residual)
    return _free_free(system, assumption, damping, n_modes, vehicle_modes_count)


def undamped_modes(model) -> tuple[np.ndarray, np.ndarray]:
    """System frequencies ω [rad/s] (ascending) and mode shapes z (rows), mass-normalized in z.

    `model` is anything with ``mass``, ``stiffness`` and ``constraint`` (a :class:`CoupledModel`, a
    state-space model's second-order form). The bond, where it is a constraint, is eliminated with an
    orthonormal null-space basis (the primal form); then ``eigh(K, M)``.
    """
    if model.constraint.shape[0]:
        basis = linalg.null_space(model.constraint)
    else:
        basis = np.eye(model.mass.shape[0])
    km = basis.T @ model.stiffness @ basis
    mm = basis.T @ model.mass @ basis
    omega2, y = linalg.eigh(0.5 * (km + km.T), 0.5 * (mm + mm.T))
    omega2[0] = 0.0  # the one rigid roll of the connected free-free system (round-off otherwise)
    return np.sqrt(np.clip(omega2, 0.0, None)), (basis @ y).T
