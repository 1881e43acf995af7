"""The grain as one body bonded along the case, as coupling kinds: the axisymmetric continuum and the 3-D
solid, each reduced to its attachment stations by Craig–Bampton (:func:`modal_model.grain.continuum.
craig_bampton`), the bond torques from the vehicle's equilibrium at each station; a rigid propellant's limit
of either, the grain's inertia lumped at its stations."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..grain.continuum import RADIAL_ELEMENTS, GrainReduction, craig_bampton, grain_mesh, tributary_lengths
from ..grain.solid import SolidGrain
from ..grain.solid_accuracy import converged_reduction
from ..propellant.laws import PropellantLaw
from ..propellant.shear_modes import HollowCylinder
from .coupled_model import (
    BondedSlice,
    CoupledModel,
    law_branches,
    place_block,
    vehicle_coordinates,
    vehicle_rows,
)
from .damping import Damping
from .kinds import AssemblyOptions, CouplingKind, register
from .system import DEFAULT_GRAIN_MODES, PropellantVehicle


def grain_reduction(
    system: PropellantVehicle, n_modes: int, radial_elements: int = RADIAL_ELEMENTS
) -> GrainReduction:
    """The system's grain meshed and reduced to its attachment stations (cached: the FE is the cost)."""
    stations = tuple(a.station for a in system.attachments)
    x = tuple(system.grain_station_x().tolist())
    if system.coupling_model == "solid":
        return _reduction(system.grain(), stations, x, n_modes, system.solid_settings())
    return _reduction(system.grain(), stations, x, n_modes, radial_elements)


def _reduction(grain, stations: tuple[str, ...], station_x: tuple[float, ...], n_modes: int, mesh):
    """The reduction of a grain of unit density and shear modulus, cached, scaled to `grain`'s
    (:meth:`GrainReduction.scaled`: exact): a study that varies only the grain's material meshes once."""
    unit = dataclasses.replace(grain, density=1.0, shear_modulus=1.0)
    return _unit_reduction(unit, stations, station_x, n_modes, mesh).scaled(grain)


@functools.lru_cache(maxsize=8)
def _unit_reduction(grain, stations: tuple[str, ...], station_x: tuple[float, ...], n_modes: int, mesh):
    """`mesh`: the solid's settings (its accuracy or mesh), the continuum's radial elements."""
    x = np.array(station_x)
    if isinstance(grain, SolidGrain):
        return converged_reduction(grain, mesh, stations, x, n_modes)
    return craig_bampton(grain_mesh(grain, radial_elements=mesh, breaks=x), stations, x, n_modes)


def _accuracy(red: GrainReduction) -> dict:
    return {} if red.accuracy is None else {"accuracy_estimate": red.accuracy.describe()}


def _grain_bonds(
    system: PropellantVehicle, red: GrainReduction, q: np.ndarray, rows: tuple, deformable: bool
) -> tuple[BondedSlice, ...]:
    """One bond per attachment station of the continuum grain, its field ψ = basis @ q @ z at the FE dofs:
    the twist of the bore against the bonded face at the station's x (zero for a grain rigid in shear),
    u_θ = r ψ there, and the bond torque from the vehicle's equilibrium at the station (`rows`:
    :func:`vehicle_rows`). Each row over the FE unknowns meets the basis first (a row of the reduced
    coordinates), not the whole field."""
    fe, grain, index = red.mesh, system.grain(), system.vehicle.index  # rows of the geometry alone
    lengths = tributary_lengths(grain, red.station_x)
    out = []
    for k, station in enumerate(red.stations):
        j = index[station]
        x_s = float(np.clip(red.station_x[k], 0.0, grain.length))
        bore = float(grain.bore(x_s))
        twist = ((fe.rotation_rows(x_s, "bore") - fe.rotation_rows(x_s, "bonded")) @ red.basis) @ q
        if not deformable:
            twist = np.zeros_like(twist)
        equivalent = HollowCylinder(grain.outer_radius, bore, lengths[k], grain.density, grain.shear_modulus)

        def deflection(r, x_s=x_s):
            r = np.atleast_1d(np.asarray(r, dtype=float))
            return r[:, None] * np.array([(fe.rotation_rows(x_s, float(ri)) @ red.basis) @ q for ri in r])

        reaction = tuple(m[:, j] for m in rows)
        out.append(
            BondedSlice(station, equivalent, "outer", twist, np.zeros(q.shape[1]), deflection, red, reaction)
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
    vehicle = place_block(len(system.vehicle.stations), n, 0, t_v)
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
    rows = vehicle_rows(system, vehicle, damping)
    mass = rows[0] @ vehicle + q.T @ red.mass @ q
    stiffness = rows[2] @ vehicle + q.T @ grain_k @ q
    grain_c = damping.for_law(law).grain(system, red.stiffness, n_s, omega)
    c = rows[1] @ vehicle + q.T @ grain_c @ q
    momentum = (red.momentum_row @ red.basis) @ q  # the grain's angular momentum per ż
    settings = {
        "basis": "fixed-interface",
        "coupling_model": system.coupling_model,
        "grain_modes": red.n_modes,
        "grain_dofs": red.mesh.n_dofs,
        "vehicle_modes": n_v,
    } | (
        {"solid": system.solid_settings().describe() | red.mesh.settings | _accuracy(red)}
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
        slices=_grain_bonds(system, red, q, rows, deformable=True),
        relaxation=law_branches(system, law, q.T @ red.shear @ q),
        settings=settings,
        momentum=momentum,
        grain=red,
        grain_coordinates=q,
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
    rows = vehicle_rows(system, t_v, damping)
    # the grain turns rigidly with its stations: q is their rotations, its residual vectors at rest
    q = np.vstack([stations, np.zeros((red.basis.shape[1] - n_s, stations.shape[1]))])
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
        slices=_grain_bonds(system, red, q, rows, deformable=False),
        settings=settings,
        momentum=np.ones(n_s) @ m_ss @ stations,
        grain=red,
        grain_coordinates=q,
    )


class _Grain(CouplingKind):
    """A grain bonded along the case (its fixed-interface basis only)."""

    basis = "fixed-interface"
    default_modes = DEFAULT_GRAIN_MODES

    def deformable(self, system, law, damping, options: AssemblyOptions):
        return _continuum(
            system, law, damping, options.modes(self), options.vehicle_modes, options.grain_radial_elements
        )

    def rigid(self, system, law, damping, options: AssemblyOptions):
        return _rigid_continuum(system, law, damping, options.vehicle_modes, options.grain_radial_elements)


@register
class ContinuumGrain(_Grain):
    """The axisymmetric continuum: the report's slices joined along the bond."""

    coupling_model = "continuum"


@register
class SolidGrainKind(_Grain):
    """The 3-D nearly incompressible solid, any star-shaped bore."""

    coupling_model = "solid"
