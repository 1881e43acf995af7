"""Discrete (lumped, branched) torsional model of the launch vehicle and its free-free modes.

Stations carry polar mass moments of inertia; torsional springs (and optional dampers) join them on
any connected graph, branches allowed (the report's fig. 17 "discrete branch model"). The free-free modes
come from ``scipy.linalg.eigh(K, M)``; the rigid roll mode is the first.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from .errors import InputError, did_you_mean
from .units import require_finite


@dataclass(frozen=True)
class Station:
    """A lumped station: name, axial position x [m], polar mass moment of inertia [kg·m²] (> 0)."""

    name: str
    position: float
    inertia: float

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError("station.name", f"must be a non-empty string; got {self.name!r}")
        require_finite(self.position, f"station {self.name}.position", positive=False)
        require_finite(self.inertia, f"station {self.name}.inertia")


@dataclass(frozen=True)
class Spring:
    """A torsional spring [N·m/rad] (> 0) between two named stations."""

    a: str
    b: str
    stiffness: float

    def __post_init__(self) -> None:
        require_finite(self.stiffness, f"spring {self.a}-{self.b}.stiffness")
        if self.a == self.b:
            raise InputError(f"spring {self.a}-{self.b}", "must join two different stations")


@dataclass(frozen=True)
class Damper:
    """A torsional damper [N·m·s/rad] (>= 0) between two named stations."""

    a: str
    b: str
    coefficient: float

    def __post_init__(self) -> None:
        require_finite(self.coefficient, f"damper {self.a}-{self.b}.coefficient", positive=False, minimum=0.0)
        if self.a == self.b:
            raise InputError(f"damper {self.a}-{self.b}", "must join two different stations")


@dataclass(frozen=True)
class TorsionVehicle:
    """Lumped torsional vehicle model, free-free.

    Parameters
    ----------
    stations : tuple of Station
        Unique names; the order defines the degree-of-freedom order.
    springs : tuple of Spring
        Must connect all stations (a tree or any connected graph).
    dampers : tuple of Damper
        Optional discrete dampers.
    """

    stations: tuple[Station, ...]
    springs: tuple[Spring, ...]
    dampers: tuple[Damper, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "stations", tuple(self.stations))
        object.__setattr__(self, "springs", tuple(self.springs))
        object.__setattr__(self, "dampers", tuple(self.dampers))
        if not self.stations:
            raise InputError("vehicle.stations", "at least one station is required")
        names = [s.name for s in self.stations]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise InputError("vehicle.stations", f"duplicate station names: {', '.join(duplicates)}")
        known = set(names)
        for kind, elements in (("springs", self.springs), ("dampers", self.dampers)):
            for e in elements:
                for end in (e.a, e.b):
                    if end not in known:
                        raise InputError(
                            f"vehicle.{kind}",
                            f"unknown station {end!r} in {e.a}-{e.b}{did_you_mean(end, known)}",
                        )
        self._check_connected()

    def _check_connected(self) -> None:
        index = self.index
        parent = list(range(len(self.stations)))

        def root(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for s in self.springs:
            parent[root(index[s.a])] = root(index[s.b])
        groups: dict[int, list[str]] = {}
        for st in self.stations:
            groups.setdefault(root(index[st.name]), []).append(st.name)
        if len(groups) > 1:
            parts = sorted(groups.values(), key=len)
            raise InputError(
                "vehicle.springs",
                f"the spring network is disconnected: stations {', '.join(parts[0])} "
                "are not joined to the rest",
            )

    @property
    def index(self) -> dict[str, int]:
        """Station name -> degree-of-freedom index."""
        return {s.name: i for i, s in enumerate(self.stations)}

    @property
    def names(self) -> list[str]:
        return [s.name for s in self.stations]

    @property
    def positions(self) -> np.ndarray:
        """Axial positions [m]."""
        return np.array([s.position for s in self.stations])

    @property
    def inertias(self) -> np.ndarray:
        """Polar inertias [kg·m²]."""
        return np.array([s.inertia for s in self.stations])

    @property
    def total_inertia(self) -> float:
        """Roll inertia of the whole model [kg·m²]."""
        return float(self.inertias.sum())

    def mass_matrix(self) -> np.ndarray:
        """Diagonal inertia matrix [kg·m²]."""
        return np.diag(self.inertias)

    def _assemble(self, pairs: list[tuple[str, str, float]]) -> np.ndarray:
        index = self.index
        matrix = np.zeros((len(self.stations),) * 2)
        for a, b, value in pairs:
            i, j = index[a], index[b]
            matrix[i, i] += value
            matrix[j, j] += value
            matrix[i, j] -= value
            matrix[j, i] -= value
        return matrix

    def stiffness_matrix(self) -> np.ndarray:
        """Torsional stiffness matrix [N·m/rad]."""
        return self._assemble([(s.a, s.b, s.stiffness) for s in self.springs])

    def damping_matrix(self) -> np.ndarray:
        """Discrete damper matrix [N·m·s/rad]."""
        return self._assemble([(d.a, d.b, d.coefficient) for d in self.dampers])

    def with_added_inertia(self, added: dict[str, float]) -> TorsionVehicle:
        """A copy with inertia [kg·m²] added at named stations (e.g. a rigid propellant)."""
        unknown = set(added) - set(self.index)
        if unknown:
            raise InputError("added inertia", f"unknown station(s) {', '.join(sorted(unknown))}")
        stations = tuple(
            Station(s.name, s.position, s.inertia + added.get(s.name, 0.0)) for s in self.stations
        )
        return TorsionVehicle(stations, self.springs, self.dampers)


@dataclass(frozen=True, eq=False)
class VehicleModes:
    """Free-free torsion modes of a :class:`TorsionVehicle` (result object).

    Attributes
    ----------
    vehicle : TorsionVehicle
    omega : numpy.ndarray
        ω_j [rad/s], ascending; the rigid roll mode (0) first.
    shapes : numpy.ndarray
        ζ_j at the stations, shape (n_modes, n_stations), each scaled to a largest |ζ| of 1 with that
        entry positive (rigid roll: 1 everywhere).
    generalized_inertia : numpy.ndarray
        I_Vj = ζ_jᵀ J ζ_j [kg·m²] (eq B-10); the rigid mode's is the total roll inertia.
    """

    vehicle: TorsionVehicle
    omega: np.ndarray
    shapes: np.ndarray
    generalized_inertia: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def rigid(self) -> np.ndarray:
        """True for rigid-body modes (ω below 1e-6 of the highest, i.e. round-off)."""
        return self.omega <= 1e-6 * max(self.omega.max(), 1.0)

    def at(self, station: str) -> np.ndarray:
        """ζ_j at one named station, shape (n_modes,)."""
        index = self.vehicle.index
        if station not in index:
            raise InputError("station", f"unknown station {station!r}")
        return self.shapes[:, index[station]]


def vehicle_modes(vehicle: TorsionVehicle, n_modes: int | None = None) -> VehicleModes:
    """Free-free torsion modes of a lumped vehicle, ``scipy.linalg.eigh(K, M)``.

    Parameters
    ----------
    vehicle : TorsionVehicle
    n_modes : int, optional
        Number of lowest modes (default: all, one per station).

    Returns
    -------
    VehicleModes
    """
    n = len(vehicle.stations)
    n_modes = n if n_modes is None else n_modes
    if isinstance(n_modes, bool) or not isinstance(n_modes, int | np.integer) or not 1 <= n_modes <= n:
        raise InputError("vehicle-modes", f"must be an integer in [1, {n}]; got {n_modes!r}")
    m = vehicle.mass_matrix()
    omega2, vectors = linalg.eigh(vehicle.stiffness_matrix(), m, subset_by_index=[0, int(n_modes) - 1])
    shapes = vectors.T
    peak = shapes[np.arange(shapes.shape[0]), np.argmax(np.abs(shapes), axis=1)]
    shapes = shapes / peak[:, None]
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    # The connected free-free model has exactly one rigid mode: make it exact (eigh returns it to round-off).
    shapes[0] = 1.0
    omega[0] = 0.0
    gen = np.einsum("ij,j,ij->i", shapes, vehicle.inertias, shapes)
    return VehicleModes(vehicle, omega, shapes, gen)


def uniform_shaft(
    length: float,
    diameter: float,
    density: float,
    shear_modulus: float,
    max_element_length: float,
    named_positions: dict[str, float],
) -> tuple[list[Station], list[Spring]]:
    """Stations and springs of a uniform solid shaft lumped on a mesh (x from 0 to `length`).

    Every named position becomes a node (so attachments and inputs sit exactly there); the gaps between
    them are split into equal elements no longer than `max_element_length`. Each element's polar inertia
    ρ J_p h is split half to either node and its stiffness is G J_p / h (J_p = π d⁴ / 32): the lumped
    model converges to the continuous shaft at O(h²) (tested against n π c / L).

    Returns
    -------
    stations, springs : lists
        Unnamed nodes are called ``x=<position in m>``.
    """
    for name, value in (
        ("length", length),
        ("diameter", diameter),
        ("density", density),
        ("shear_modulus", shear_modulus),
        ("element_length", max_element_length),
    ):
        require_finite(value, f"vehicle.shaft.{name}")
    for name, x in named_positions.items():
        if not 0.0 <= x <= length:
            raise InputError(
                f"vehicle.shaft.stations.{name}", f"must lie on the shaft, in [0, {length} m]; got {x} m"
            )
    polar = np.pi * diameter**4 / 32.0
    anchors = sorted({0.0, length, *named_positions.values()})
    nodes = [anchors[0]]
    for a, b in itertools.pairwise(anchors):
        n = max(1, int(np.ceil((b - a) / max_element_length - 1e-9)))
        nodes.extend(np.linspace(a, b, n + 1)[1:])
    nodes = np.array(nodes)
    names = [f"x={x:.6g}" for x in nodes]
    for name, x in named_positions.items():
        names[int(np.argmin(np.abs(nodes - x)))] = name
    h = np.diff(nodes)
    inertia = np.zeros(nodes.size)
    inertia[:-1] += 0.5 * density * polar * h
    inertia[1:] += 0.5 * density * polar * h
    stations = [Station(n, float(x), float(i)) for n, x, i in zip(names, nodes, inertia, strict=True)]
    springs = [Spring(names[k], names[k + 1], shear_modulus * polar / h[k]) for k in range(h.size)]
    return stations, springs
