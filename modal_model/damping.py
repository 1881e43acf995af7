"""Damping of the coupled system, applied in component coordinates (report eqs 3-20..3-23, 3-42).

Every option is optional and explicit; with all of them zero the model is the report's undamped system.

* vehicle: one modal damping ratio ζ for every elastic mode of the bare vehicle, as one physical matrix
  on its stations (:func:`vehicle_damping_matrix`), plus the discrete dampers of the vehicle model: the
  same structural damping whatever the propellant assumption or basis;
* propellant, per shear mode of the basis in use, one of
  - ``"none"``;
  - ``"ratio"``: one modal damping ratio for every shear mode, c_n = 2 ζ ω_n M_n (a modal law: which
    modes carry it depends on the basis);
  - ``"loss-modulus"``: ζ_n = η_n / 2 with the loss factor η_n = G2(ω_n) / (G0 + G1(ω_n)) at each mode's
    frequency under the assumption in use (G1 = 0 for the elastic propellant), beyond the report;
  - ``"kelvin-voigt"``: a material law, G* = G0 + iω η_v, i.e. damping (η_v / G0) times the elastic
    propellant stiffness: the same in every basis and in the exact reference;
  - ``"coefficients"``: the report's k_n [N·s/m²] of the dissipation function F = ½ ∫ Σ k_n (ȧ_n p_n)² dr
    (eq 3-23) of its free-free modes, i.e. a generalized damping k_n ∫ p_n² dr (the term of eq 3-42).

Damping is *not* diagonalized: the matrices are carried through the constraint and through the system's
undamped modal basis, so non-proportional damping (different ratios in the two components, discrete
dampers) is represented exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

from .errors import InputError
from .propellant import ShearModes
from .units import require_finite
from .vehicle import TorsionVehicle, vehicle_modes
from .viscoelastic import ViscoelasticModulus, loss_factor

PropellantDamping = Literal["none", "ratio", "loss-modulus", "kelvin-voigt", "coefficients"]
PROPELLANT_DAMPING: tuple[str, ...] = get_args(PropellantDamping)


@dataclass(frozen=True)
class Damping:
    """Damping settings (SI; ratios dimensionless).

    Parameters
    ----------
    vehicle_ratio : float
        Modal damping ratio of every elastic vehicle mode, in [0, 1).
    propellant : {"none", "ratio", "loss-modulus", "kelvin-voigt", "coefficients"}
        How the propellant shear modes are damped.
    propellant_ratio : float
        Modal damping ratio of every elastic shear mode (``propellant="ratio"``), in [0, 1).
    propellant_viscosity : float
        η_v [Pa·s] of a Kelvin–Voigt material, G* = G0 + iω η_v (``propellant="kelvin-voigt"``): damping
        proportional to the propellant's elastic stiffness, the same law in every basis and in the exact
        reference.
    propellant_coefficients : tuple of float
        The report's k_n [N·s/m²] per shear mode, rigid rotation first (``"coefficients"``); modes beyond
        the list are undamped.
    discrete_dampers : bool
        Include the vehicle model's discrete dampers.
    """

    vehicle_ratio: float = 0.0
    propellant: PropellantDamping = "none"
    propellant_ratio: float = 0.0
    propellant_viscosity: float = 0.0
    propellant_coefficients: tuple[float, ...] = ()
    discrete_dampers: bool = True

    def __post_init__(self) -> None:
        for name in ("vehicle_ratio", "propellant_ratio"):
            value = require_finite(getattr(self, name), f"damping.{name}", positive=False, minimum=0.0)
            if value >= 1.0:
                raise InputError(f"damping.{name}", f"must lie in [0, 1); got {value}")
        if self.propellant not in PROPELLANT_DAMPING:
            raise InputError(
                "damping.propellant",
                f"unknown {self.propellant!r}; allowed: {', '.join(PROPELLANT_DAMPING)}",
            )
        require_finite(self.propellant_viscosity, "damping.propellant_viscosity", positive=False, minimum=0.0)
        object.__setattr__(self, "propellant_coefficients", tuple(self.propellant_coefficients))
        for k, value in enumerate(self.propellant_coefficients):
            require_finite(value, f"damping.propellant_coefficients[{k}]", positive=False, minimum=0.0)

    @property
    def is_zero(self) -> bool:
        return self.vehicle_ratio == 0.0 and self.propellant == "none"

    def describe(self) -> dict:
        """The settings as plain data (for reports and FMU metadata)."""
        return {
            "vehicle_ratio": self.vehicle_ratio,
            "propellant": self.propellant,
            "propellant_ratio": self.propellant_ratio,
            "propellant_viscosity_pa_s": self.propellant_viscosity,
            "propellant_coefficients_n_s_m2": list(self.propellant_coefficients),
            "discrete_dampers": self.discrete_dampers,
        }


UNDAMPED = Damping(discrete_dampers=False)


def vehicle_damping_matrix(vehicle: TorsionVehicle, damping: Damping) -> np.ndarray:
    """The vehicle's damping as a physical matrix over its stations [N·m·s/rad].

    Modal damping ζ on every elastic mode of the *bare* vehicle (without propellant),
    C = M Φᵀ diag(2ζ ω_i / I_Vi) Φ M over all its modes, plus the discrete dampers. Defined once on the
    structure, so every propellant assumption and basis, and the exact reference, see the same damping.
    """
    c = np.zeros((len(vehicle.stations),) * 2)
    if damping.vehicle_ratio > 0.0:
        modes = vehicle_modes(vehicle)
        weighted = modes.shapes * vehicle.inertias[None, :]  # rows ζ_iᵀ M
        per_mode = 2.0 * damping.vehicle_ratio * modes.omega / modes.generalized_inertia
        c += weighted.T @ (per_mode[:, None] * weighted)
    if damping.discrete_dampers and vehicle.dampers:
        c += vehicle.damping_matrix()
    return c


def propellant_modal_damping(
    damping: Damping,
    modes: ShearModes,
    omega: np.ndarray,
    shear_modulus: float,
    viscoelastic: ViscoelasticModulus | None,
    storage: bool,
    share: float = 1.0,
) -> np.ndarray:
    """Damping per unit generalized mass, 2 ζ_n ω_n [1/s], of each shear mode of one slice.

    Multiplied by a coordinate's generalized mass it gives that coordinate's damping coefficient, whatever
    the mode shapes' normalization.

    Parameters
    ----------
    omega : numpy.ndarray
        The component frequencies in use (elastic or viscoelastic) [rad/s].
    storage : bool
        True for the viscoelastic assumption: the loss factor divides by G0 + G1(ω).
    share : float
        The slice's share of the propellant length: the report's F (eq 3-23) carries no length, so its
        k_n describe the whole cylinder and each slice takes its share of them.
    """
    if damping.propellant == "none":
        return np.zeros(modes.n_modes)
    if damping.propellant == "ratio":
        return 2.0 * damping.propellant_ratio * omega
    if damping.propellant == "loss-modulus":
        if viscoelastic is None or viscoelastic.loss_coefficient == 0.0:
            raise InputError(
                "damping.propellant",
                "loss-modulus damping needs loss_coefficient in [propellant.viscoelastic]",
            )
        if storage:
            eta = loss_factor(omega, shear_modulus, viscoelastic)
        else:
            eta = np.where(omega > 0.0, viscoelastic.loss(omega) / shear_modulus, 0.0)
        return eta * omega  # 2 ζ ω with ζ = η/2
    if damping.propellant == "kelvin-voigt":
        return modes.omega**2 * damping.propellant_viscosity / shear_modulus  # C = (η_v / G0) K_elastic
    k = np.zeros(modes.n_modes)
    given = np.asarray(damping.propellant_coefficients[: modes.n_modes], dtype=float)
    k[: given.size] = given
    c = modes.cylinder
    x, w = np.polynomial.legendre.leggauss(200)
    r = c.inner_radius + 0.5 * c.thickness * (x + 1.0)
    integral = (modes.shape(r) ** 2 * (0.5 * c.thickness * w)).sum(axis=1)  # ∫ p_n² dr
    return share * k * integral / modes.generalized_mass  # eq 3-23: k_n ∫ p_n² dr per M_Fn
