"""A reduced model right over ranges of parameters (the temperature and the damping ratios, each entering
the model linearly), from full models built at the points it asks for (:mod:`modal_model.tunable` builds
them from a case).

Temperature moves only the Prony branches' relaxation times, τ_i(T) = a_T τ_i, so the full state space is
exactly A0 + p A_p in p = 1/a_T; a damping ratio (the vehicle's modal ratio, the propellant's ratio on every
shear mode) enters the damping matrix, and with it A and the acceleration and torque rows of C, linearly;
B and D are fixed, and there are no cross terms (all tested). One projection basis serves the whole box: the
structured resolvents of the full models at training points, each at its own interpolation points
(:mod:`modal_model.statespace.projection`), projected in the elastic part's energy metric Π. Π holds the
modes' and the branches' stored energy, no τ and no damping, so W = ΠV is one matrix, the reduced
H(θ) = Wᵀ A(θ) V and C(θ) V are affine in the parameters like the full model, and the reduced model is
passive (stable) everywhere in the box, not only at the training points. Its error is measured, not
assumed: against the full model built at held-out points between the training ones (docs/VALIDATION.md,
section 15).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .projection import (
    Projection,
    elastic_states,
    interpolation_points,
    orthonormal_basis,
    resolvent_columns,
    with_elastic_part,
)

#: The greedy training: FIRST_TRAINING levels of the temperature (even in T) times both ends of each other
#: parameter, then the worst of CANDIDATES points until the error is within TOLERANCE or TRAINING points are
#: in; HELD_OUT others measure it. On atlas-fire over -40..60 degC it stops at 7 temperatures, 241 states,
#: 9.6e-6 (nine even temperatures without the column scaling and the extra points: 226 states, 6.4e-5; a
#: looser rank cut loses accuracy fast).
FIRST_TRAINING = 5
CANDIDATES = 40
TOLERANCE = 1e-5
TRAINING = 12
HELD_OUT = 20
#: Points of the log grid over the check band added to each training point's interpolation points.
EXTRA_POINTS = 16
#: The band the error is measured over [Hz] (the chug and its harmonics) and its points.
CHECK_BAND_HZ = (2.0, 300.0)
CHECK_POINTS = 120
#: A value this close to a range's end (relative) is inside: -40 degC converted to K is 233.14999999999998,
#: and a host converting a display unit must not be refused for the last bit. The FMUs use the same.
RANGE_SLACK = 1e-12


@dataclass(frozen=True)
class TunableParameter:
    """A parameter a tunable model depends on (an FMU parameter, set before initialization).

    Attributes
    ----------
    name, description : str
    unit : str
        SI, ours (a key of :data:`modal_model.statespace.outputs.UNITS`), e.g. ``"K"``; ``""``:
        dimensionless.
    display_unit : str or None
        What simulators show it in (``"degC"`` for a temperature).
    start, low, high : float
        The start value and the range the model is right over [unit].
    kind : {"linear", "inverse_wlf_shift"}
        How the model depends on it (:meth:`coefficient`).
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
        """f(value), the weight of this parameter's terms: the value, or 1/a_T =
        10^(C1 (T − T_ref) / (C2 + T − T_ref)) for a temperature (the WLF shift, written as the C does)."""
        if self.kind == "inverse_wlf_shift":
            c1, c2, reference = self.constants
            dt = value - reference
            return 10.0 ** (c1 * dt / (c2 + dt))
        return value

    def shown(self, value: float) -> str:
        """`value` as people read it (a temperature in degC)."""
        return f"{value - 273.15:g} degC" if self.unit == "K" else f"{value:g}"


