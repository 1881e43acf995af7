"""The report's quasi-elastic propellant (eq 2-39): each shear mode keeps the storage modulus G0 + K1 ω^κ at
its own frequency, the static stiffness stays at G0. Not a material law (its answer depends on the modes
used, docs/VALIDATION.md section 2b) and not causal; kept to reproduce the report."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..viscoelastic import ViscoelasticModulus, viscoelastic_frequency
from .base import Materials, PropellantLaw
from .registry import register


@register
@dataclass(frozen=True)
class QuasiElastic(PropellantLaw):
    name = "viscoelastic"
    rank = 1
    label = "viscoelastic (quasi-elastic, eq 2-39)"
    color = "tab:blue"
    needs = "[propellant.viscoelastic] constants"
    per_mode = True

    modulus: ViscoelasticModulus | None = None

    @classmethod
    def from_materials(cls, materials: Materials) -> QuasiElastic | None:
        return None if materials.viscoelastic is None else cls(materials.viscoelastic)

    def mode_frequencies(self, omega, g0):
        return viscoelastic_frequency(np.asarray(omega, dtype=float), g0, self.modulus)

    def complex_modulus(self, omega, g0):
        return None  # a modulus per mode, not a function of the driving frequency

    def storage_modulus(self, omega, g0):
        return g0 + self.modulus.storage(omega)

    def describe(self) -> dict:
        m = self.modulus
        return {
            "law": self.name,
            "storage_coefficient_pa_s_kappa": m.storage_coefficient,
            "storage_exponent": m.storage_exponent,
        }

    def text(self) -> str:
        m = self.modulus
        return (
            f"{self.name} (quasi-elastic, eq 2-39: G′ = G0 + {m.storage_coefficient:.4g} Pa·s^κ ω^κ, "
            f"κ = {m.storage_exponent:g}, at each mode's frequency)"
        )
