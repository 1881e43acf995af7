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
The continuum and solid grains' modes couple several stations and have no such analog: their form is the
Craig–Bampton one at the attachment stations (:class:`GrainAnalog`), said as such.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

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


@dataclass(frozen=True)
class SliceAnalog:
    """One slice's analog: the residual inertia rigidly on its station and one oscillator per mode; the
    residual and the oscillators' inertias sum to the slice's polar inertia."""

    station: str
    slice_inertia: float
    residual_inertia: float
    oscillators: tuple[ModeAnalog, ...]

    def dynamic_stiffness(self, omega: np.ndarray, *, dashpots: bool = True) -> np.ndarray:
        """Z(ω) [N·m/rad]: the torque that turns the station by a unit harmonic rotation against the slice,
        −ω² J_res − Σ ω² m_n k_n(ω) / (k_n(ω) − ω² m_n) (the sign of
        :func:`modal_model.statespace.dynamic_stiffness.bonded_slice`); `dashpots` False leaves the modes'
        ratio damping out (the material's own loss, the Prony branches, stays)."""
        omega = np.asarray(omega, dtype=float)
        total = -(omega**2) * self.residual_inertia + 0j
        for mode in self.oscillators:
            if not dashpots:
                mode = dataclasses.replace(mode, damping=0.0)
            k = mode.dynamic_stiffness(omega)
            total -= omega**2 * mode.inertia * k / (k - omega**2 * mode.inertia)
        return total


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
    slice_inertia : dict
        Station -> the polar inertia of the propellant bonded there [kg·m²].
    settings : dict
        What produced it.
    """

    law: str
    stations: tuple[str, ...]
    station_inertia: np.ndarray
    vehicle_stiffness: np.ndarray
    vehicle_damping: np.ndarray
    modes: tuple[ModeAnalog, ...] = ()
    slice_inertia: dict[str, float] = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def slices(self) -> list[SliceAnalog]:
        """The table a GN&C model is sized from: per station with propellant, its residual and oscillators."""
        out = []
        for station, inertia in self.slice_inertia.items():
            modes = tuple(m for m in self.modes if m.station == station)
            residual = inertia - sum(m.inertia for m in modes)
            out.append(SliceAnalog(station, inertia, residual, modes))
        return out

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


@dataclass(frozen=True, eq=False)
class GrainAnalog:
    """A continuum or solid grain's multi-station form (result object): it has no inertias on springs,
    because each of its fixed-interface modes couples several stations. Kinetic energy
    ½ θ̇ᵀ M_s θ̇ + Σ_n θ̇ᵀ l_n q̇_n + ½ Σ q̇_n², strain energy ½ θᵀ K_s θ + ½ Σ ω_n² q_n² (q_n mass-normalized).

    Attributes
    ----------
    law : str
    stations : tuple of str
        The attachment stations (the grain's interface).
    static_inertia, static_stiffness : numpy.ndarray
        M_s, K_s: the grain moving with its stations (constraint modes) [kg·m², N·m/rad].
    frequency : numpy.ndarray
        ω_n [rad/s] of the grain's modes with its interface held.
    participation : numpy.ndarray
        l_n, shape (modes, stations) [kg^½·m]: each mode's effective inertia matrix is l_n l_nᵀ.
    settings : dict
    """

    law: str
    stations: tuple[str, ...]
    static_inertia: np.ndarray
    static_stiffness: np.ndarray
    frequency: np.ndarray
    participation: np.ndarray
    settings: dict = field(default_factory=dict)

    def effective_inertia(self, mode: int) -> np.ndarray:
        return np.outer(self.participation[mode], self.participation[mode])

    def dynamic_stiffness(self, omega: float) -> np.ndarray:
        """Z(ω) (stations × stations): K_s − ω² M_s − ω⁴ Σ l_n l_nᵀ / (ω_n² − ω²)."""
        w2 = float(omega) ** 2
        z = self.static_stiffness - w2 * self.static_inertia
        weights = w2**2 / (self.frequency**2 - w2)
        return z - np.einsum("n,ni,nj->ij", weights, self.participation, self.participation)


def mechanical_analog(
    system: PropellantVehicle,
    assumption: str,
    *,
    propellant_modes: int | None = None,
    damping: Damping | None = None,
    residual: bool = False,
) -> MechanicalAnalog | GrainAnalog:
    """The equivalent mechanical model of `system` under one law: slices in the fixed-interface basis (their
    exact modes; with `residual`, the basis's residual vector as one more oscillator), the vehicle at all
    its stations; a continuum or solid grain as its multi-station form (:class:`GrainAnalog`)."""
    model = assemble(
        system,
        assumption,
        "fixed-interface",
        propellant_modes=propellant_modes,
        damping=damping,
        residual=residual,
    )
    if system.coupling_model != "slices":
        return grain_analog(model, system)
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
    shares: dict[str, float] = {}
    for attachment, cylinder in zip(system.attachments, system.slices, strict=True):
        shares[attachment.station] = shares.get(attachment.station, 0.0) + cylinder.polar_inertia
    return MechanicalAnalog(
        law=model.assumption,
        stations=names,
        station_inertia=inertia,
        vehicle_stiffness=stiffness[:n, :n].copy(),
        vehicle_damping=damping[:n, :n].copy(),
        modes=tuple(modes),
        slice_inertia=shares,
        settings=dict(model.settings) | {"assumption": model.assumption},
    )


def grain_analog(model: CoupledModel, system: PropellantVehicle) -> GrainAnalog:
    """The grain's Craig–Bampton form at its attachment stations, its modal block diagonalized."""
    names = system.vehicle.names
    n = len(names)
    if not np.allclose(model.vehicle, np.eye(n, model.size)):
        raise InputError("--vehicle-modes", "the grain's form needs the vehicle at all its stations")
    bare = system.vehicle
    stations = tuple(dict.fromkeys(a.station for a in system.attachments))
    at = [names.index(s) for s in stations]
    grain_mass = model.mass[:n, :n] - bare.mass_matrix()
    grain_stiffness = model.stiffness[:n, :n] - bare.stiffness_matrix()
    omega2, shapes = linalg.eigh(model.stiffness[n:, n:], model.mass[n:, n:])
    participation = shapes.T @ model.mass[n:, :n][:, at]
    return GrainAnalog(
        law=model.assumption,
        stations=stations,
        static_inertia=grain_mass[np.ix_(at, at)],
        static_stiffness=grain_stiffness[np.ix_(at, at)],
        frequency=np.sqrt(np.clip(omega2, 0.0, None)),
        participation=participation,
        settings=dict(model.settings) | {"assumption": model.assumption},
    )