@dataclass(frozen=True, eq=False)
class TunableStateSpace:
    """A reduced model whose A and C depend on tunable parameters, A = A0 + Σ_k f_k(p_k) A_k and
    C = C0 + Σ_k f_k(p_k) C_k, with B, D, names and units those of `model`, the model at the parameters'
    start values (what an FMU with parameters is built from; result object).

    Attributes
    ----------
    model : TorsionStateSpace
        At the start values: its A and C equal :meth:`matrices` of them.
    a_constant, c_constant : numpy.ndarray
    a_terms, c_terms : tuple of numpy.ndarray
        One per parameter, in the order of `parameters`.
    parameters : tuple of TunableParameter
    """

    model: object
    a_constant: np.ndarray = field(repr=False)
    a_terms: tuple[np.ndarray, ...] = field(repr=False)
    c_constant: np.ndarray = field(repr=False)
    c_terms: tuple[np.ndarray, ...] = field(repr=False)
    parameters: tuple[TunableParameter, ...]

    def matrices(self, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(A, C) at `values` (name -> value [unit]; the start value for any not given), refused outside
        the range or for a name the model does not have."""
        values = dict(values or {})
        names = [p.name for p in self.parameters]
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise InputError("parameter", f"no parameter {unknown[0]!r}; this model has {', '.join(names)}")
        a, c = self.a_constant.copy(), self.c_constant.copy()
        for parameter, a_k, c_k in zip(self.parameters, self.a_terms, self.c_terms, strict=True):
            value = values.get(parameter.name, parameter.start)
            if not parameter.admits(value):
                raise InputError(
                    parameter.name,
                    f"{parameter.shown(value)} lies outside the model's range "
                    f"{parameter.shown(parameter.low)}..{parameter.shown(parameter.high)}",
                )
            f = parameter.coefficient(value)
            a += f * a_k
            c += f * c_k
        return a, c

    def at(self, values: Mapping[str, float] | None = None, record: dict | None = None):
        """The :class:`~modal_model.statespace.model.TorsionStateSpace` at `values`."""
        import control

        a, c = self.matrices(values)
        model = self.model
        ss = control.ss(
            a,
            np.asarray(model.ss.B),
            c,
            np.asarray(model.ss.D),
            inputs=list(model.input_units),
            outputs=list(model.output_units),
            states=list(model.state_units),
        )
        settings = model.settings
        if record is not None:
            settings = settings | {"reduction": settings["reduction"] | record}
        return dataclasses.replace(model, system=ss, settings=settings)

    def arrays(self) -> dict[str, np.ndarray]:
        """The model's arrays at the start values (:meth:`TorsionStateSpace.arrays`), the constant and each
        parameter's terms (``A_constant``, ``C_constant``, ``A_terms``, ``C_terms``, stacked in the
        parameters' order), and the parameters: names, units, kinds, start values, ranges and constants
        (what an FMU or a simulation of one's own needs: A = A_constant + Σ_k f_k A_terms[k])."""
        parameters = self.parameters
        return self.model.arrays() | {
            "A_constant": self.a_constant,
            "A_terms": np.stack(self.a_terms),
            "C_constant": self.c_constant,
            "C_terms": np.stack(self.c_terms),
            "parameter_names": np.array([p.name for p in parameters], dtype=str),
            "parameter_units": np.array([p.unit for p in parameters], dtype=str),
            "parameter_kinds": np.array([p.kind for p in parameters], dtype=str),
            "parameter_start": np.array([p.start for p in parameters]),
            "parameter_range": np.array([(p.low, p.high) for p in parameters]),
            "parameter_constants": np.array([p.constants for p in parameters]),
        }

    def record(self) -> dict:
        return self.model.record() | {
            "tunable": [
                {"name": p.name, "unit": p.unit, "start": p.start, "min": p.low, "max": p.high}
                for p in self.parameters
            ]
        }


@dataclass(frozen=True, eq=False)
class ParametricModel:
    """The reduced model of one law over a box of parameters (result object), affine in each parameter's
    coefficient (:meth:`TunableParameter.coefficient`).

    Attributes
    ----------
    tunable : TunableStateSpace
        The matrices, at the case's values of the parameters as start values.
    projection : Projection
        The basis and the energy metric (its B).
    training, held_out : numpy.ndarray
        The points (rows; a column per parameter, in the parameters' units) the basis was built from and
        the error measured at.
    errors : numpy.ndarray
        The largest error at each held-out point over the band, relative to each output's peak.
    settings : dict
    """

    tunable: TunableStateSpace
    projection: Projection = field(repr=False)
    training: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))
    held_out: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))
    errors: np.ndarray = field(default_factory=lambda: np.zeros(0))
    settings: dict = field(default_factory=dict)

    @property
    def parameters(self) -> tuple[TunableParameter, ...]:
        return self.tunable.parameters

    @property
    def states(self) -> int:
        return int(self.tunable.a_constant.shape[0])

    def at(self, values: Mapping[str, float] | float):
        """The reduced :class:`~modal_model.statespace.model.TorsionStateSpace` at `values` (name ->
        value; a number: the one parameter's value)."""
        values = self._values(values)
        return self.tunable.at(values, self.record() | {"at": values})

    def with_start(self, values: Mapping[str, float] | float) -> TunableStateSpace:
        """The tunable model with other start values (e.g. an FMU's): refused outside the ranges."""
        values = self._values(values)
        self.tunable.matrices(values)  # refuses a value outside its range
        parameters = tuple(
            dataclasses.replace(p, start=float(values.get(p.name, p.start))) for p in self.parameters
        )
        tunable = dataclasses.replace(self.tunable, parameters=parameters)
        return dataclasses.replace(tunable, model=tunable.at(values, self.record() | {"at": values}))

    def _values(self, values: Mapping[str, float] | float) -> dict[str, float]:
        if isinstance(values, Mapping):
            return dict(values)
        if len(self.parameters) != 1:
            raise InputError("parameter", "give a value for each parameter by name")
        return {self.parameters[0].name: float(values)}

    def record(self) -> dict:
        names = [p.name for p in self.parameters]
        return {
            "method": "rational Krylov over a parameter box (energy metric, affine in each parameter)",
            "parameters": {p.name: {"unit": p.unit, "min": p.low, "max": p.high} for p in self.parameters},
            "training": [dict(zip(names, row, strict=True)) for row in self.training.tolist()],
            "states": self.states,
            "held_out": len(self.held_out),
            "max_measured_error_relative": float(self.errors.max()) if self.errors.size else None,
        } | self.settings


