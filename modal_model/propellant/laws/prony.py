"""The causal propellant: a Prony series (generalized Maxwell) G(t) = G∞ + Σ g_i exp(−t/τ_i), at the case's
temperature (WLF shift). Its static stiffness is relaxed (G∞), each term a Maxwell branch on the elastic
stiffness's shape; it damps itself, so the [damping] propellant settings do not apply."""

from __future__ import annotations

from dataclasses import dataclass

from ..prony import PronyMaterial, PronySeries
from .base import Materials, PropellantLaw
from .registry import register


@register
@dataclass(frozen=True)
class Prony(PropellantLaw):
    name = "prony"
    rank = 2
    label = "prony (causal)"
    color = "tab:green"
    needs = "a [propellant.prony] section"
    own_loss = True
    temperature_dependent = True

    material: PronyMaterial | None = None
    temperature: float | None = None

    @classmethod
    def from_materials(cls, materials: Materials) -> Prony | None:
        if materials.prony is None:
            return None
        law = cls(materials.prony, materials.temperature)
        _ = law.series  # refuses a temperature outside the WLF data now, naming the field
        return law

    @property
    def series(self) -> PronySeries:
        return self.material.at(self.temperature)

    def static_modulus(self, g0):
        return self.series.long_term_modulus

    def branches(self, g0):
        s = self.series
        return tuple((tau, g / g0) for g, tau in zip(s.moduli, s.times, strict=True))

    def complex_modulus(self, omega, g0):
        return self.series.complex_modulus(omega)

    def storage_modulus(self, omega, g0):
        return self.series.complex_modulus(omega).real

    def at_temperature(self, temperature: float) -> Prony:
        law = Prony(self.material, temperature)
        _ = law.series  # refuses a temperature outside the data
        return law

    def describe(self) -> dict:
        s = self.series
        shift = s.times[0] / self.material.reference.times[0]
        # 12 digits: the kelvin of "-20 degC" is 253.15, not the 253.14999999999998 the offset's sum gives
        temperature = None if self.temperature is None else float(f"{self.temperature:.12g}")
        return {
            "law": self.name,
            "temperature_k": temperature,
            "temperature_c": None if temperature is None else float(f"{temperature - 273.15:.12g}"),
            "wlf_shift": shift,
            "terms": s.n_terms,
            "long_term_modulus_pa": s.long_term_modulus,
            "glassy_modulus_pa": s.glassy_modulus,
        }

    def text(self) -> str:
        record = self.describe()
        if record["temperature_k"] is None:
            return f"{self.name} ({record['terms']} terms)"
        return (
            f"{self.name} at {record['temperature_k'] - 273.15:.1f} °C (WLF shift {record['wlf_shift']:.3g}, "
            f"{record['terms']} terms)"
        )
