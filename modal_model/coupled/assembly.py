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
* **free-free** (the report, ch. III): the vehicle coordinates c (its stations, or the bare vehicle's
  lowest modes where truncated) and each slice in its free-free shear modes q_n = a_n / R0 (generalized
  inertia M_Fn R0², eq 3-49), the bond a constraint G z = 0 (eqs 3-24, 3-25, 3-46). The one
  construction of the report's synthesis: its primal and Lagrange solutions
  (:mod:`modal_model.coupled.coupling`) and the state space all take it from here.
* **rigid**: no propellant coordinates; each slice's J_p lumped at its station.
* **continuum** (``coupling_model = "continuum"``, :mod:`modal_model.grain.continuum`): the grain as one
  axisymmetric body bonded along the case, in Craig–Bampton coordinates: the station rotations of the
  attachment stations (its constraint modes carry the grain's inertia and its static station-to-station
  stiffness, which is no longer zero: the case twists along the bond) plus fixed-interface modes with one
  residual vector per station. Per-station bond torques come from the vehicle side of the equilibrium.

The propellant law (:mod:`modal_model.propellant.laws`) enters through each mode's stiffness, the static
block's modulus and its Maxwell branches (the quasi-elastic law, eq 2-39, gives each mode its own frequency,
in either basis). Damping (:mod:`modal_model.coupled.damping`): the vehicle's as one physical matrix on the
stations, the propellant's per mode or as a matrix on the grain.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from ..errors import InputError
from ..grain.continuum import RADIAL_ELEMENTS, GrainReduction, craig_bampton, grain_mesh, tributary_lengths
from ..grain.fixed_interface import FixedInterfaceModes, fixed_interface_modes
from ..grain.solid import SolidGrain, solid_mesh
from ..propellant.laws import PropellantLaw
from ..propellant.shear_modes import (
    HollowCylinder,
    ShearModes,
    bond_radius,
    check_modes,
    free_radius,
    shear_modes,
)
from ..vehicle import TorsionVehicle, vehicle_modes
from .damping import UNDAMPED, Damping, vehicle_damping_matrix
from .system import DEFAULT_GRAIN_MODES, DEFAULT_PROPELLANT_MODES, Basis, PropellantVehicle, check_basis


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
        The continuum grain's reduction, and `grain_field` (n_dofs, n): its rotation ψ = grain_field @ z
        at every FE degree of freedom (for fields along the grain; the mesh stays here).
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
    grain_field: np.ndarray | None = field(default=None, repr=False)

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


def _branches(
    system: PropellantVehicle, law: PropellantLaw, elastic_stiffness: np.ndarray
) -> tuple[tuple[float, np.ndarray], ...]:
    """The law's Maxwell branches on the model's propellant stiffness at G0 (a vector per coordinate or a
    matrix): each adds g_i / G0 of it (correspondence principle: a homogeneous propellant's stiffness in
    any fixed shapes scales with its modulus)."""
    g0 = system.propellant.shear_modulus
    return tuple((tau, elastic_stiffness * fraction) for tau, fraction in law.branches(g0))


def _slice_blocks(
    system: PropellantVehicle, law: PropellantLaw, damping: Damping, modes, share: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One slice's modal stiffness under the law, its damping per coordinate and its stiffness at G0,
    each per unit of the modes' generalized mass (multiply by it)."""
    g0 = system.propellant.shear_modulus
    omega = law.mode_frequencies(modes.omega, g0)
    per_mode = damping.for_law(law).per_mode(system, law, modes, omega, share)
    return omega**2, per_mode, modes.omega**2


def _fixed_interface(
    system: PropellantVehicle,
    law: PropellantLaw,
    damping: Damping,
    n_modes: int,
    count: int | None,
    residual: bool = True,
) -> CoupledModel:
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
        k_mode, c_mode, k_elastic = _slice_blocks(system, law, damping, m, att.share)
        theta = vehicle[index[att.station]]
        mass[block, block] = np.diag(m.generalized_mass)
        stiffness[block, block] = np.diag(m.generalized_mass * k_mode)
        elastic[block] = m.generalized_mass * k_elastic
        prop_damping[block] = m.generalized_mass * c_mode
        coupling = np.outer(theta[:n_v], m.rigid_coupling)
        mass[:n_v, block] = coupling
        mass[block, :n_v] = coupling.T
        r_f = free_radius(s, bond)
        twist = np.zeros(n)
        twist[block] = m.free_face / r_f  # p_n vanishes at the bond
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
        law=law,
        basis="fixed-interface",
        mass=mass,
        stiffness=stiffness,
        damping=c,
        constraint=np.zeros((0, n)),
        vehicle=vehicle,
        slices=tuple(out),
        relaxation=_branches(system, law, elastic),
        settings=settings,
    )


