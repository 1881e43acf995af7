"""The parameters a case's model can take over a range (``--tunable``): how each acts on a case, where it
is allowed, and the parametric model of a case over their box (:mod:`modal_model.statespace.parametric`
does the reduction; this module builds the full models it trains on)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .case import Case
from .coupled.damping import ModalRatio
from .errors import InputError, require
from .models import FULL, full_torsion_model
from .statespace.parametric import RANGE_SLACK, ParametricModel, TunableParameter, train
from .units import quantity_in, temperature_in


@dataclass(frozen=True)
class Knob:
    """A case value that can be a parameter: what it is called, how it acts and where it is allowed."""

    name: str
    description: str
    unit: str
    display_unit: str | None
    kind: str

    def refusal(self, case: Case, law) -> str | None:
        """Why `case` under `law` does not have this parameter (None: it has)."""
        if self.name == "temperature":
            return (
                None if law.temperature_dependent else f"not a parameter of the {law.name} law (only prony's)"
            )
        if self.name == "propellant_damping_ratio":
            damping = case.damping
            if law.own_loss or not law.deformable:
                return f"the {law.name} law takes no propellant damping ({damping.for_law(law).text()})"
            if damping.propellant.kind not in ("none", "ratio"):
                return f"the case damps the propellant by {damping.propellant.kind!r}, not by a ratio"
        return None

    def start(self, case: Case) -> float:
        """The case's value (a temperature not given: the Prony terms' reference; no Prony data: NaN)."""
        if self.name == "temperature":
            if case.temperature is not None:
                return float(case.temperature)
            prony = getattr(case.materials, "prony", None)
            return float(prony.wlf.reference_temperature) if prony is not None and prony.wlf else float("nan")
        if self.name == "vehicle_damping_ratio":
            return case.damping.vehicle_ratio
        return getattr(case.damping.propellant, "ratio", 0.0)

    def read(self, value: object, field: str) -> float:
        """A value of this parameter in its unit: a temperature a number in K or with units (``"-40 degC"``),
        a ratio a number or with units (``"2 %"``)."""
        if self.unit == "K":
            return temperature_in(value, field)
        return quantity_in(value, "dimensionless", field, positive=False)

    def bounds(self, case: Case) -> tuple[float, float]:
        """The values the case allows (the WLF data's range; a ratio in [0, 1))."""
        if self.name == "temperature":
            return case.materials.prony.wlf.valid_range
        return 0.0, np.nextafter(1.0, 0.0)

    def apply(self, case: Case, value: float) -> Case:
        """`case` with this value."""
        if self.name == "temperature":
            return case.with_temperature(value)
        damping = case.damping
        if self.name == "vehicle_damping_ratio":
            return case.with_section("damping", dataclasses.replace(damping, vehicle_ratio=value))
        return case.with_section("damping", dataclasses.replace(damping, propellant=ModalRatio(value)))

    def parameter(self, case: Case, low: float, high: float, start: float) -> TunableParameter:
        constants = (0.0, 0.0, 0.0)
        if self.kind == "inverse_wlf_shift":
            wlf = case.materials.prony.wlf
            constants = (wlf.c1, wlf.c2, wlf.reference_temperature)
        return TunableParameter(
            self.name,
            self.description,
            self.unit,
            self.display_unit,
            float(start),
            float(low),
            float(high),
            self.kind,
            constants,
        )


#: The parameters a model can take (``--tunable NAME=LOW..HIGH``).
KNOBS = {
    k.name: k
    for k in (
        Knob(
            "temperature",
            "propellant temperature (shifts the Prony relaxation times by the WLF factor a_T)",
            "K",
            "degC",
            "inverse_wlf_shift",
        ),
        Knob(
            "vehicle_damping_ratio", "modal damping ratio of every elastic vehicle mode", "", None, "linear"
        ),
        Knob("propellant_damping_ratio", "damping ratio of every propellant shear mode", "", None, "linear"),
    )
}


def parametric_model(
    case: Case,
    assumption: str,
    ranges: Mapping[str, tuple[float, float]],
    *,
    tolerance: float | None = None,
    training: int | None = None,
    held_out: int | None = None,
    options=None,
) -> ParametricModel:
    """The reduced model of `case` under `assumption`, right over the box `ranges` (name -> (low, high) in
    the parameter's unit; names of :data:`KNOBS`), its start values the case's
    (:func:`modal_model.statespace.parametric.train` says how it is trained and measured).

    Parameters
    ----------
    case : Case
    assumption : str
        The propellant law.
    ranges : mapping
        Parameter name -> (low, high): ``temperature`` (numbers in K, or with units: ``("-40 degC",
        "60 degC")``), ``vehicle_damping_ratio``, ``propellant_damping_ratio`` (numbers, or ``"2 %"``);
        :data:`KNOBS` lists them.
    tolerance : float, optional
        The error asked of the model at held-out points, relative to each output's peak.
    training, held_out : int, optional
        Training candidates and held-out check points.
    options : ModelOptions, optional
        How each full model is built.

    Returns
    -------
    ParametricModel
        Its ``tunable`` goes to :func:`fmu_build.build_fmu`.

    Raises
    ------
    InputError
        For a parameter the law or case does not have, a range with low >= high or outside the values the
        case allows (the WLF data, a ratio in [0, 1)), or an undamped model with a damping parameter.
    """
    require(case, Case, "case", "a Case (load_case)")
    options = FULL if options is None else options
    law = case.laws().get(assumption)
    if law is None:
        raise InputError("--assumption", f"the case has no {assumption} law")
    if not isinstance(ranges, Mapping) or not ranges:
        raise InputError("--tunable", f"give at least one parameter as {{NAME: (LOW, HIGH)}}; got {ranges!r}")
    ranges = {name: read_range(name, pair) for name, pair in ranges.items()}
    knobs = [_checked(case, law, name, low, high, options) for name, (low, high) in ranges.items()]

    def full(point: tuple[float, ...]):
        sample = case
        for knob, value in zip(knobs, point, strict=True):
            sample = knob.apply(sample, value)
        return full_torsion_model(sample, assumption, options)

    parameters = [k.parameter(case, *ranges[k.name], k.start(case)) for k in knobs]
    return train(full, parameters, tolerance=tolerance, training=training, held_out=held_out)


def read_range(name: object, pair: object) -> tuple[float, float]:
    """(low, high) of the parameter `name` in its unit, from numbers or values with units
    (:meth:`Knob.read`)."""
    knob = KNOBS.get(name) if isinstance(name, str) else None
    if knob is None:
        raise InputError("--tunable", f"unknown parameter {name!r}; allowed: {', '.join(KNOBS)}")
    if isinstance(pair, str) or not (isinstance(pair, tuple | list) and len(pair) == 2):
        raise InputError("--tunable", f"{name}: give the range as (LOW, HIGH); got {pair!r}")
    low, high = (knob.read(v, f"--tunable {name}") for v in pair)
    return low, high


def _checked(case: Case, law, name: str, low: float, high: float, options) -> Knob:
    """The knob `name`, or InputError if the case, the law or the range does not allow it."""
    knob = KNOBS.get(name)
    if knob is None:
        raise InputError("--tunable", f"unknown parameter {name!r}; allowed: {', '.join(KNOBS)}")
    why = knob.refusal(case, law)
    if why is None and options.undamped and knob.kind == "linear":
        why = "the model is undamped (--undamped)"
    if why is not None:
        raise InputError("--tunable", f"{name}: {why}")
    if not low < high:
        raise InputError(
            "--tunable", f"{name}: the range needs min < max; got {_range_text(knob, low, high)}"
        )
    allowed = knob.bounds(case)
    if low < allowed[0] - RANGE_SLACK * abs(allowed[0]) or high > allowed[1] + RANGE_SLACK * abs(allowed[1]):
        what = "the WLF data range" if knob.name == "temperature" else "[0, 1)"
        raise InputError(
            "--tunable",
            f"{name}: {_range_text(knob, low, high)} lies outside {what} {_range_text(knob, *allowed)}",
        )
    return knob


def _range_text(knob: Knob, low: float, high: float) -> str:
    if knob.unit == "K":
        return f"{low - 273.15:.1f} to {high - 273.15:.1f} degC"
    return f"{low:g} to {high:g}"
