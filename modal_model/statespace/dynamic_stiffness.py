"""The exact frequency-domain reference: each bonded slice by its closed-form Bessel dynamic stiffness.

A slice bonded at radius a (R0 to the case, or Ri to a shaft) and free at the other face r_f, its bond face
turning harmonically by θ e^{iωt}, deflects as ρ(r) = a θ C1(kr) / C1(ka) with k² = ω² δ / G*(ω) and
C_j(x) = J2(k r_f) Y_j(x) − Y2(k r_f) J_j(x), so that the free-face condition C2(k r_f) = 0 holds (report
eqs 2-16, 2-17, 2-22 with a complex modulus by the correspondence principle, eq 2-36). The torque the bond
exerts on the slice is the moment of the shear stress τ = G* (ρ' − ρ/r) = −G* k C2(kr) a θ / C1(ka) on the
bonded face:

    Z(ω) = ∓ 2π l a³ G*(ω) k C2(ka) / C1(ka)        (− for a case bond at R0, + for a bore bond at Ri)

per unit rotation. Z → −ω² J_p as G* → ∞ (the rigid slice), and Z has its poles where C1(ka) = 0: at the
fixed-interface (bond pinned) shear frequencies. Each slice enters the lumped vehicle's dynamic stiffness
K − ω²M + iωC at its station; nothing is truncated, so this is the reference for every modal model.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import special

from ..coupled.damping import UNDAMPED, Damping, vehicle_damping_matrix
from ..coupled.system import PropellantVehicle
from ..errors import InputError
from ..propellant.shear_modes import Bond, HollowCylinder, bond_radius, free_radius
from .outputs import Values, model_outputs
from .ports import Signals
from .sections import vehicle_sections

#: G*(ω) [Pa] for ω [rad/s] (complex), or None for a rigid propellant.
Modulus = Callable[[np.ndarray], np.ndarray] | None


def _cylinder_functions(k: np.ndarray, r_free: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """C1(x), C2(x) with C_j = J2(k r_f) Y_j − Y2(k r_f) J_j, scaled by e^{−|Im k r_f| − |Im x|}.

    The scale is the same for both orders at one argument, so ratios C2(x)/C1(x) are exact.
    """
    xf = k * r_free
    j2f, y2f = special.jve(2, xf), special.yve(2, xf)
    c1 = j2f * special.yve(1, x) - y2f * special.jve(1, x)
    c2 = j2f * special.yve(2, x) - y2f * special.jve(2, x)
    return c1, c2


def bonded_slice(
    cylinder: HollowCylinder, bond: Bond, omega: np.ndarray, modulus: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form dynamic stiffness and twist of one bonded slice.

    Parameters
    ----------
    cylinder : HollowCylinder
        The slice (its own length l).
    bond : {"outer", "inner"}
        Bonded at R0 (the other face, Ri, free) or at Ri (R0 free).
    omega : numpy.ndarray
        ω > 0 [rad/s].
    modulus : numpy.ndarray
        G*(ω) [Pa], complex, same shape as `omega` (a real G0 for the elastic propellant).

    Returns
    -------
    stiffness : numpy.ndarray
        Z(ω) [N·m/rad], the torque on the slice per unit rotation of its bond face.
    twist : numpy.ndarray
        φ(r_f) − φ(a) per unit rotation of the bond face [rad/rad]: the free face's rotation relative to the
        bonded face, φ = ρ / r.
    """
    omega = np.asarray(omega, dtype=float)
    g = np.asarray(modulus, dtype=complex) * np.ones_like(omega)
    a, r_free = bond_radius(cylinder, bond), free_radius(cylinder, bond)
    k = omega * np.sqrt(cylinder.density / g)
    c1_a, c2_a = _cylinder_functions(k, r_free, k * a)
    c1_f, _ = _cylinder_functions(k, r_free, k * r_free)
    sign = -1.0 if bond == "outer" else 1.0
    stiffness = sign * 2.0 * np.pi * cylinder.length * a**3 * g * k * c2_a / c1_a
    # Undo the different exponential scales of the two arguments in the ratio C1(k r_f) / C1(k a).
    rescale = np.exp(np.abs((k * r_free).imag) - np.abs((k * a).imag))
    twist = (a / r_free) * (c1_f / c1_a) * rescale - 1.0
    return stiffness, twist