def _free_free(
    system: PropellantVehicle,
    law: PropellantLaw,
    damping: Damping,
    n_modes: int,
    count: int | None,
    stress_constraint: bool = False,
) -> CoupledModel:
    """The report's synthesis, z = [c (vehicle coordinates); q (each slice's free-free modes)]."""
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
        k_mode, c_mode, k_elastic = _slice_blocks(system, law, damping, m, att.share)
        theta = vehicle[index[att.station]]
        inertia = m.generalized_inertia  # q_n = a_n / R0
        mass[block, block] = np.diag(inertia)
        stiffness[block, block] = np.diag(inertia * k_mode)
        elastic[block] = inertia * k_elastic
        prop_damping[block] = inertia * c_mode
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
    if stress_constraint:
        # The report's λ2 (eqs 3-26..3-32): not independent; what is left of it pins the vehicle at the
        # attachment (modal_model.coupled.coupling says why). Kept only on request, to show its effect.
        constraint = np.vstack([constraint, *(vehicle[index[a.station]] for a in system.attachments)])
    c = vehicle.T @ vehicle_damping_matrix(system.vehicle, damping) @ vehicle + np.diag(prop_damping)
    settings = {"basis": "free-free", "propellant_modes": n_modes, "vehicle_modes": n_v}
    return CoupledModel(
        law=law,
        basis="free-free",
        mass=mass,
        stiffness=stiffness,
        damping=c,
        constraint=constraint,
        vehicle=vehicle,
        slices=tuple(out),
        relaxation=_branches(system, law, elastic),
        settings=settings,
    )


def grain_reduction(
    system: PropellantVehicle, n_modes: int, radial_elements: int = RADIAL_ELEMENTS
) -> GrainReduction:
    """The system's grain meshed and reduced to its attachment stations (cached: the FE is the cost)."""
    stations = tuple(a.station for a in system.attachments)
    x = tuple(system.grain_station_x().tolist())
    if system.coupling_model == "solid":
        settings = system.solid_settings()
        mesh = (settings.radial_elements, settings.angular_elements)
        return _reduction(system.grain(), stations, x, n_modes, mesh)
    return _reduction(system.grain(), stations, x, n_modes, radial_elements)


@functools.lru_cache(maxsize=8)
def _reduction(grain, stations: tuple[str, ...], station_x: tuple[float, ...], n_modes: int, mesh):
    x = np.array(station_x)
    if isinstance(grain, SolidGrain):
        radial, angular = mesh
        fe = solid_mesh(grain, radial_elements=radial, angular_elements=angular, breaks=x)
    else:
        fe = grain_mesh(grain, radial_elements=mesh, breaks=x)
    return craig_bampton(fe, stations, x, n_modes)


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
        twist = (fe.rotation_rows(x_s, "bore") - fe.rotation_rows(x_s, "bonded")) @ field
        if not deformable:
            twist = np.zeros_like(twist)
        equivalent = HollowCylinder(grain.outer_radius, bore, lengths[k], grain.density, grain.shear_modulus)

        def deflection(r, x_s=x_s):
            r = np.atleast_1d(np.asarray(r, dtype=float))
            return r[:, None] * np.array([fe.rotation_rows(x_s, float(ri)) @ field for ri in r])

        reaction = tuple(m[:, j] for m in rows)
        out.append(
            BondedSlice(
                station, equivalent, "outer", twist, np.zeros(field.shape[1]), deflection, red, reaction
            )
        )
    return tuple(out)


