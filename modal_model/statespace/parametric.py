"""A reduced model right over a temperature range: linear in the inverse WLF shift factor p = 1/a_T.

Temperature moves only the Prony branches' relaxation times, τ_i(T) = a_T τ_i: the full state space is
exactly A0 + p A_p with B, C, D unchanged (tested). One projection basis serves the whole range: the
structured resolvents of the full models at training temperatures spread evenly over it, each at its own
interpolation points (:mod:`modal_model.statespace.projection`), projected in the elastic part's energy
metric Π. Π holds the modes' and the branches' stored energy and no τ, so W = ΠV is one matrix, the
reduced H(p) = Wᵀ A(p) V = H0 + p H_p is linear in p like the full model, and the reduced model is passive
(stable) at every temperature, not only at the training ones. Its error is measured, not assumed: against
the full model built at held-out temperatures between the training ones (docs/VALIDATION.md, section 15).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..case import Case
from ..errors import InputError
from .projection import (
    Projection,
    elastic_states,
    interpolation_points,
    orthonormal_basis,
    resolvent_columns,
    with_elastic_part,
)

#: The greedy training: FIRST_TRAINING temperatures even in T, then the worst of CANDIDATES until the
#: error is within TOLERANCE or TRAINING temperatures are in; HELD_OUT others measure it. On atlas-fire over
#: -40..60 degC it stops at 7 temperatures, 241 states, 9.5e-6 (nine even temperatures without the column
#: scaling and the extra points: 226 states, 6.4e-5; a looser rank cut loses accuracy fast).
FIRST_TRAINING = 5
CANDIDATES = 40
TOLERANCE = 1e-5
TRAINING = 12
HELD_OUT = 20
#: Points of the log grid over the check band added to each training temperature's interpolation points.
EXTRA_POINTS = 16
#: The band the error is measured over [Hz] (the chug and its harmonics) and its points.
CHECK_BAND_HZ = (2.0, 300.0)
CHECK_POINTS = 120


#: A value this close to a range's end (relative) is inside: -40 degC converted to K is 233.14999999999998,
#: and a host converting a display unit must not be refused for the last bit. The FMUs use the same.
RANGE_SLACK = 1e-12


@dataclass(frozen=True)
class TunableParameter:
    """A parameter a tunable model's A depends on (an FMU parameter, set before initialization).

    Attributes
    ----------
    name, description : str
    unit : str
        SI, ours (a key of :data:`modal_model.statespace.outputs.UNITS`), e.g. ``"K"``.
    display_unit : str or None
        What simulators show it in (``"degC"`` for a temperature).
    start, low, high : float
        The start value and the range the model is right over [unit].
    kind : {"linear", "inverse_wlf_shift"}
        How A depends on it (:meth:`coefficient`).
    constants : tuple of 3 float
        For ``inverse_wlf_shift``: (C1, C2 [K], T_ref [K]); unused otherwise.
    """

    name: str
    description: str
    unit: str
    display_unit: str | None
    start: float
    low: float
    high: float
    kind: str
    constants: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def admits(self, value: float) -> bool:
        """Whether `value` lies in [low, high] (to :data:`RANGE_SLACK`)."""
        slack = RANGE_SLACK * max(abs(self.low), abs(self.high))
        return self.low - slack <= value <= self.high + slack

    def coefficient(self, value: float) -> float:
        """f(value), the weight of this parameter's term of A: the value, or 1/a_T =
        10^(C1 (T − T_ref) / (C2 + T − T_ref)) for a temperature (the WLF shift, written as the C does)."""
        if self.kind == "inverse_wlf_shift":
            c1, c2, reference = self.constants
            dt = value - reference
            return 10.0 ** (c1 * dt / (c2 + dt))
        return value


@dataclass(frozen=True, eq=False)
class TunableStateSpace:
    """A reduced model whose A = A0 + Σ_k f_k(p_k) A_k depends on tunable parameters, with B, C, D, names
    and units those of `model`, the model at the parameters' start values (what an FMU with parameters is
    built from; result object).

    Attributes
    ----------
    model : TorsionStateSpace
        At the start values: its A equals :meth:`a_matrix` of them.
    a_constant : numpy.ndarray
    a_terms : tuple of numpy.ndarray
        One per parameter, in the order of `parameters`.
    parameters : tuple of TunableParameter
    """

    model: object
    a_constant: np.ndarray = field(repr=False)
    a_terms: tuple[np.ndarray, ...] = field(repr=False)
    parameters: tuple[TunableParameter, ...]

    def a_matrix(self, values: dict[str, float] | None = None) -> np.ndarray:
        """A at `values` (name -> value [unit]; the start value for any not given), refused outside the
        range."""
        values = values or {}
        unknown = set(values) - {p.name for p in self.parameters}
        if unknown:
            raise InputError(
                "parameter",
                f"no parameter {sorted(unknown)[0]!r}; this model has "
                f"{', '.join(p.name for p in self.parameters)}",
            )
        a = self.a_constant.copy()
        for parameter, term in zip(self.parameters, self.a_terms, strict=True):
            value = values.get(parameter.name, parameter.start)
            if not parameter.admits(value):
                raise InputError(
                    parameter.name,
                    f"{value:g} {parameter.unit} lies outside the model's range "
                    f"{parameter.low:g}..{parameter.high:g}",
                )
            a += parameter.coefficient(value) * term
        return a

    def record(self) -> dict:
        return self.model.record() | {
            "tunable": [
                {"name": p.name, "unit": p.unit, "start": p.start, "min": p.low, "max": p.high}
                for p in self.parameters
            ]
        }


@dataclass(frozen=True, eq=False)
class TemperatureModel:
    """The reduced model of one law over [low, high] K (result object): the elastic part's
    A_r(T) = A0 + A_p / a_T(T), with the rigid roll, B, C and D fixed.

    Attributes
    ----------
    low, high : float
        The range [K] (inside the WLF constants' valid range).
    a0, a_p : numpy.ndarray
        The reduced elastic matrices (the energy metric's Gram matrix already applied).
    reference : TorsionStateSpace
        The model at the training temperature nearest the middle (its B, C, D, names and units; its elastic
        part is replaced by :meth:`at`).
    training, held_out : numpy.ndarray
        The temperatures [K] the basis was built from and the error measured at.
    errors : numpy.ndarray
        The largest error at each held-out temperature over the band, relative to each output's peak.
    settings : dict
    """

    low: float
    high: float
    a0: np.ndarray
    a_p: np.ndarray
    reference: object = field(repr=False)
    projection: Projection = field(repr=False)
    wlf: object = field(repr=False)
    training: np.ndarray = field(default_factory=lambda: np.zeros(0))
    held_out: np.ndarray = field(default_factory=lambda: np.zeros(0))
    errors: np.ndarray = field(default_factory=lambda: np.zeros(0))
    settings: dict = field(default_factory=dict)

    @property
    def states(self) -> int:
        return int(self.a0.shape[0]) + (2 if self.reference.modal.rigid else 0)

    @property
    def reference_temperature(self) -> float:
        """The training temperature [K] of :attr:`reference`."""
        return float(self.training[self.training.size // 2])

    def inverse_shift(self, temperature: float) -> float:
        """p = 1 / a_T [-] at `temperature` [K] (refused outside the range, to :data:`RANGE_SLACK`)."""
        slack = RANGE_SLACK * self.high
        if not self.low - slack <= temperature <= self.high + slack:
            raise InputError(
                "temperature",
                f"{temperature - 273.15:.2f} degC lies outside the model's range "
                f"{self.low - 273.15:.2f}..{self.high - 273.15:.2f} degC",
            )
        return 1.0 / self.wlf.shift(min(max(temperature, self.low), self.high))

    def at(self, temperature: float):
        """The reduced :class:`~modal_model.statespace.model.TorsionStateSpace` at `temperature` [K]."""
        p = self.inverse_shift(temperature)
        record = self.record() | {"temperature_K": temperature}
        return with_elastic_part(self.reference, self.projection, self.a0 + p * self.a_p, record)

    def tunable(self, start: float) -> TunableStateSpace:
        """The model with temperature as a parameter starting at `start` [K] (e.g. the case's), for an
        FMU: A = A0 + (1/a_T) A_p over all the model's states (the rigid roll's block in A0)."""
        model = self.at(start)
        k = self.states - self.a0.shape[0]
        a_constant = np.array(model.ss.A, dtype=float)
        a_constant[k:, k:] = self.a0
        a_term = np.zeros_like(a_constant)
        a_term[k:, k:] = self.a_p
        wlf = self.wlf
        parameter = TunableParameter(
            name="temperature",
            description="propellant temperature (shifts the Prony relaxation times by the WLF factor a_T)",
            unit="K",
            display_unit="degC",
            start=float(start),
            low=self.low,
            high=self.high,
            kind="inverse_wlf_shift",
            constants=(wlf.c1, wlf.c2, wlf.reference_temperature),
        )
        return TunableStateSpace(model, a_constant, (a_term,), (parameter,))

    def record(self) -> dict:
        return {
            "method": "rational Krylov over a temperature range (energy metric, linear in 1/a_T)",
            "range_K": [self.low, self.high],
            "training_K": self.training.tolist(),
            "states": self.states,
            "held_out_K": self.held_out.tolist(),
            "max_measured_error_relative": float(self.errors.max()),
        } | self.settings


def temperature_model(
    case: Case,
    assumption: str,
    low: float,
    high: float,
    *,
    tolerance: float | None = None,
    training: int | None = None,
    held_out: int | None = None,
    options=None,
) -> TemperatureModel:
    """The reduced model of `case` under a temperature-dependent law, right over [low, high] K (module
    docstring): trained on :data:`FIRST_TRAINING` temperatures even in T, then greedily on the candidate
    temperature where it is worst until that is within `tolerance` (default :data:`TOLERANCE`) or it has
    `training` temperatures (default :data:`TRAINING`); its error then measured at `held_out` other ones
    (default :data:`HELD_OUT`).

    Raises
    ------
    InputError
        For a law that does not depend on temperature, a range outside the WLF data or with low >= high.
    """
    from ..models import FULL, full_statespace

    tolerance = TOLERANCE if tolerance is None else tolerance
    training = TRAINING if training is None else training
    held_out = HELD_OUT if held_out is None else held_out
    law = case.laws().get(assumption)
    if law is None or not law.temperature_dependent:
        raise InputError(
            "--tunable", f"temperature is not a parameter of the {assumption} law (only prony's)"
        )
    if not low < high:
        raise InputError(
            "--tunable", f"the range needs min < max; got {low - 273.15:g}..{high - 273.15:g} degC"
        )
    wlf = case.materials.prony.wlf
    for value in (low, high):
        try:
            wlf.shift(value)  # refuses a temperature outside the data
        except InputError as exc:
            raise InputError("--tunable", exc.message) from None
    options = FULL if options is None else options
    models: dict[float, object] = {}

    def full(t: float):
        if t not in models:
            models[t] = full_statespace(case.with_temperature(t), assumption, options)
        return models[t]

    chosen = list(np.linspace(low, high, min(FIRST_TRAINING, training)))
    candidates = np.linspace(low, high, CANDIDATES + 2)[1:-1]
    while True:
        model = _fit(chosen, full, wlf, low, high)
        if len(chosen) >= training:
            break
        errors = np.array([_error(model, full(t).modal, t) for t in candidates])
        worst = int(np.argmax(errors))
        if errors[worst] <= tolerance:
            break
        chosen.append(float(candidates[worst]))
    checks = np.linspace(low, high, held_out + 1)[:-1] + (high - low) / (2 * held_out)  # between candidates
    errors = np.array([_error(model, full(t).modal, t) for t in checks])
    produced = {k: v for k, v in model.reference.settings.items() if k != "reduction"}
    settings = {"tolerance": tolerance, "training": len(chosen), "held_out": held_out, "model": produced}
    return dataclasses.replace(model, held_out=checks, errors=errors, settings=settings)


def _fit(chosen: list[float], full, wlf, low: float, high: float) -> TemperatureModel:
    """The model on the basis of the chosen temperatures' resolvents (each column scaled to unit length,
    so that the rank cut keeps a cold temperature's small resolvents), at their interpolation points and a
    log grid over the check band."""
    temperatures = np.array(sorted(chosen))
    grid = 2 * np.pi * np.geomspace(*CHECK_BAND_HZ, EXTRA_POINTS)
    columns = [
        c / np.maximum(np.linalg.norm(c, axis=0), 1e-300)
        for t in temperatures
        for c in resolvent_columns(full(t).modal, np.union1d(interpolation_points(full(t)), grid))
    ]
    middle = full(temperatures[temperatures.size // 2])
    projection = Projection.of(middle.modal, orthonormal_basis(columns))
    cold, hot = temperatures[0], temperatures[-1]
    p_cold, p_hot = 1.0 / wlf.shift(cold), 1.0 / wlf.shift(hot)
    first, last = projection.h(full(cold).modal), projection.h(full(hot).modal)
    h_p = (first - last) / (p_cold - p_hot)
    return TemperatureModel(
        low=low,
        high=high,
        a0=projection.reduced(first - p_cold * h_p),
        a_p=projection.reduced(h_p),
        reference=middle,
        projection=projection,
        wlf=wlf,
        training=temperatures,
    )


def _error(model: TemperatureModel, full, temperature: float) -> float:
    """The largest difference over the band between the model at `temperature` and the full model's modal
    pieces `full` built there, relative to each output's peak (the elastic part: the rigid roll and D are
    the same in both)."""
    omega = 2 * np.pi * np.geomspace(*CHECK_BAND_HZ, CHECK_POINTS)
    x = full.elastic_resolvent(1j * omega)  # (points, states, inputs)
    exact = np.einsum("os,fsi->foi", full.c[:, elastic_states(full)], x)
    a_r = model.a0 + model.inverse_shift(temperature) * model.a_p
    eye = np.eye(a_r.shape[0])
    reduced = np.stack(
        [model.projection.c @ np.linalg.solve(1j * w * eye - a_r, model.projection.b) for w in omega]
    )
    peak = np.abs(exact + full.d[None]).max(axis=(0, 2))
    return float((np.abs(exact - reduced).max(axis=(0, 2)) / peak).max())
