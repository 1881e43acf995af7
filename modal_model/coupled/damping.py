"""Damping of the coupled system (report eqs 3-20..3-23, 3-42): the vehicle's and the propellant's.

Every option is optional and explicit; with all of them zero the model is the report's undamped system.

* vehicle: one modal damping ratio ζ for every elastic mode of the bare vehicle, as one physical matrix
  on its stations (:func:`vehicle_damping_matrix`), plus the discrete dampers of the vehicle model: the
  same structural damping whatever the propellant law or basis;
* propellant: one kind of :data:`PROPELLANT_DAMPING` (a type each, registered below), per shear mode of the
  basis in use or as a matrix on the continuum grain:

  - ``none``;
  - ``ratio``: one modal damping ratio for every shear mode, c_n = 2 ζ ω_n M_n (a modal law: which
    modes carry it depends on the basis);
  - ``loss-modulus``: ζ_n = η_n / 2 with the loss factor η_n = G2(ω_n) / G′(ω_n) at each mode's
    frequency, G′ the law's storage modulus (G0, or G0 + G1(ω) for the quasi-elastic law), beyond the
    report;
  - ``kelvin-voigt``: a material law, G* = G0 + iω η_v, i.e. damping (η_v / G0) times the elastic
    propellant stiffness: the same in every basis and in the exact reference;
  - ``coefficients``: the report's k_n [N·s/m²] of the dissipation function F = ½ ∫ Σ k_n (ȧ_n p_n)² dr
    (eq 3-23) of its free-free modes, i.e. a generalized damping k_n ∫ p_n² dr (the term of eq 3-42).

A law that damps itself (:attr:`modal_model.propellant.laws.PropellantLaw.own_loss`, the Prony series) takes
no propellant damping: the material's loss is all there is. Damping is *not* diagonalized: the matrices are
carried through the constraint and through the system's undamped modal basis, so non-proportional damping
(different ratios in the two components, discrete dampers) is represented exactly.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..errors import InputError
from ..units import require_finite
from ..vehicle import TorsionVehicle, vehicle_modes


@dataclass(frozen=True)
class PropellantDamping:
    """No propellant damping; each kind overrides what it does (`kind`: its case-file name)."""

    kind: ClassVar[str] = "none"
    #: The slice bases the kind is defined for, and whether it applies to the continuum grain.
    bases: ClassVar[tuple[str, ...]] = ("fixed-interface", "free-free")
    continuum: ClassVar[bool] = True

    def per_mode(self, system, law, modes, omega: np.ndarray, share: float) -> np.ndarray:
        """2 ζ_n ω_n [1/s] of each shear mode of one slice (`omega`: the law's mode frequencies).

        Multiplied by a coordinate's generalized mass it gives that coordinate's damping coefficient,
        whatever the mode shapes' normalization.
        """
        return np.zeros(modes.n_modes)

    def grain(self, system, stiffness: np.ndarray, n_stations: int, omega: np.ndarray) -> np.ndarray:
        """The continuum grain's damping in its Craig–Bampton coordinates (`stiffness` at G0, `omega` the
        fixed-interface modes' frequencies)."""
        return np.zeros_like(stiffness)

    def describe(self) -> dict:
        return {"propellant": self.kind}

    def text(self) -> str:
        """The kind in words, for a report."""
        return "propellant undamped"


@dataclass(frozen=True)
class ModalRatio(PropellantDamping):
    """One damping ratio on every shear mode (and the continuum's fixed-interface modes)."""

    kind: ClassVar[str] = "ratio"
    ratio: float = 0.0

    def __post_init__(self) -> None:
        _ratio(self.ratio, "damping.propellant_ratio")

    def per_mode(self, system, law, modes, omega, share):
        return 2.0 * self.ratio * omega

    def grain(self, system, stiffness, n_stations, omega):
        return np.diag(np.concatenate([np.zeros(n_stations), 2.0 * self.ratio * omega]))

    def describe(self) -> dict:
        return {"propellant": self.kind, "propellant_ratio": self.ratio}

    def text(self) -> str:
        return f"propellant ζ {self.ratio:g} on every shear mode"


@dataclass(frozen=True)
class LossModulus(PropellantDamping):
    """ζ_n = G2(ω_n) / (2 G′(ω_n)) with the loss law of [propellant.viscoelastic]."""

    kind: ClassVar[str] = "loss-modulus"
    continuum: ClassVar[bool] = False

    def per_mode(self, system, law, modes, omega, share):
        visco = system.materials.viscoelastic
        if visco is None or visco.loss_coefficient == 0.0:
            raise InputError(
                "damping.propellant",
                "loss-modulus damping needs loss_coefficient in [propellant.viscoelastic]",
            )
        g0 = system.propellant.shear_modulus
        eta = np.where(omega > 0.0, visco.loss(omega) / law.storage_modulus(omega, g0), 0.0)
        return eta * omega  # 2 ζ ω with ζ = η/2

    def text(self) -> str:
        return "propellant ζ = G″/(2G′) of [propellant.viscoelastic] at each shear mode"


@dataclass(frozen=True)
class KelvinVoigt(PropellantDamping):
    """G* = G0 + iω η_v: damping (η_v / G0) times the elastic stiffness, in any basis."""

    kind: ClassVar[str] = "kelvin-voigt"
    viscosity: float = 0.0

    def __post_init__(self) -> None:
        require_finite(self.viscosity, "damping.propellant_viscosity", positive=False, minimum=0.0)

    def per_mode(self, system, law, modes, omega, share):
        return modes.omega**2 * self.viscosity / system.propellant.shear_modulus

    def grain(self, system, stiffness, n_stations, omega):
        return stiffness * self.viscosity / system.propellant.shear_modulus

    def describe(self) -> dict:
        return {"propellant": self.kind, "propellant_viscosity_pa_s": self.viscosity}

    def text(self) -> str:
        return f"Kelvin–Voigt propellant, viscosity {self.viscosity:g} Pa·s"


@dataclass(frozen=True)
class Coefficients(PropellantDamping):
    """The report's k_n [N·s/m²] of its free-free modes (eq 3-23), rigid rotation first."""

    kind: ClassVar[str] = "coefficients"
    bases: ClassVar[tuple[str, ...]] = ("free-free",)
    continuum: ClassVar[bool] = False
    coefficients: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "coefficients", tuple(self.coefficients))
        for k, value in enumerate(self.coefficients):
            require_finite(value, f"damping.propellant_coefficients[{k}]", positive=False, minimum=0.0)

    def per_mode(self, system, law, modes, omega, share):
        k = np.zeros(modes.n_modes)
        given = np.asarray(self.coefficients[: modes.n_modes], dtype=float)
        k[: given.size] = given
        c = modes.cylinder
        x, w = np.polynomial.legendre.leggauss(200)
        r = c.inner_radius + 0.5 * c.thickness * (x + 1.0)
        integral = (modes.shape(r) ** 2 * (0.5 * c.thickness * w)).sum(axis=1)  # ∫ p_n² dr
        # The report's F carries no length: its k_n describe the whole cylinder, each slice takes its share.
        return share * k * integral / modes.generalized_mass  # eq 3-23: k_n ∫ p_n² dr per M_Fn

    def describe(self) -> dict:
        return {"propellant": self.kind, "propellant_coefficients_n_s_m2": list(self.coefficients)}

    def text(self) -> str:
        return f"the report's k_n (eq 3-23) on {len(self.coefficients)} free-free shear modes"


