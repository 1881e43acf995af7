"""What a dispersion study varies: ``FIELD=DIST(A, B)`` parsed against the case document, sampled, and
written back into a copy of it as a case file would have it."""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass

import numpy as np
import pint

from modal_model import InputError
from modal_model.case.chug import CHUG_UNITS
from modal_model.units import frequency_in, hz_per, is_frequency, number_and_unit, registry

from ..compare import Settings
from ..fields import field_value, summarize, value_fields, write_field
from ..signals import Chug

DISTRIBUTIONS = {
    "normal": "normal(MEAN, SD)",
    "uniform": "uniform(LOW, HIGH)",
    "lognormal": "lognormal(MEDIAN, FACTOR)",
}
#: Not a case-file field: one factor on every spring of [vehicle].
STIFFNESS_SCALE = "vehicle.stiffness_scale"


@dataclass(frozen=True)
class Variation:
    """One varied field: ``field = distribution(a, b)``, with `a`, `b` in `unit`.

    `unit` is the unit the sampled values are written in (and reported in); "" for a plain number. A
    temperature in an offset unit (degC, degF) takes normal or uniform only.
    """

    field: str
    distribution: str
    a: float
    b: float
    unit: str

    @property
    def short_unit(self) -> str:
        return f"{registry().Unit(self.unit):~}".replace(" ", "") if self.unit else "-"

    @property
    def label(self) -> str:
        """The samples.csv column: field and unit."""
        return f"{self.field} [{self.short_unit}]"

    def describe(self) -> str:
        unit = f" {self.short_unit}" if self.unit else ""
        second = unit
        if self.distribution == "lognormal":
            second = ""  # the factor is a plain number
        elif self.distribution == "normal" and self.unit and _offset(registry().Unit(self.unit)):
            second = " K" if self.unit == "degree_Celsius" else " delta_degF"  # a spread, not a temperature
        return f"{self.field} = {self.distribution}({self.a:g}{unit}, {self.b:g}{second})"

    def sample(self, rng: np.random.Generator) -> float:
        if self.distribution == "normal":
            return self.a + self.b * rng.standard_normal()
        if self.distribution == "uniform":
            return self.a + (self.b - self.a) * rng.random()
        return self.a * math.exp(math.log(self.b) * rng.standard_normal())  # lognormal: median, factor

    def write(self, document: dict, value: float) -> None:
        """Put `value` into a shallow copy of a case document, with its unit, as a case file would have it
        (:func:`response.fields.write_field`: the document it was copied from, which the other samples
        share, stays as it was; [chug] may be absent: then a new one)."""
        if self.field != STIFFNESS_SCALE:
            write_field(document, self.field, f"{value!r} {self.unit}" if self.unit else value)


def _chug_defaults() -> dict[str, object]:
    """What a case without [chug] runs: the built-in chug and run settings, as a case file writes them."""
    defaults = {f.name: getattr(Chug(), f.name) for f in dataclasses.fields(Chug)}
    defaults |= {"duration": Settings().duration, "step": Settings().step}
    return {k: f"{v!r} {CHUG_UNITS[k]}" if CHUG_UNITS[k] else v for k, v in defaults.items()}


def _field_value(document: dict, name: str) -> object:
    """The current value of a field of the document, or InputError naming the fields one can vary."""
    if name == STIFFNESS_SCALE:
        if "vehicle" not in document:
            raise InputError("--vary", f"{name}: the case has no [vehicle]")
        return 1.0
    section, _, key = name.partition(".")
    if section == "chug" and key in CHUG_UNITS:  # the built-in value where the case has none
        return document.get("chug", {}).get(key, _chug_defaults()[key])
    try:
        return field_value(document, name, "--vary")
    except InputError as exc:
        if not exc.message.startswith("unknown field"):
            raise
        raise InputError(
            "--vary", f"unknown field {name!r}; fields with a value: {summarize(variable_fields(document))}"
        ) from None


def variable_fields(document: dict) -> list[str]:
    """Every field of the document that holds one number or quantity, and the stiffness scale."""
    found = value_fields({k: v for k, v in document.items() if k != "dispersion"})
    found += [f"chug.{k}" for k in CHUG_UNITS if f"chug.{k}" not in found]
    return [*found, *([STIFFNESS_SCALE] if "vehicle" in document else [])]


def _quantity(text: str, where: str) -> pint.Quantity:
    try:
        value = number_and_unit(str(text))
    except (pint.PintError, ValueError, TypeError, AttributeError, SyntaxError) as exc:
        raise InputError(where, f"cannot read {str(text).strip()!r} as a quantity ({exc})") from None
    if not math.isfinite(float(value.magnitude)):
        raise InputError(where, f"{str(text).strip()!r} is not finite")
    return value


def _offset(unit: pint.Unit) -> bool:
    return str(unit) in ("degree_Celsius", "degree_Fahrenheit")


def _difference_unit(unit: pint.Unit) -> pint.Unit:
    """The unit of a difference of `unit` (5 K of spread is 5 delta_degC around a mean in degC)."""
    ureg = registry()
    return {"degree_Celsius": ureg.delta_degC, "degree_Fahrenheit": ureg.delta_degF}.get(str(unit), unit)


