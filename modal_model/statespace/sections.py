"""Internal torque along the vehicle: the torque every section (spring, with its parallel damper) carries.

A section joins stations A and B. Its torque, the one the A side applies to the B side, is

    T_AB = k_AB (θ_A − θ_B) + c_AB (θ̇_A − θ̇_B) + k_AB (ψ_A − ψ_B),    ψ = K⁺ C_m θ̇

with k_AB the springs and c_AB the discrete dampers between A and B (parallel ones summed), K the vehicle's
stiffness matrix and C_m its modal damping (ζ on the bare vehicle's elastic modes,
:func:`modal_model.coupled.damping.vehicle_damping_matrix`). Modal damping is not an element property: its
forces C_m θ̇ need a load path, and ψ routes them through the springs. On a tree (every stick model without a
closed loop, atlas-fire among them) that flow is the only one in equilibrium; on a graph with loops it shares
them in proportion to stiffness, as a strain-rate damping of the structure would. Either way Σ_sections b_e
T_e = K θ + C θ̇ (1ᵀ C_m = 0: the rigid roll is undamped), so each station's section torques balance its
inertial torque and the torques applied to it (the input, a port, the propellant's bond):

    J_i θ̈_i = f_i + Σ_{sections into i} T − Σ_{sections out of i} T.

A damper between two stations that no spring joins is a section of its own (k = 0). The propellant's own
load path (a continuum or solid grain bonded at several stations) is not a vehicle section: its torque is
in the bond torques.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..coupled.damping import Damping, vehicle_damping_matrix
from ..vehicle import TorsionVehicle
from .ports import Signals


@dataclass(frozen=True, eq=False)
class Section:
    """One section between stations `a` and `b`: its springs' stiffness [N·m/rad], its dampers' coefficient
    [N·m·s/rad], and the rows over the station rotations θ and rates θ̇ that give its torque."""

    a: str
    b: str
    stiffness: float
    damper: float
    angle: np.ndarray
    rate: np.ndarray

    @property
    def label(self) -> str:
        return f"{self.a}-{self.b}"

    @property
    def name(self) -> str:
        """The output's name, ``section_torque_<A>_<B>``."""
        return f"section_torque_{Signals.slice_label(self.a)}_{Signals.slice_label(self.b)}"


def vehicle_sections(vehicle: TorsionVehicle, damping: Damping) -> tuple[Section, ...]:
    """Every section of the vehicle, in the order of its springs (then the dampers no spring joins)."""
    return _sections(vehicle, damping.vehicle_ratio, damping.discrete_dampers)


@functools.lru_cache(maxsize=16)
def _sections(vehicle: TorsionVehicle, ratio: float, discrete_dampers: bool) -> tuple[Section, ...]:
    pairs: dict[tuple[str, str], list[float]] = {}
    for s in vehicle.springs:
        key = (s.b, s.a) if (s.b, s.a) in pairs else (s.a, s.b)  # parallel springs, either way round
        pairs.setdefault(key, [0.0, 0.0])[0] += s.stiffness
    if discrete_dampers:
        for d in vehicle.dampers:
            key = (d.b, d.a) if (d.b, d.a) in pairs else (d.a, d.b)
            pairs.setdefault(key, [0.0, 0.0])[1] += d.coefficient
    index = vehicle.index
    n = len(vehicle.stations)
    modal = vehicle_damping_matrix(vehicle, Damping(vehicle_ratio=ratio, discrete_dampers=False))
    # ψ = K⁺ C_m θ̇: the modal damping's forces routed through the springs (module docstring)
    routed = np.linalg.pinv(vehicle.stiffness_matrix(), hermitian=True) @ modal if ratio > 0 else None
    sections = []
    for (a, b), (k, c) in pairs.items():
        difference = np.zeros(n)
        difference[index[a]], difference[index[b]] = 1.0, -1.0
        angle = k * difference
        rate = c * difference + (angle @ routed if routed is not None else 0.0)
        for row in (angle, rate):
            row.flags.writeable = False
        sections.append(Section(a, b, k, c, angle, rate))
    return tuple(sections)
