"""The solid grain's bond shear stress over the whole bonded face, in steady state at one driving
frequency: where on the case the bond is loaded most (the state-space outputs give each station's mean).

The coupled model is solved at s = iω for the input torque's amplitude (its damping and, for a Prony law,
its Maxwell branches as complex stiffness), its grain coordinates expanded to the FE unknowns, and the
bond traction recovered from the bonded nodes' reactions (:func:`modal_model.grain.solid_fields.bond_stress`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modal_model import Case, InputError
from modal_model.coupled.assembly import assemble
from modal_model.coupled.damping import UNDAMPED
from modal_model.grain.solid_fields import BondStress, bond_stress
from modal_model.models import ModelOptions

#: The ends' zone left out of the peak [fraction of the grain's length]: where the bonded face meets a free
#: end the stress is singular (the peak there grows with every refinement).
END_ZONE = 0.05


@dataclass(frozen=True, eq=False)
class BondStressAnswer:
    """The bond shear stress of one law at one frequency (result object)."""

    case: str
    assumption: str
    frequency_hz: float
    amplitude: float
    stress: BondStress
    length: float

    @property
    def peak(self) -> tuple[float, float, float]:
        """(|τ| [Pa], x [m] from the grain's aft end, θ [rad]) away from the ends (:data:`END_ZONE`)."""
        return self.stress.peak(END_ZONE * self.length)

    def record(self) -> dict:
        peak, x, theta = self.peak
        ring = np.abs(self.stress.stress)
        middle = self.stress.x[np.argmin(np.abs(self.stress.x - 0.5 * self.length))]
        around = np.abs(self.stress.stress[np.isclose(self.stress.x, middle)])
        return {
            "frequency_hz": self.frequency_hz,
            "input_amplitude_n_m": self.amplitude,
            "peak_pa": peak,
            "peak_x_m": x,
            "peak_theta_deg": float(np.degrees(theta)),
            "mean_abs_pa": float(ring.mean()),
            "peak_over_mean": peak / float(ring.mean()) if ring.mean() > 0 else None,
            "ends_left_out_m": END_ZONE * self.length,
            "mid_ring_peak_over_mean": float(around.max() / around.mean()) if around.mean() > 0 else None,
        }


def bond_stress_at(
    case: Case, assumption: str, frequency_hz: float, amplitude: float, options: ModelOptions | None = None
) -> BondStressAnswer:
    """The bond shear stress over the solid grain's bonded face, for an input torque of `amplitude` [N·m]
    at `frequency_hz` at the case's input station (module docstring)."""
    options = options or ModelOptions()
    system = case.require_system()
    if system.coupling_model != "solid":
        raise InputError(
            "coupling.model", 'the bond stress over the face needs the solid grain (model = "solid")'
        )
    signals = case.require_signals()
    coupled = assemble(
        system,
        assumption,
        case.basis if options.basis is None else options.basis,
        propellant_modes=options.propellant_modes,
        vehicle_modes_count=options.vehicle_modes,
        damping=UNDAMPED if options.undamped else case.damping,
    )
    if coupled.grain_field is None or coupled.constraint.shape[0]:
        raise InputError(
            "assumption", f"{assumption}: the grain is rigid in shear; its bond stress is its inertia's"
        )
    w = 2.0 * np.pi * frequency_hz
    matrix = coupled.stiffness - w**2 * coupled.mass + 1j * w * coupled.damping
    for tau, k in coupled.relaxation:
        matrix = matrix + (np.diag(k) if k.ndim == 1 else k) * (1j * w * tau / (1.0 + 1j * w * tau))
    station = system.vehicle.index[signals.input_station]
    z = np.linalg.solve(matrix, coupled.vehicle[station] * amplitude)
    g0 = system.propellant.shear_modulus
    modulus = coupled.law.complex_modulus(w, g0)
    ratio = 1.0 if modulus is None else complex(np.asarray(modulus).ravel()[0]) / g0
    stress = bond_stress(coupled.grain.fe, coupled.grain_field @ z, w, ratio)
    return BondStressAnswer(case.name, assumption, frequency_hz, amplitude, stress, system.grain().length)
