"""A study over tunable parameters only: one parametric model per law, built once, instead of a model per
sample.

When every varied field is a tunable parameter (:data:`TUNABLE_FIELDS`: the propellant's temperature, the
vehicle's and the propellant's damping ratios) or a chug or run setting, a law's model at each sample is
the parametric model of :mod:`modal_model.statespace.parametric` at the sample's values: A and C affine in
them, exact in its structure, its error measured against the full model over the box of the sampled values
(held-out points) and, as on every reduced route, on the study's checked samples against their exact route.
A law whose model does not depend on the varied parameters (the elastic law in a temperature study) runs
one model for every sample. The parametric model is built in the study's own process and travels to the
workers as plain arrays; it pays above :data:`PARAMETRIC_SAMPLES` samples (atlas-fire's prony law over
-40..60 degC: 20 s to build, then 18 ms a sample against 170 ms rebuilding each; `make bench`).
"""

from __future__ import annotations

import time as clock
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from modal_model import Case
from modal_model.models import ModelOptions
from modal_model.statespace.parametric import KNOBS, TunableParameter, parametric_model
from modal_model.units import registry

from .variations import Variation

#: Case fields a study can vary as parameters of one model -> the parameter (modal_model's KNOBS).
TUNABLE_FIELDS = {
    "propellant.temperature": "temperature",
    "damping.vehicle_ratio": "vehicle_damping_ratio",
    "damping.propellant_ratio": "propellant_damping_ratio",
}
#: Fewer samples than this rebuild each sample's model (the parametric model's training costs more).
PARAMETRIC_SAMPLES = 200
#: The parametric model's held-out points (the study's checked samples measure it too).
HELD_OUT = 4


@dataclass(frozen=True, eq=False)
class ParametricRoute:
    """One law's parametric model as plain arrays (picklable), and which variation feeds each parameter.

    Attributes
    ----------
    outputs : tuple of Output
        The model's outputs (:mod:`modal_model.statespace.outputs`).
    names : tuple of str
        Their names, in order.
    states : int
    arrays : dict
        ``A_constant``, ``A_terms``, ``B``, ``C_constant``, ``C_terms``, ``D``
        (:meth:`~modal_model.statespace.parametric.TunableStateSpace.arrays`).
    parameters : tuple of TunableParameter
    fields : tuple of int
        Per parameter, the index of its variation.
    units : tuple of str
        Per parameter, its variation's unit (converted to the parameter's SI unit).
    record : dict
        The model's record (training, held-out error) and its build time.
    """

    outputs: tuple
    names: tuple[str, ...]
    states: int
    arrays: dict = field(repr=False)
    parameters: tuple[TunableParameter, ...]
    fields: tuple[int, ...]
    units: tuple[str, ...]
    record: dict = field(default_factory=dict)

    def matrices(self, inputs: Sequence[float]) -> tuple[np.ndarray, ...]:
        """(A, B, C, D) at a sample's inputs (in the variations' units)."""
        arrays = self.arrays
        a, c = arrays["A_constant"].copy(), arrays["C_constant"].copy()
        for k, parameter in enumerate(self.parameters):
            f = parameter.coefficient(_si(inputs[self.fields[k]], self.units[k], parameter.unit))
            a += f * arrays["A_terms"][k]
            c += f * arrays["C_terms"][k]
        return a, arrays["B"], c, arrays["D"]


def _si(value: float, unit: str, target: str) -> float:
    """A sampled value in its variation's unit (degC for a temperature, say) in the parameter's SI unit."""
    if not unit or not target:
        return float(value)
    return float(registry().Quantity(value, unit).to(target).magnitude)


def _knob(variation: Variation) -> str | None:
    return TUNABLE_FIELDS.get(variation.field)


def ignored_fields(case: Case, variations: Sequence[Variation], assumption: str) -> tuple[str, ...]:
    """The varied tunable fields `assumption`'s model does not depend on (the temperature of a law without
    a temperature, a propellant ratio a law does not take): its model is the same whatever they are."""
    law = case.laws()[assumption]
    return tuple(
        v.field for v in variations if _knob(v) is not None and KNOBS[_knob(v)].refusal(case, law) is not None
    )


def parametric_routes(
    case: Case,
    variations: Sequence[Variation],
    assumptions: Sequence[str],
    options: ModelOptions,
    draws: Callable[[], np.ndarray],
    samples: int,
    tolerance: float,
    progress: Callable[[str], None] | None = None,
) -> dict[str, ParametricRoute]:
    """Each law's parametric route, if the study can take one (module docstring): every varied field a
    tunable parameter or a [chug] setting, at least :data:`PARAMETRIC_SAMPLES` samples; {} otherwise.
    `draws()` gives every sample's inputs (samples × variations, in the variations' units): the box is
    theirs, within what the case allows (a sample outside it fails as it would anyway)."""
    tunable = [k for k, v in enumerate(variations) if _knob(v) is not None]
    others = [v for v in variations if _knob(v) is None and not v.field.startswith("chug.")]
    if not tunable or others or samples < PARAMETRIC_SAMPLES:
        return {}
    values = draws()
    routes = {}
    for assumption in assumptions:
        law = case.laws()[assumption]
        used = [k for k in tunable if KNOBS[_knob(variations[k])].refusal(case, law) is None]
        if options.undamped:
            used = [k for k in used if KNOBS[_knob(variations[k])].kind != "linear"]
        ranges, units = {}, []
        for k in used:
            name = _knob(variations[k])
            knob = KNOBS[name]
            si = [_si(x, variations[k].unit, knob.unit) for x in values[:, k]]
            allowed = knob.bounds(case)
            low, high = max(min(si), allowed[0]), min(max(si), allowed[1])
            if low < high:
                ranges[name] = (low, high)
                units.append(variations[k].unit)
        if not ranges:
            continue  # the law's model does not depend on the varied values: one model (ignored_fields)
        if progress is not None:
            progress(f"{assumption}: one parametric model over the sampled {', '.join(ranges)}")
        start = clock.perf_counter()
        model = parametric_model(
            case, assumption, ranges, tolerance=min(tolerance / 10, 1e-5), held_out=HELD_OUT, options=options
        )
        names = list(ranges)
        fields = tuple(next(k for k in used if _knob(variations[k]) == n) for n in names)
        routes[assumption] = ParametricRoute(
            outputs=model.tunable.model.outputs,
            names=tuple(model.tunable.model.output_units),
            states=model.states,
            arrays={k: v for k, v in model.tunable.arrays().items() if k[0] in "ABCD"},
            parameters=model.parameters,
            fields=fields,
            units=tuple(units),
            record=model.record() | {"build_seconds": round(clock.perf_counter() - start, 2)},
        )
    return routes