def _continuum(
    system: PropellantVehicle,
    law: PropellantLaw,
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
    g0 = system.propellant.shear_modulus
    omega = law.mode_frequencies(red.omega, g0)  # eq 2-39 per fixed-interface mode for the quasi-elastic law
    if system.coupling_model == "solid":  # the law scales the shear part; the bulk part stays
        grain_k = red.stiffness + (law.static_modulus(g0) / g0 - 1.0) * red.shear
    else:
        grain_k = red.stiffness.copy()
        grain_k[n_s:, n_s:] = np.diag(omega**2)
        grain_k[:n_s, :n_s] *= law.static_modulus(g0) / g0
    rows = _vehicle_rows(system, vehicle, damping)
    mass = rows[0] @ vehicle + q.T @ red.mass @ q
    stiffness = rows[2] @ vehicle + q.T @ grain_k @ q
    grain_c = damping.for_law(law).grain(system, red.stiffness, n_s, omega)
    c = rows[1] @ vehicle + q.T @ grain_c @ q
    field = red.basis @ q
    momentum = (red.fe.rigid_rotation() @ red.fe.mass) @ field  # the grain's angular momentum per ż
    settings = {
        "basis": "fixed-interface",
        "coupling_model": system.coupling_model,
        "grain_modes": red.n_modes,
        "grain_dofs": red.fe.n_dofs,
        "vehicle_modes": n_v,
    } | (
        {"solid": system.solid_settings().describe() | red.fe.settings}
        if system.coupling_model == "solid"
        else {}
    )
    return CoupledModel(
        law=law,
        basis="fixed-interface",
        mass=mass,
        stiffness=stiffness,
        damping=c,
        constraint=np.zeros((0, n)),
        vehicle=vehicle,
        slices=_grain_bonds(system, red, field, rows, deformable=True),
        relaxation=_branches(system, law, q.T @ red.shear @ q),
        settings=settings,
        momentum=momentum,
        grain=red,
        grain_field=field,
    )


def _rigid_continuum(
    system: PropellantVehicle, law: PropellantLaw, damping: Damping, count: int | None, radial_elements: int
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
    field = red.basis[:, :n_s] @ stations
    settings = {
        "basis": "fixed-interface",
        "coupling_model": system.coupling_model,
        "propellant_modes": 0,
        "vehicle_modes": n,
    }
    return CoupledModel(
        law=law,
        basis="fixed-interface",
        mass=rows[0] @ t_v + stations.T @ m_ss @ stations,
        stiffness=rows[2] @ t_v,
        damping=rows[1] @ t_v,
        constraint=stations[1:] - stations[0],  # every attachment station turns with the first
        vehicle=t_v,
        slices=_grain_bonds(system, red, field, rows, deformable=False),
        settings=settings,
        momentum=np.ones(n_s) @ m_ss @ stations,
        grain=red,
        grain_field=field,
    )


def _rigid(
    system: PropellantVehicle, law: PropellantLaw, damping: Damping, count: int | None, basis: Basis
) -> CoupledModel:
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
    return CoupledModel(
        law=law,
        basis=basis,
        mass=t_v.T @ loaded.mass_matrix() @ t_v,
        stiffness=t_v.T @ loaded.stiffness_matrix() @ t_v,
        damping=vehicle.T @ vehicle_damping_matrix(system.vehicle, damping) @ vehicle,
        constraint=np.zeros((0, n)),
        vehicle=vehicle,
        slices=tuple(out),
        settings={"basis": basis, "propellant_modes": 0, "vehicle_modes": n},
    )


def assemble(
    system: PropellantVehicle,
    assumption: str,
    basis: Basis = "fixed-interface",
    *,
    propellant_modes: int | None = None,
    vehicle_modes_count: int | None = None,
    damping: Damping | None = None,
    residual: bool = True,
    grain_radial_elements: int = RADIAL_ELEMENTS,
    stress_constraint: bool = False,
) -> CoupledModel:
    """The coupled model of `system` for one propellant law in one basis.

    Parameters
    ----------
    system : PropellantVehicle
    assumption : str
        The propellant law's name (:func:`modal_model.propellant.laws.law_names`): its stiffness per mode, its
        static modulus and its Maxwell branches (:attr:`CoupledModel.relaxation`); a law with its own loss
        takes no [damping] propellant setting.
    basis : {"fixed-interface", "free-free"}
        The propellant's component basis (the rigid law has none: the basis is only recorded).
    propellant_modes : int, optional
        Shear modes per slice (default :data:`modal_model.coupled.system.DEFAULT_PROPELLANT_MODES` of the
        basis).
    vehicle_modes_count : int, optional
        Vehicle coordinates: default all (the lumped vehicle exactly), else its lowest modes.
    damping : Damping, optional
        Default: undamped.
    residual : bool
        Fixed-interface basis: add each slice's residual inertia vector (default; False gives the plain
        Craig–Bampton basis, for the convergence study).
    grain_radial_elements : int
        The continuum grain's mesh: elements across the wall (the mesh-convergence study).
    stress_constraint : bool
        Free-free basis only: add the report's stress-continuity rows (for comparison; see
        :mod:`modal_model.coupled.coupling`).

    Returns
    -------
    CoupledModel
    """
    law = system.law(assumption)
    basis = check_basis(basis)
    if system.coupling_model in ("continuum", "solid") and basis != "fixed-interface":
        raise InputError(
            "basis",
            f"the {system.coupling_model} grain is reduced in its fixed-interface basis only (free-free is "
            "the report's synthesis of the slices)",
        )
    damping = UNDAMPED if damping is None else damping
    damping.check(law, basis, system.coupling_model)
    if not law.deformable and system.coupling_model in ("continuum", "solid"):
        return _rigid_continuum(system, law, damping, vehicle_modes_count, grain_radial_elements)
    if not law.deformable:
        return _rigid(system, law, damping, vehicle_modes_count, basis)
    if system.coupling_model in ("continuum", "solid"):
        n_modes = check_modes(DEFAULT_GRAIN_MODES if propellant_modes is None else propellant_modes)
        return _continuum(system, law, damping, n_modes, vehicle_modes_count, grain_radial_elements)
    n_modes = check_modes(DEFAULT_PROPELLANT_MODES[basis] if propellant_modes is None else propellant_modes)
    if basis == "fixed-interface":
        return _fixed_interface(system, law, damping, n_modes, vehicle_modes_count, residual)
    return _free_free(system, law, damping, n_modes, vehicle_modes_count, stress_constraint)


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