def parse_variation(text: str, document: dict) -> Variation:
    """``NAME=DIST(A, B)`` -> :class:`Variation`, checked against the case document.

    The values take the units the user writes (converted into the first value's unit), which must have the
    dimension of the field's value in the case file; a plain-number field takes plain numbers.
    """
    match = re.fullmatch(r"\s*([\w.\[\]]+)\s*=\s*(\w+)\s*\((.*)\)\s*", text)
    if not match:
        raise InputError(
            "--vary", f"expected NAME=DIST(A, B), e.g. 'chug.frequency=normal(40 Hz, 2 Hz)'; got {text!r}"
        )
    name, kind, arguments = match.groups()
    where = f"--vary {name}"
    if kind not in DISTRIBUTIONS:
        raise InputError(
            where, f"unknown distribution {kind!r}; allowed: {', '.join(DISTRIBUTIONS.values())}"
        )
    parts = [p.strip() for p in arguments.split(",")]
    if len(parts) != 2 or not all(parts):
        raise InputError(where, f"{kind} takes two values: {DISTRIBUTIONS[kind]}")
    current = _field_value(document, name)
    reference = _quantity(current, where) if isinstance(current, str) else registry().Quantity(float(current))
    first, second = (_quantity(p, where) for p in parts)
    if first.dimensionality != reference.dimensionality:
        raise InputError(
            where,
            f"{parts[0]!r} has dimension {first.dimensionality}, but {name} is {reference.dimensionality} "
            f"(the case file has {current!r})",
        )
    unit = first.units
    a = float(first.magnitude)
    frequency = not first.dimensionless and is_frequency(str(unit))
    for part, value in zip(parts, (first, second), strict=True):
        problem = hz_per(str(value.units))[1] if frequency and not value.dimensionless else None
        if problem:
            raise InputError(where, f"{part!r}: {problem}")
    if kind == "lognormal":
        if _offset(unit):
            raise InputError(where, "lognormal needs an absolute scale: give the temperature in K")
        if not second.dimensionless:
            raise InputError(where, f"the FACTOR of lognormal is a plain number >= 1; got {parts[1]!r}")
        b = float(second.magnitude)
        if not (a > 0 and b >= 1):
            raise InputError(
                where, f"lognormal needs MEDIAN > 0 and FACTOR >= 1; got {parts[0]!r}, {parts[1]!r}"
            )
    elif kind == "normal":
        if second.dimensionality != reference.dimensionality:
            raise InputError(
                where,
                f"SD {parts[1]!r} has dimension {second.dimensionality}, not {reference.dimensionality}",
            )
        if frequency:  # by kind: an SD of 5 rad/s around 157 Hz is 0.80 Hz
            b = frequency_in(second, str(unit))
        else:
            spread = registry().Quantity(float(second.magnitude), _difference_unit(second.units))
            b = float(spread.to(_difference_unit(unit)).magnitude)
        if b < 0:
            raise InputError(where, f"SD must be >= 0; got {parts[1]!r}")
    else:
        if second.dimensionality != reference.dimensionality:
            raise InputError(
                where, f"{parts[1]!r} has dimension {second.dimensionality}, not {reference.dimensionality}"
            )
        b = frequency_in(second, str(unit)) if frequency else float(second.to(unit).magnitude)
        if b < a:
            raise InputError(where, f"uniform needs LOW <= HIGH; got {parts[0]!r}, {parts[1]!r}")
    return Variation(name, kind, a, b, "" if first.dimensionless else str(unit))


#: Case fields only some laws' models depend on -> the model parameter they are
#: (:data:`modal_model.tunable.KNOBS`).
MODEL_PARAMETERS = {
    "propellant.temperature": "temperature",
    "damping.vehicle_ratio": "vehicle_damping_ratio",
    "damping.propellant_ratio": "propellant_damping_ratio",
}


def ignored_fields(case, variations, assumption: str) -> tuple[str, ...]:
    """The varied fields `assumption`'s model does not depend on (the temperature of a law without one, a
    propellant damping ratio a law does not take): its model is the same whatever their values, and a
    study builds it once."""
    from modal_model.tunable import KNOBS  # the models' modules: only when a study is made

    law = case.laws()[assumption]
    return tuple(
        v.field
        for v in variations
        if v.field in MODEL_PARAMETERS and KNOBS[MODEL_PARAMETERS[v.field]].refusal(case, law) is not None
    )


#: Fields that shape the grain's mesh (its bore, its size, where it is bonded): varied, every sample meshes
#: the continuum or solid grain again; any other field reuses one mesh, rescaled to the sample's material
#: (:meth:`modal_model.grain.continuum.GrainReduction.scaled`).
GRAIN_GEOMETRY = ("coupling.", "propellant.outer_radius", "propellant.inner_radius", "propellant.length",
                  "vehicle.stations")  # fmt: skip


def grain_geometry_fields(variations) -> tuple[str, ...]:
    """The varied fields that change a continuum or solid grain's mesh."""
    return tuple(v.field for v in variations if v.field.startswith(GRAIN_GEOMETRY))