def train(
    full: Callable[[tuple[float, ...]], object],
    parameters: Sequence[TunableParameter],
    *,
    tolerance: float | None = None,
    training: int | None = None,
    held_out: int | None = None,
) -> ParametricModel:
    """The reduced model over the box of `parameters` (their low..high; module docstring): trained on
    :data:`FIRST_TRAINING` levels of each temperature-like parameter (even in it) times both ends of every
    other, then greedily on the candidate point where it is worst until that is within `tolerance`
    (default :data:`TOLERANCE`) or it has `training` points (default :data:`TRAINING`, at least the first
    ones); its error then measured at `held_out` other points (default :data:`HELD_OUT`).

    Parameters
    ----------
    full : callable
        A point (one value per parameter, in their units) -> the full modal model built there
        (:func:`modal_model.models.full_torsion_model`); called once per point.
    parameters : sequence of TunableParameter
        Their start values become the model's (inside the box; otherwise the box's middle).
    """
    tolerance = TOLERANCE if tolerance is None else tolerance
    training = TRAINING if training is None else training
    held_out = HELD_OUT if held_out is None else held_out
    parameters = list(parameters)
    box = np.array([(p.low, p.high) for p in parameters], dtype=float)  # (parameters, 2)
    models: dict[tuple[float, ...], object] = {}

    def built(point) -> object:
        key = tuple(float(v) for v in point)
        if key not in models:
            models[key] = full(key)
        return models[key]

    chosen = [tuple(p) for p in _first_points(parameters, box, min(FIRST_TRAINING, training))]
    candidates = _points(box, CANDIDATES, 0)
    while True:
        model = _fit(chosen, built, parameters, box)
        if len(chosen) >= training:
            break
        errors = np.array([_error(model, built(p), p) for p in candidates])
        worst = int(np.argmax(errors))
        if errors[worst] <= tolerance:
            break
        chosen.append(tuple(candidates[worst]))
    checks = _points(box, held_out, CANDIDATES)  # between the candidates
    errors = np.array([_error(model, built(p), p) for p in checks])
    produced = {k: v for k, v in built(chosen[0]).settings.items() if k != "reduction"}
    settings = {"tolerance": tolerance, "training_points": len(chosen), "model": produced}
    model = dataclasses.replace(
        model, training=np.array(chosen), held_out=checks, errors=errors, settings=settings
    )
    if all(p.admits(p.start) for p in parameters):  # the given start values (else the box's middle)
        model = dataclasses.replace(model, tunable=model.with_start({p.name: p.start for p in parameters}))
    return model


