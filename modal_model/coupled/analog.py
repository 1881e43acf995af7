"""The propellant's equivalent mechanical model: each slice's fixed-interface modes as inertias on springs
attached to its station, and the residual inertia on the station itself.

In the fixed-interface basis a slice adds to its station's rotation θ the kinetic energy
½ J_p θ̇² + θ̇ Σ L_n ȧ_n + ½ Σ μ_n ȧ_n² and the strain energy ½ Σ μ_n ω_n² a_n² (no stiffness coupling:
the constraint mode is a rigid rotation). With the absolute rotation of an equivalent inertia,
y_n = θ + (μ_n / L_n) a_n, the energies become ½ (J_p − Σ m_n) θ̇² + ½ Σ m_n ẏ_n² and ½ Σ k_n (y_n − θ)²,
with m_n = L_n² / μ_n the mode's effective polar inertia and k_n = m_n ω_n²: exactly the same system, for
any number of modes (the residual vector is one more such mode). Damping per mode and the Maxwell branches of
the Prony law map the same way, as dampers and springs between y_n and θ scaled by (L_n / μ_n)².

This is what a NASTRAN deck, a multibody code or a GN&C simulation takes: inertias, springs and dampers.
The continuum and solid grains' modes couple several stations and have no such analog (their
superelement goes as matrices).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .assembly import assemble
from .coupled_model import CoupledModel
from .damping import Damping
from .system import PropellantVehicle


@dataclass(frozen=True)
class ModeAnalog:
    """One propellant mode as an inertia on a spring (and damper) to its station (SI).

    Attributes
    ----------
    station : str
    inertia : float
        m_n = L_n² / μ_n [kg·m²].
    stiffness : float
        k_n [N·m/rad] (under the law: the quasi-elastic law's frozen modulus at the mode's frequency; the
        Prony law's relaxed one, with its branches).
    damping : float
        c_n [N·m·s/rad], the mode's damping.
    branches : tuple of (float, float)
        The Prony law's Maxwell branches: (τ_i [s], spring k_i [N·m/rad]) in series with a damper k_i τ_i.
    """

    station: str
    inertia: float
    stiffness: float
    damping: float = 0.0
    branches: tuple[tuple[float, float], ...] = ()

    @property
    def frequency_hz(self) -> float:
        """The mode's fixed-interface frequency [Hz] (relaxed for the Prony law)."""
        return float(np.sqrt(self.stiffness / self.inertia) / (2.0 * np.pi))

    def dynamic_stiffness(self, omega: np.ndarray) -> np.ndarray:
        """The spring's complex stiffness k + iωc + Σ k_i iωτ_i / (1 + iωτ_i) [N·m/rad] at ω [rad/s]."""
        s = 1j * np.asarray(omega, dtype=float)
        return (
            self.stiffness + s * self.damping + sum(k * s * tau / (1.0 + s * tau) for tau, k in self.branches)
        )


@dataclass(frozen=True, eq=False)
class MechanicalAnalog:
    """The coupled system as inertias, springs and dampers (result object).

    Attributes
    ----------
    law : str
    stations : tuple of str
        The vehicle's stations, in its order.
    station_inertia : numpy.ndarray
        Each station's inertia with what the propellant leaves on it (J_p − Σ m_n) [kg·m²].
    vehicle_stiffness, vehicle_damping : numpy.ndarray
        The vehicle's matrices on its stations (its springs; its dampers and modal damping).
    modes : tuple of ModeAnalog
    settings : dict
        What produced it.
    """

    law: str
    stations: tuple[str, ...]
    station_inertia: np.ndarray
    vehicle_stiffness: np.ndarray
    vehicle_damping: np.ndarray
    modes: tuple[ModeAnalog, ...] = ()
    settings: dict = field(default_factory=dict)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M, K, C in coordinates [station rotations; each mode's y_n] (the branches left out)."""
        n, index = len(self.stations), {s: k for k, s in enumerate(self.stations)}
        size = n + len(self.modes)
        m, k, c = (np.zeros((size, size)) for _ in range(3))
        m[:n, :n] = np.diag(self.station_inertia)
        k[:n, :n] = self.vehicle_stiffness
        c[:n, :n] = self.vehicle_damping
        for j, mode in enumerate(self.modes, start=n):
            m[j, j] = mode.inertia
            s = index[mode.station]
            for matrix, value in ((k, mode.stiffness), (c, mode.damping)):
                matrix[[j, s], [j, s]] += value
                matrix[j, s] -= value
                matrix[s, j] -= value
        return m, k, c


def mechanical_analog(
    system: PropellantVehicle,
    assumption: str,
    *,
    propellant_modes: int | None = None,
    damping: Damping | None = None,
) -> MechanicalAnalog:
    """The equivalent mechanical model of `system` under one law (slices in the fixed-interface basis, the
    vehicle at all its stations).

    Raises
    ------
    InputError
        For a continuum or solid grain (its modes couple several stations: no one-station analog).
    """
    if system.coupling_model != "slices":
        raise InputError(
            "coupling.model",
            f"the {system.coupling_model} grain's modes couple several stations: it has no mechanical analog "
            "of inertias on springs (write it as its superelement matrices instead)",
        )
    model = assemble(
        system, assumption, "fixed-interface", propellant_modes=propellant_modes, damping=damping
    )
    return analog_of(model, system)


def analog_of(model: CoupledModel, system: PropellantVehicle) -> MechanicalAnalog:
    """The analog of a fixed-interface slices model (see the module docstring)."""
    names = tuple(system.vehicle.names)
    n = len(names)
    mass, stiffness, damping = model.mass, model.stiffness, model.damping
    inertia = np.diag(mass[:n, :n]).copy()
    modes = []
    for k in range(n, model.size):
        station = int(np.flatnonzero(mass[:n, k])[0])  # a slice coordinate couples to its station only
        ratio = mass[station, k] / mass[k, k]  # L_n / μ_n
        scale = ratio**2
        effective = mass[station, k] * ratio
        inertia[station] -= effective
        branches = tuple((tau, float(vector[k] * scale)) for tau, vector in model.relaxation)
        modes.append(
            ModeAnalog(
                station=names[station],
                inertia=float(effective),
                stiffness=float(stiffness[k, k] * scale),
                damping=float(damping[k, k] * scale),
                branches=branches,
            )
        )
    return MechanicalAnalog(
        law=model.assumption,
        stations=names,
        station_inertia=inertia,
        vehicle_stiffness=stiffness[:n, :n].copy(),
        vehicle_damping=damping[:n, :n].copy(),
        modes=tuple(modes),
        settings=dict(model.settings) | {"assumption": model.assumption},
    )
