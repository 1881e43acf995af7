"""The report's slices as coupling kinds: each slice a pure-shear cylinder bonded at its station, in the
fixed-interface basis (Craig–Bampton with a residual vector, the default) or the report's free-free
synthesis (ch. III, the bond a constraint); a rigid propellant's limit of either, each slice's J_p lumped
at its station (module docstring of :mod:`modal_model.coupled.assembly`)."""

from __future__ import annotations

import numpy as np

from ..grain.fixed_interface import fixed_interface_modes
from ..propellant.laws import PropellantLaw
from ..propellant.shear_modes import free_radius, shear_modes
from .coupled_model import (
    BondedSlice,
    CoupledModel,
    law_branches,
    place_block,
    slice_blocks,
    vehicle_coordinates,
)
from .damping import Damping, vehicle_damping_matrix
from .kinds import AssemblyOptions, CouplingKind, register
from .system import DEFAULT_PROPELLANT_MODES, Basis, PropellantVehicle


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
    vehicle = place_block(len(loaded.stations), n, 0, t_v)
    out = []
    for k, (att, s, m) in enumerate(zip(system.attachments, slices, modes, strict=True)):
        block = slice(int(starts[k]), int(starts[k + 1]))
        k_mode, c_mode, k_elastic = slice_blocks(system, law, damping, m, att.share)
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
        relaxation=law_branches(system, law, elastic),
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
    vehicle = place_block(len(system.vehicle.stations), n, 0, t_v)
    constraint = np.zeros((len(slices), n))
    r_0 = system.propellant.outer_radius
    a = system.radius
    out = []
    for k, (att, s, m) in enumerate(zip(system.attachments, slices, modes, strict=True)):
        block = slice(n_v + k * n_modes, n_v + (k + 1) * n_modes)
        k_mode, c_mode, k_elastic = slice_blocks(system, law, damping, m, att.share)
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
        relaxation=law_branches(system, law, elastic),
        settings=settings,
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


class _Slices(CouplingKind):
    """The slices in one basis; a rigid propellant's limit is the same in both (each J_p at its station)."""

    coupling_model = "slices"

    def rigid(self, system, law, damping, options: AssemblyOptions):
        return _rigid(system, law, damping, options.vehicle_modes, options.basis)


@register
class FixedInterfaceSlices(_Slices):
    """The slices in their fixed-interface basis: the bond held, exact shear modes, one residual vector."""

    basis = "fixed-interface"
    default_modes = DEFAULT_PROPELLANT_MODES["fixed-interface"]

    def deformable(self, system, law, damping, options):
        return _fixed_interface(
            system, law, damping, options.modes(self), options.vehicle_modes, options.residual
        )


@register
class FreeFreeSlices(_Slices):
    """The report's synthesis: each slice in its free-free modes, the bond a constraint."""

    basis = "free-free"
    default_modes = DEFAULT_PROPELLANT_MODES["free-free"]

    def deformable(self, system, law, damping, options):
        return _free_free(
            system, law, damping, options.modes(self), options.vehicle_modes, options.stress_constraint
        )