def _first_points(parameters: list[TunableParameter], box: np.ndarray, count: int) -> np.ndarray:
    """`count` temperatures even in T (both ends of any linear parameter's range), in every combination."""
    levels = [
        np.linspace(low, high, max(count, 2)) if p.kind == "inverse_wlf_shift" else np.array([low, high])
        for p, (low, high) in zip(parameters, box, strict=True)
    ]
    grid = np.meshgrid(*levels, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def _points(box: np.ndarray, count: int, skip: int) -> np.ndarray:
    """`count` points inside the box: for one parameter even and between the ends (and between the
    candidates' for the held-out ones, `skip` > 0), for several a Halton sequence from its `skip`-th."""
    low, high = box[:, 0], box[:, 1]
    if len(box) == 1:
        if skip:  # midway between the even candidates' grid
            t = np.linspace(low[0], high[0], count + 1)[:-1] + (high[0] - low[0]) / (2 * count)
        else:
            t = np.linspace(low[0], high[0], count + 2)[1:-1]
        return t[:, None]
    from scipy.stats import qmc

    sequence = qmc.Halton(d=len(box), scramble=False)
    sequence.fast_forward(1 + skip)  # the first Halton point is the box's corner
    return low + sequence.random(count) * (high - low)


def _fit(chosen: list[tuple], full, parameters: list[TunableParameter], box: np.ndarray) -> ParametricModel:
    """The model on the basis of the chosen points' resolvents (each column scaled to unit length, so that
    the rank cut keeps a cold temperature's small resolvents), at their interpolation points and a log grid
    over the check band; its affine terms from the model at the box's low corner and one step to each
    parameter's high end (exact: the full model is affine)."""
    grid = 2 * np.pi * np.geomspace(*CHECK_BAND_HZ, EXTRA_POINTS)
    columns = [
        c / np.maximum(np.linalg.norm(c, axis=0), 1e-300)
        for p in sorted(chosen)
        for c in resolvent_columns(full(p).modal, np.union1d(interpolation_points(full(p)), grid))
    ]
    reference = full(sorted(chosen)[len(chosen) // 2])
    projection = Projection.of(reference.modal, orthonormal_basis(columns))
    corner = box[:, 0]

    def matrices(point) -> tuple[np.ndarray, np.ndarray]:
        pieces = full(point).modal
        return _whole(pieces, projection)

    a_corner, c_corner = matrices(corner)
    a_terms, c_terms = [], []
    for k, parameter in enumerate(parameters):
        step = corner.copy()
        step[k] = box[k, 1]
        a_k, c_k = matrices(step)
        span = parameter.coefficient(box[k, 1]) - parameter.coefficient(box[k, 0])
        a_terms.append((a_k - a_corner) / span)
        c_terms.append((c_k - c_corner) / span)
    weights = [p.coefficient(v) for p, v in zip(parameters, corner, strict=True)]
    a0 = a_corner - sum(w * a for w, a in zip(weights, a_terms, strict=True))
    c0 = c_corner - sum(w * c for w, c in zip(weights, c_terms, strict=True))
    middle = {p.name: float(v) for p, v in zip(parameters, box.mean(axis=1), strict=True)}
    parameters = [dataclasses.replace(p, start=middle[p.name]) for p in parameters]
    k = a_corner.shape[0] - projection.v.shape[1]  # the rigid roll's states
    model = with_elastic_part(reference, projection, a_corner[k:, k:], {}, c=c_corner)
    tunable = TunableStateSpace(model, a0, tuple(a_terms), c0, tuple(c_terms), tuple(parameters))
    return ParametricModel(dataclasses.replace(tunable, model=tunable.at(middle)), projection)


def _whole(pieces, projection: Projection) -> tuple[np.ndarray, np.ndarray]:
    """The reduced model's A and C over all its states: the rigid roll's exact double integrator first
    (states 0 and 1, if any), then the projected elastic part."""
    n = pieces.scale.size
    rigid = [0, n] if pieces.rigid else []
    k = len(rigid)
    r = projection.v.shape[1]
    a = np.zeros((k + r, k + r))
    if k:
        a[0, 1] = pieces.scale[0]  # the rigid roll's exact double integrator (its scale is 1)
    a[k:, k:] = projection.reduced(projection.h(pieces))
    c = np.hstack([pieces.c[:, rigid], pieces.c[:, elastic_states(pieces)] @ projection.v])
    return a, c


def _error(model: ParametricModel, full, point) -> float:
    """The largest difference over the band between the model at `point` and the full model `full` built
    there, relative to each output's peak (the elastic part: the rigid roll and D are the same in both)."""
    pieces = full.modal
    omega = 2 * np.pi * np.geomspace(*CHECK_BAND_HZ, CHECK_POINTS)
    x = pieces.elastic_resolvent(1j * omega)  # (points, states, inputs)
    exact = np.einsum("os,fsi->foi", pieces.c[:, elastic_states(pieces)], x)
    values = {p.name: float(v) for p, v in zip(model.parameters, point, strict=True)}
    a, c = model.tunable.matrices(values)
    k = 2 if pieces.rigid else 0
    a_r, c_r = a[k:, k:], c[:, k:]
    eye = np.eye(a_r.shape[0])
    reduced = np.stack([c_r @ np.linalg.solve(1j * w * eye - a_r, model.projection.b) for w in omega])
    peak = np.abs(exact + pieces.d[None]).max(axis=(0, 2))
    peak = np.where(peak > 0, peak, 1.0)  # an output zero under this law (a rigid slice's twist): absolute
    return float((np.abs(exact - reduced).max(axis=(0, 2)) / peak).max())