def exact_response(
    system: PropellantVehicle,
    signals: Signals,
    frequency_hz: np.ndarray,
    modulus: Modulus,
    damping: Damping | None = None,
    input: str | None = None,
) -> dict[str, np.ndarray]:
    """Frequency response of every output per unit input torque, with no modal truncation anywhere.

    The lumped vehicle (its springs, inertias, the vehicle damping of `damping` as a physical matrix:
    modal ratio on the bare vehicle's modes plus the discrete dampers) plus each slice's closed-form
    dynamic stiffness at its station: (K − ω²M + iωC + Σ_s Z_s e_s e_sᵀ) θ = e_input.

    Parameters
    ----------
    system : PropellantVehicle
    signals : Signals
        Input station and signal names; the outputs are :func:`modal_model.statespace.outputs.model_outputs`'.
    frequency_hz : numpy.ndarray
        Frequencies > 0 [Hz].
    modulus : callable or None
        G*(ω) [Pa] for ω [rad/s], e.g. ``lambda w: G0`` for the elastic propellant or a law's
        :meth:`~modal_model.propellant.laws.PropellantLaw.complex_modulus`; None: rigid propellant (Z = −ω²
        J_p, no twist). Only the material's own loss damps the propellant here.
    damping : Damping, optional
        Its vehicle part only (default: undamped).
    input : str, optional
        Which input the unit torque is (:attr:`Signals.inputs`; default the first).

    Returns
    -------
    dict
        Output name -> complex response (output unit per N·m), one value per frequency.
    """
    if system.coupling_model != "slices":
        raise InputError("coupling.model", "the exact dynamic stiffness is the slices' (closed-form Bessel)")
    vehicle = system.vehicle
    index = vehicle.index
    omega = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
    k_v, m_v = vehicle.stiffness_matrix(), vehicle.mass_matrix()
    c_v = vehicle_damping_matrix(vehicle, damping) if damping is not None else np.zeros_like(k_v)
    slices = system.slices
    stations = [index[a.station] for a in system.attachments]
    zs, twists = [], []
    for s in slices:
        g = None if modulus is None else np.asarray(modulus(omega), dtype=complex) * np.ones(omega.size)
        if g is None or np.all(np.isinf(g)):
            zs.append(-(omega**2) * s.polar_inertia + 0j)
            twists.append(np.zeros(omega.size, dtype=complex))
        else:
            z, t = bonded_slice(s, system.attachment_radius, omega, g)
            zs.append(z)
            twists.append(t)
    dynamic = k_v[None] - omega[:, None, None] ** 2 * m_v[None] + 1j * omega[:, None, None] * c_v[None]
    for j, z in zip(stations, zs, strict=True):
        dynamic[:, j, j] += z
    force = np.zeros(len(vehicle.stations), dtype=complex)
    stations_of = signals.inputs
    if input is not None and input not in stations_of:
        raise InputError("--input", f"unknown input {input!r}; allowed: {', '.join(stations_of)}")
    force[index[stations_of[input or signals.input]]] = 1.0
    theta = np.linalg.solve(dynamic, np.broadcast_to(force, (omega.size, force.size))[..., None])[..., 0]
    a = system.radius
    bonds = {
        att.station: (z * theta[:, j], twist * theta[:, j], 2.0 * np.pi * a**2 * s.length)
        for att, s, j, z, twist in zip(system.attachments, slices, stations, zs, twists, strict=True)
    }
    attach = signals.attachment or system.attachments[0].station
    values = Values(omega, theta, index, signals, attach, bonds)
    sections = vehicle_sections(vehicle, damping or UNDAMPED) if signals.section_torques else ()
    outputs = model_outputs(signals, [att.station for att in system.attachments], sections)
    return {o.name: o.exact(values) for o in outputs}