#: Propellant damping kinds by their case-file name.
PROPELLANT_DAMPING: dict[str, type[PropellantDamping]] = {
    kind.kind: kind for kind in (PropellantDamping, ModalRatio, LossModulus, KelvinVoigt, Coefficients)
}


def _ratio(value: float, field: str) -> float:
    value = require_finite(value, field, positive=False, minimum=0.0)
    if value >= 1.0:
        raise InputError(field, f"must lie in [0, 1); got {value}")
    return value


@dataclass(frozen=True, kw_only=True)
class Damping:
    """Damping settings (SI; ratios dimensionless).

    Parameters
    ----------
    vehicle_ratio : float
        Modal damping ratio of every elastic vehicle mode, in [0, 1).
    propellant : PropellantDamping
        How the propellant is damped (:data:`PROPELLANT_DAMPING`); ignored by a law with its own loss.
    discrete_dampers : bool
        Include the vehicle model's discrete dampers.
    """

    vehicle_ratio: float = 0.0
    propellant: PropellantDamping = field(default_factory=PropellantDamping)
    discrete_dampers: bool = True

    def __post_init__(self) -> None:
        _ratio(self.vehicle_ratio, "damping.vehicle_ratio")
        if not isinstance(self.propellant, PropellantDamping):
            raise InputError(
                "damping.propellant",
                f"must be one of {', '.join(PROPELLANT_DAMPING)}; got {self.propellant!r}",
            )

    def for_law(self, law) -> PropellantDamping:
        """The propellant damping that acts under `law`: none for a rigid one or one with its own loss."""
        return PropellantDamping() if (law.own_loss or not law.deformable) else self.propellant

    def check(self, law, basis: str, coupling_model: str) -> None:
        """Refuse a propellant damping the model cannot take (naming the field)."""
        kind = self.for_law(law)
        if coupling_model != "slices" and not kind.continuum:
            raise InputError(
                "damping.propellant",
                f"{kind.kind!r} damping is defined per slice mode; the grain takes "
                + ", ".join(k for k, c in PROPELLANT_DAMPING.items() if c.continuum),
            )
        if coupling_model == "slices" and basis not in kind.bases:
            raise InputError(
                "damping.propellant",
                f"{kind.kind!r} damping is defined for the {' and '.join(kind.bases)} basis only; use "
                f"--basis {kind.bases[0]} or another propellant damping",
            )

    @property
    def is_zero(self) -> bool:
        return self.vehicle_ratio == 0.0 and self.propellant.kind == "none"

    def text(self, law=None) -> str:
        """The damping applied (under `law`), in words: what report.md's settings table shows."""
        vehicle = (
            f"vehicle ζ {self.vehicle_ratio:g} on every elastic mode"
            if self.vehicle_ratio > 0
            else "vehicle modes undamped"
        )
        dampers = "discrete dampers in" if self.discrete_dampers else "no discrete dampers"
        if law is not None and law.own_loss:
            propellant = f"propellant: the {law.name} material's own loss"
        elif law is not None and not law.deformable:
            propellant = "propellant rigid (no shear, no damping)"
        else:
            propellant = self.propellant.text()
        return f"{vehicle}; {dampers}; {propellant}"

    def describe(self, law=None) -> dict:
        """The damping applied (under `law`, if given: a law with its own loss shows its material loss
        instead of the case's propellant settings)."""
        out = {"vehicle_ratio": self.vehicle_ratio, "discrete_dampers": self.discrete_dampers}
        if law is not None and law.own_loss:
            return out | {"propellant": f"the {law.name} material's own loss"}
        if law is not None and not law.deformable:
            return out | {"propellant": "none (rigid)"}
        return out | self.propellant.describe()


UNDAMPED = Damping(discrete_dampers=False)


def vehicle_damping_matrix(vehicle: TorsionVehicle, damping: Damping) -> np.ndarray:
    """The vehicle's damping as a physical matrix over its stations [N·m·s/rad].

    Modal damping ζ on every elastic mode of the *bare* vehicle (without propellant),
    C = M Φᵀ diag(2ζ ω_i / I_Vi) Φ M over all its modes, plus the discrete dampers. Defined once on the
    structure, so every propellant law and basis, and the exact reference, see the same damping. Kept for
    the last few vehicles (read only): every law of a study's sample damps the same vehicle.
    """
    return _vehicle_damping(vehicle, damping.vehicle_ratio, damping.discrete_dampers)


@functools.lru_cache(maxsize=16)
def _vehicle_damping(vehicle: TorsionVehicle, ratio: float, discrete_dampers: bool) -> np.ndarray:
    c = np.zeros((len(vehicle.stations),) * 2)
    if ratio > 0.0:
        modes = vehicle_modes(vehicle)
        weighted = modes.shapes * vehicle.inertias[None, :]  # rows ζ_iᵀ M
        per_mode = 2.0 * ratio * modes.omega / modes.generalized_inertia
        c += weighted.T @ (per_mode[:, None] * weighted)
    if discrete_dampers and vehicle.dampers:
        c += vehicle.damping_matrix()
    c.flags.writeable = False
    return c
