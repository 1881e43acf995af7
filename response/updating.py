"""Model updating: case fields fitted to measured FRFs by weighted least squares, with each estimate's
standard deviation, the correlation matrix and whether the data determine them (the compute side of
``lvtorsion update``).

The fit runs in stages on the FRFs at every channel and frequency. The first ones are on log magnitude and
phase, Δ log|H| and the phase difference through its point on the unit circle (sin Δφ, 1 − cos Δφ:
continuous where a misplaced resonance takes Δφ through ±π), each point weighted by the model's |H| at the
stage's start over the channel's measured peak (fixed within a stage): a misfit costs its log ratio, which
stays bounded where a resonance is in the wrong place, and a point below the noise floor counts as little
as its signal. Those stages fit the data smoothed over frequency first (:data:`SMOOTHING`: a Lorentzian
average of both the data and the model, which widens every peak as damping would), so that a model whose
resonances are far from the measured ones still overlaps them (a test article with 0.3x the Prony moduli,
5x the damping and 1.5x a spring is found within 2σ with them, 50σ away without: tests). The last stage
is the noise model's maximum-likelihood fit:

- ``peak`` (default): complex Gaussian noise of one level per channel, a fraction of its peak (a
  transducer's floor, the synthetic survey's noise): the complex difference over the channel's peak. The
  log residual weighted by |H|, equal to it to first order, was measured to understate the spread of the
  estimates by up to 33 % (53 % coverage of the 1σ interval) where a channel's signal falls below the
  noise (its roll-off), the log of the noise being no longer linear in it;
- ``relative``: noise a fixed fraction of each point's magnitude (an H1 estimate at constant coherence):
  log magnitude and phase, unweighted.

FRFs rather than paired modes, because they need no identification step (no pole picked, no mode missed,
the antiresonances and the residual flexibility of the modes above the band carry information too) and
their noise model is the data's own.

The model is the case's full modal model (:func:`modal_model.models.full_torsion_model`, no reduction) at the
measured channels, evaluated in modal form (:func:`response.frequency.output_response`). Every trial value
goes through the case file's own checks: it is written into a copy of the case's TOML document
(:mod:`response.fields`), which is read back. Positive parameters are fitted in log(value) (bounded, scale-
free); the sensitivities are central differences in those coordinates (step 1e-4): the model's build
passes through eigensolvers and a Prony fit, which a complex step cannot go through.

Standard deviations are the Laplace approximation (flat priors within the bounds) from the Jacobian at the
estimate, with each channel's noise variance estimated from its residuals (the sandwich form
(JᵀJ)⁻¹ JᵀΣJ (JᵀJ)⁻¹, Σ per channel), mapped to the parameter by the delta method. A parameter is not
identifiable when the scaled Fisher information is near singular (the smallest singular value of the
column-normalized Jacobian below :data:`IDENTIFIABLE` of the largest): the parameters of its null vector are
named.
"""

from __future__ import annotations

import time as clock
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from modal_model import Case, InputError
from modal_model.case import case_from_document, tables
from modal_model.case.toml_text import dumps
from modal_model.errors import require
from modal_model.models import ModelOptions, full_torsion_model, torsion_model
from modal_model.units import frequency_in, number_and_unit, parse_temperature

from .fields import field_value, split_path, write_field
from .frequency import output_response, read_band
from .measured import MeasuredFRF

#: Fields no case file has: one factor on a family of values (-> what it scales).
SCALES = {
    "vehicle.stiffness_scale": "every spring of [vehicle] (and its shaft's shear modulus)",
    "propellant.prony.modulus_scale": "G∞ and every g_i of the Prony series",
    "propellant.prony.time_scale": "every τ_i of the Prony series",
}
WEIGHTINGS = ("peak", "relative")
#: Smallest singular value over the largest of the column-normalized Jacobian below which the parameters
#: are reported as not identifiable (a condition number of the scaled Fisher information above 1e6).
IDENTIFIABLE = 1e-3
#: Relative step of the central differences in log(value) (linear parameters: of their scale).
STEP = 1e-4
#: The smoothing stages before the fit on the data as measured: Lorentzian half-widths as fractions of the
#: band's centre frequency (:func:`_smoother`), each fit to a loose tolerance.
SMOOTHING = (0.1, 0.03)
#: A parameter this close to a bound (in its fitted coordinate) is reported as at the bound.
AT_BOUND = 1e-6


@dataclass(frozen=True)
class FitParameter:
    """One fitted field: its path, value in the case (SI; K for a temperature; 1 for a scale), bounds, SI
    unit ("" for a number), whether it is fitted in log(value), and what it is."""

    path: str
    initial: float
    lower: float
    upper: float
    unit: str
    log: bool
    meaning: str = ""

    def to_coordinate(self, value: float) -> float:
        return float(np.log(value / self.initial)) if self.log else (value - self.initial) / self.scale

    def from_coordinate(self, x: float) -> float:
        return float(self.initial * np.exp(x)) if self.log else self.initial + x * self.scale

    @property
    def scale(self) -> float:
        return max(abs(self.initial), (self.upper - self.lower) / 10.0)

    def shown(self, value: float) -> str:
        return f"{value:.6g} {self.unit}".rstrip()


def _key_unit(path: str, document: dict) -> tuple[str, str]:
    """(SI unit, key kind) of a case-file field from the format's tables; exponents κ, ε filled in."""
    keys = split_path(path, "--fit")
    table = ".".join(f"{k}" if isinstance(k, str) else "[]" for k in keys[:-1]).replace(".[]", "[]")
    for t in tables():
        if t.path == table:
            for key in t.keys:
                if key.name == keys[-1]:
                    visco = document.get("propellant", {}).get("viscoelastic", {})
                    unit = key.unit.replace("κ", repr(float(visco.get("storage_exponent", 0.0))))
                    unit = unit.replace("ε", repr(float(visco.get("loss_exponent", 0.0))))
                    return unit, key.kind
    return "", "number"


def parse_fit(text: str, case: Case, document: dict) -> FitParameter:
    """``PATH`` or ``PATH=LOW..HIGH`` -> :class:`FitParameter`, checked against the case's document.

    PATH is any numeric field of the case file (``propellant.shear_modulus``,
    ``vehicle.springs[2].stiffness``, ``damping.vehicle_ratio``) or a scale of :data:`SCALES`. The bounds
    take units of the field's dimension; without them a positive value may go a decade either way, a
    temperature over the WLF data's range.
    """
    path, _, bounds = (p.strip() for p in str(text).partition("="))
    where = f"--fit {path}"
    if path in SCALES:
        _check_scale(path, case, document)
        unit, kind, initial = "", "number", 1.0
    else:
        value = field_value(document, path, "--fit")
        unit, kind = _key_unit(path, document)
        initial = _si(value, unit, kind, where)
    if bounds:
        low, sep, high = bounds.partition("..")
        if not sep:
            raise InputError(where, f"bounds are LOW..HIGH, e.g. '100 psi..400 psi'; got {bounds!r}")
        lower, upper = (_si(v.strip(), unit, kind, where) for v in (low, high))
        if not lower < upper:
            raise InputError(where, f"needs LOW < HIGH; got {bounds!r}")
        if not lower <= initial <= upper:
            raise InputError(where, f"the case's value {initial:g} {unit} is outside {bounds!r}")
    elif kind == "temperature":
        wlf = case.materials.prony.wlf if case.materials.prony is not None else None
        if wlf is None:
            raise InputError(where, "give the bounds (PATH=LOW..HIGH): the case has no WLF data range")
        lower, upper = wlf.valid_range
    elif initial > 0:
        lower, upper = initial / 10.0, initial * 10.0
    else:
        raise InputError(where, f"the case's value is {initial:g}: give the bounds (PATH=LOW..HIGH)")
    meaning = SCALES.get(path, "")
    keys = split_path(path, where)
    if keys[:2] == ["vehicle", "springs"] and len(keys) > 2:
        meaning = "spring " + "-".join(document["vehicle"]["springs"][keys[2]].get("between", ()))
    elif keys[:2] == ["vehicle", "stations"] and len(keys) > 2:
        meaning = f"station {document['vehicle']['stations'][keys[2]].get('name', '')}"
    return FitParameter(path, initial, lower, upper, unit, lower > 0, meaning)


def _si(value: object, unit: str, kind: str, where: str) -> float:
    """A field's value in SI: a temperature in K, a quantity in its key's unit, a number as it is."""
    try:
        if kind == "temperature":
            return parse_temperature(value, where)
        if isinstance(value, int | float):
            if unit:
                raise InputError(where, f"{value!r} needs a unit of {unit}")
            return float(value)
        quantity = number_and_unit(value)
        if unit == "Hz" and not quantity.dimensionless:
            return frequency_in(quantity, "Hz")  # by kind: 30 rad/s is 4.77 Hz, not 30
        if not unit:
            if not quantity.dimensionless:
                raise InputError(where, f"{value!r} must be a plain number")
            return float(quantity.to("").magnitude)
        return float(quantity.to(unit).magnitude)
    except InputError:
        raise
    except Exception as exc:  # pint's and float's many errors: one line naming the field
        raise InputError(where, f"cannot read {value!r} as {unit or 'a number'} ({exc})") from None


def _check_scale(path: str, case: Case, document: dict) -> None:
    if path == "vehicle.stiffness_scale":
        vehicle = document.get("vehicle", {})
        if not vehicle.get("springs") and "shaft" not in vehicle:
            raise InputError(f"--fit {path}", "the case's [vehicle] has no springs or shaft in its file "
                                              "(a BDF vehicle: fit the deck's values there)")  # fmt: skip
    elif case.materials.prony is None:
        raise InputError(f"--fit {path}", "the case has no [propellant.prony] series to scale")


def trial_document(document: dict, case: Case, parameters: Sequence[FitParameter], values) -> dict:
    """A copy of the case's document with `values` (SI) written in as a case file has them; the scales
    applied to what they scale (a Prony series scaled is written as its terms)."""
    doc = dict(document)
    scales = {"vehicle.stiffness_scale": 1.0, "propellant.prony.modulus_scale": 1.0,
              "propellant.prony.time_scale": 1.0}  # fmt: skip
    for p, value in zip(parameters, values, strict=True):
        if p.path in SCALES:
            scales[p.path] = float(value)
        else:
            write_field(doc, p.path, f"{float(value)!r} {p.unit}" if p.unit else float(value))
    if scales["vehicle.stiffness_scale"] != 1.0:
        factor = scales["vehicle.stiffness_scale"]
        vehicle = doc["vehicle"]
        for k, spring in enumerate(vehicle.get("springs", ())):
            stiffness = _si(spring["stiffness"], "N*m/rad", "quantity", "vehicle.springs")
            write_field(doc, f"vehicle.springs[{k}].stiffness", f"{stiffness * factor!r} N*m/rad")
        if "shaft" in vehicle:
            modulus = _si(vehicle["shaft"]["shear_modulus"], "Pa", "quantity", "vehicle.shaft")
            write_field(doc, "vehicle.shaft.shear_modulus", f"{modulus * factor!r} Pa")
    modulus, time = scales["propellant.prony.modulus_scale"], scales["propellant.prony.time_scale"]
    if (modulus, time) != (1.0, 1.0):
        series = case.materials.prony.reference
        prony = {k: v for k, v in doc["propellant"]["prony"].items() if k == "wlf"}
        prony["long_term_modulus"] = f"{series.long_term_modulus * modulus!r} Pa"
        prony["terms"] = [
            {"modulus": f"{g * modulus!r} Pa", "time": f"{t * time!r} s"}
            for g, t in zip(series.moduli, series.times, strict=True)
        ]
        write_field(doc, "propellant.prony", prony)
    return doc


@dataclass(frozen=True, eq=False)
class Update:
    """A fitted model (result object).

    Attributes
    ----------
    case : Case
        The case fitted (its values the initial ones).
    assumption : str
    measured : MeasuredFRF
        The data fitted (within `band_hz`).
    parameters : tuple of FitParameter
    values, std : numpy.ndarray
        Estimates and their standard deviations, SI.
    correlation : numpy.ndarray
        Of the estimates.
    cost : float
        Half the sum of the squared weighted residuals at the estimate.
    initial_cost : float
    noise : numpy.ndarray
        Each channel's residual RMS at the estimate (the noise level the standard deviations assume).
    identifiable : bool
    warnings : tuple of str
        What the data do not determine, estimates at a bound, a fit that did not converge.
    weighting : str
    band_hz : tuple of float
    initial_frf, updated_frf : numpy.ndarray
        The model's FRFs at the channels (channels × frequencies) before and after.
    document : dict
        The updated case's TOML document.
    evaluations : int
        Model builds.
    seconds : float
    converged : bool
    message : str
        The optimizer's.
    model : dict
        The updated model's record.
    """

    case: Case
    assumption: str
    measured: MeasuredFRF
    parameters: tuple[FitParameter, ...]
    values: np.ndarray
    std: np.ndarray
    correlation: np.ndarray
    cost: float
    initial_cost: float
    noise: np.ndarray
    identifiable: bool
    warnings: tuple[str, ...]
    weighting: str
    band_hz: tuple[float, float]
    initial_frf: np.ndarray = field(repr=False)
    updated_frf: np.ndarray = field(repr=False)
    document: dict = field(repr=False)
    evaluations: int = 0
    seconds: float = 0.0
    converged: bool = True
    message: str = ""
    model: dict = field(default_factory=dict)

    def record(self) -> dict:
        """The answer as plain data, SI (what ``--json`` prints)."""
        return {
            "case": self.case.name,
            "assumption": self.assumption,
            "measured": self.measured.record(),
            "band_hz": list(self.band_hz),
            "weighting": self.weighting,
            "parameters": [
                {
                    "path": p.path,
                    "value": float(v),
                    "std": float(s),
                    "initial": p.initial,
                    "lower": p.lower,
                    "upper": p.upper,
                    "unit": p.unit,
                }
                for p, v, s in zip(self.parameters, self.values, self.std, strict=True)
            ],
            "correlation": np.round(self.correlation, 6).tolist(),
            "cost": self.cost,
            "initial_cost": self.initial_cost,
            "noise": {c.name: float(n) for c, n in zip(self.measured.channels, self.noise, strict=True)},
            "identifiable": self.identifiable,
            "warnings": list(self.warnings),
            "converged": self.converged,
            "optimizer": self.message,
            "evaluations": self.evaluations,
            "seconds": round(self.seconds, 2),
            "model": self.model,
        }


class _Model:
    """The case's full modal model at the measured channels as a function of the fitted values."""

    def __init__(self, case, assumption, measured, parameters, options):
        self.case, self.assumption, self.parameters, self.options = case, assumption, parameters, options
        self.document = case.to_document()
        self.ports = [f"update_{k}={c.quantity}:{c.station}" for k, c in enumerate(measured.channels)]
        self.omega = 2 * np.pi * measured.frequency_hz
        self.evaluations = 0
        self.last_record: dict = {}
        self.last_poles = np.zeros(0)

    def frf(self, values) -> np.ndarray:
        document = trial_document(self.document, self.case, self.parameters, values)
        trial = case_from_document(self.case.name, self.case.source, document).with_ports((), self.ports)
        model = full_torsion_model(trial, self.assumption, self.options)
        names = list(model.output_units)
        rows = [names.index(p.split("=")[0]) for p in self.ports]
        self.evaluations += 1
        self.last_record = {k: v for k, v in model.record().items() if k != "ports"}
        h = output_response(model, slice(None), self.omega)[rows]
        self.last_poles = model.stepper().lam if model.stepper().modal else np.zeros(0)
        return h


def _weights(reference: np.ndarray, measured: np.ndarray, weighting: str) -> np.ndarray:
    """Each point's weight (module docstring). ``peak``: |H| of the model at the stage's start over the
    channel's measured peak, so that a point below the noise floor, where the measured value is mostly
    noise, counts as little as its signal rather than as the log of the noise; fixed within a least-squares
    stage (a weight that moved with the parameters would reward a model that shrinks where the data are
    noisy: more damping)."""
    if weighting == "peak":
        return np.abs(reference) / np.abs(measured).max(axis=1, keepdims=True)
    return np.ones(reference.shape)


def _residual(model: np.ndarray, measured: np.ndarray, weights: np.ndarray | None) -> np.ndarray:
    """Weighted Δ log|H|, sin Δφ and 1 − cos Δφ per point: the phase difference Δφ through its point on the
    unit circle, continuous where it passes ±π (a misplaced resonance) and Δφ to first order; with
    `weights` None, the complex difference over each channel's measured peak (real and imaginary parts)."""
    if weights is None:
        error = (model - measured) / np.abs(measured).max(axis=1, keepdims=True)
        return np.concatenate([error.real.ravel(), error.imag.ravel()])
    ratio = model / measured
    phase = ratio / np.abs(ratio)
    parts = (np.log(np.abs(ratio)), phase.imag, 1.0 - phase.real)
    return np.concatenate([(weights * part).ravel() for part in parts])


def _smoother(frequency_hz: np.ndarray, width_hz: float) -> Callable[[np.ndarray], np.ndarray]:
    """FRFs (rows) -> averaged over frequency with a Lorentzian of half-width `width_hz` (rows of the
    kernel normalized; the identity for 0). Applied alike to the data and the model, it widens every peak as
    damping would (on the whole axis it is the Poisson kernel: H(iω) -> H(γ + iω)), so that a resonance
    the model has in the wrong place still overlaps the measured one."""
    if width_hz <= 0:
        return lambda h: h
    f = frequency_hz
    kernel = width_hz / ((f[:, None] - f[None, :]) ** 2 + width_hz**2)
    kernel /= kernel.sum(axis=1, keepdims=True)
    return lambda h: h @ kernel.T


def _jacobian(residual: Callable, x: np.ndarray, steps: np.ndarray) -> np.ndarray:
    columns = []
    for k, h in enumerate(steps):
        e = np.zeros_like(x)
        e[k] = h
        columns.append((residual(x + e) - residual(x - e)) / (2 * h))
    return np.stack(columns, axis=1)


def _identifiability(jac: np.ndarray, parameters: Sequence[FitParameter]) -> tuple[bool, list[str]]:
    norms = np.linalg.norm(jac, axis=0)
    problems = []
    flat = norms <= 1e-12 * max(norms.max(), 1e-300)
    for p in np.asarray(parameters, dtype=object)[flat]:
        problems.append(f"{p.path}: the data do not depend on it (under this law and at these channels)")
    if flat.all():
        return False, problems
    scaled = jac[:, ~flat] / norms[~flat]
    _, sigma, vt = np.linalg.svd(scaled, full_matrices=False)
    if sigma[-1] < IDENTIFIABLE * sigma[0]:
        kept = [p for p, f in zip(parameters, flat, strict=True) if not f]
        null = vt[-1]
        involved = [kept[k].path for k in np.argsort(-np.abs(null)) if abs(null[k]) > 0.1]
        problems.append(
            f"{' and '.join(involved)} are not identifiable together: the data determine only a combination "
            f"of them (scaled Fisher information condition {(sigma[0] / sigma[-1]) ** 2:.1e})"
        )
    return not problems, problems


def _narrow_modes(poles: np.ndarray, frequency_hz: np.ndarray) -> list[str]:
    """A warning for each of the model's modes in the band whose half-power bandwidth 2ζf is below the
    data's frequency spacing there: sampled on that grid its peak comes and goes as a parameter moves, and
    the least squares cannot follow it (an undamped propellant: an elastic law without propellant_ratio)."""
    out = []
    f = frequency_hz
    for lam in poles[poles.imag != 0]:
        fn, zeta = abs(lam) / (2 * np.pi), -lam.real / abs(lam)
        if f[0] <= fn <= f[-1]:
            k = min(int(np.searchsorted(f, fn)), f.size - 1)
            spacing = f[k] - f[k - 1] if k > 0 else f[1] - f[0]
            if 2 * zeta * fn < spacing:
                out.append(f"the model's mode at {fn:.2f} Hz (ζ = {zeta:.2g}) is narrower than the data's "
                           f"frequency spacing ({spacing:.3g} Hz): the fit cannot follow its peak; give it "
                           "damping or a finer grid")  # fmt: skip
    return out


def update(
    case: Case,
    assumption: str,
    measured: MeasuredFRF,
    fits: Sequence[str],
    *,
    band_hz: tuple[float, float] | None = None,
    weighting: str = "peak",
    options: ModelOptions | None = None,
    on_evaluation: Callable[[int, float], None] | None = None,
) -> Update:
    """Fit the fields `fits` (``PATH`` or ``PATH=LOW..HIGH``, :func:`parse_fit`) of `case`'s `assumption`
    model to `measured` within `band_hz` (module docstring).

    Parameters
    ----------
    case : Case
    assumption : str
    measured : MeasuredFRF
        :func:`~response.measured.read_measured` of a UFF or CSV file.
    fits : sequence of str
        Case fields, e.g. ``"propellant.shear_modulus"`` or ``"damping.vehicle_ratio=0.005..0.05"``.
    band_hz : tuple, optional
        (low, high) [Hz] or with units.
    weighting : {"peak", "relative"}
    options : ModelOptions, optional
        How each trial model is built (default: full).
    on_evaluation : callable, optional
        Called with the model builds so far and the cost (progress).

    Returns
    -------
    Update

    Raises
    ------
    InputError
        For a field that is not numeric or does not exist, bounds of the wrong unit, a field given twice, a
        channel at a station the case does not have, a band with no data, an unknown weighting.
    """
    require(case, Case, "case", "a Case (load_case)")
    require(measured, MeasuredFRF, "measured", "read_measured's result")
    start = clock.perf_counter()
    if assumption not in case.laws():
        allowed = ", ".join(case.laws())
        raise InputError("--assumption", f"{assumption!r} is not available; allowed: {allowed}")
    if weighting not in WEIGHTINGS:
        raise InputError("--weighting", f"one of {', '.join(WEIGHTINGS)}; got {weighting!r}")
    if not fits:
        raise InputError("--fit", "name at least one field to fit")
    measured.check_stations([s.name for s in case.vehicle.stations])
    if band_hz is not None:
        measured = measured.within(read_band(band_hz, "band"))
    document = case.to_document()
    parameters = tuple(parse_fit(text, case, document) for text in fits)
    paths = [p.path for p in parameters]
    if len(set(paths)) != len(paths):
        raise InputError("--fit", f"each field once; got {', '.join(paths)}")
    data = np.stack([c.values for c in measured.channels])
    if np.any(data == 0):
        raise InputError("measured", "a measured FRF value is exactly zero: its log is not defined")
    model = _Model(case, assumption, measured, parameters, options)

    def values_of(x):
        return [p.from_coordinate(v) for p, v in zip(parameters, x, strict=True)]

    builds: dict[bytes, tuple] = {}  # x -> the model's FRFs, record and poles: each trial value built once

    def built(x):
        key = np.asarray(x, dtype=float).tobytes()
        if key not in builds:
            builds[key] = (model.frf(values_of(x)), model.last_record, model.last_poles)
        return builds[key]

    def frf(x):
        return built(x)[0]

    def stage(x_start, width_hz, tolerance, final=False):
        """One least-squares fit of the FRFs smoothed over `width_hz` (none for 0) from `x_start` on log
        magnitude and phase, each point weighted by the model there (:func:`_weights`); `final`: on the
        weighting's maximum-likelihood residual."""
        smooth = _smoother(measured.frequency_hz, width_hz)
        target = smooth(data)
        w = _weights(smooth(frf(x_start)), target, weighting)
        if final and weighting == "peak":
            w = None

        def residual(x):
            r = _residual(smooth(frf(x)), target, w)
            if on_evaluation is not None:
                on_evaluation(model.evaluations, 0.5 * float(r @ r))
            return r

        fit = least_squares(
            residual, x_start, jac=lambda x: _jacobian(residual, x, steps), bounds=(lower, upper),
            method="trf", x_scale=1.0, xtol=tolerance, ftol=tolerance, gtol=tolerance, max_nfev=60,
        )  # fmt: skip
        return fit, residual

    x0 = np.zeros(len(parameters))
    lower = np.array([p.to_coordinate(p.lower) for p in parameters])
    upper = np.array([p.to_coordinate(p.upper) for p in parameters])
    steps = np.full(len(parameters), STEP)
    initial = frf(x0)
    x = x0
    centre = 0.5 * (measured.frequency_hz[0] + measured.frequency_hz[-1])
    for share in SMOOTHING:
        x = stage(x, share * centre, 1e-4)[0].x
    x = stage(x, 0.0, 1e-4)[0].x
    fit, residual = stage(x, 0.0, 1e-10, final=True)
    initial_cost = 0.5 * float(np.sum(residual(x0) ** 2))
    x = fit.x
    updated, record, poles = built(x)
    r = residual(x)
    jac = _jacobian(residual, x, steps)
    # each channel's variance from its residuals (its share of the degrees of freedom), then the sandwich
    channels, points = data.shape
    parts = r.reshape(-1, channels, points)[:2]  # 1 − cos Δφ, the third part of a log residual: second order
    per_channel = (parts**2).sum(axis=(0, 2))
    first_order = 2 * channels * points
    dof = max(first_order - len(parameters), 1)
    variance = per_channel / (2 * points * dof / first_order)
    sigma2 = np.tile(np.repeat(variance, points), r.size // (channels * points))
    identifiable, warnings = _identifiability(jac, parameters)
    information = jac.T @ jac
    inverse = np.linalg.pinv(information, rcond=1e-14)
    covariance = inverse @ (jac.T * sigma2) @ jac @ inverse
    std_x = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = covariance / np.outer(std_x, std_x)
    correlation = np.nan_to_num(correlation)
    values = np.array(values_of(x))
    scale = np.array([v if p.log else p.scale for p, v in zip(parameters, values, strict=True)])
    std = np.abs(scale) * std_x
    for p, xk, lo, hi in zip(parameters, x, lower, upper, strict=True):
        if min(xk - lo, hi - xk) < AT_BOUND * max(1.0, hi - lo):
            warnings.append(f"{p.path} is at its bound ({p.shown(p.from_coordinate(xk))}): the data want it "
                            "beyond; its standard deviation does not hold")  # fmt: skip
    warnings += _narrow_modes(poles, measured.frequency_hz)
    if not fit.success:
        warnings.append(f"the fit did not converge: {fit.message}")
    return Update(
        case=case,
        assumption=assumption,
        measured=measured,
        parameters=parameters,
        values=values,
        std=std,
        correlation=correlation,
        cost=0.5 * float(r @ r),
        initial_cost=initial_cost,
        noise=np.sqrt(2 * variance),
        identifiable=identifiable,
        warnings=tuple(warnings),
        weighting=weighting,
        band_hz=(float(measured.frequency_hz[0]), float(measured.frequency_hz[-1])),
        initial_frf=initial,
        updated_frf=updated,
        document=trial_document(document, case, parameters, values),
        evaluations=model.evaluations,
        seconds=clock.perf_counter() - start,
        converged=bool(fit.success),
        message=str(fit.message),
        model=record,
    )


def updated_case(result: Update) -> Case:
    """The case with the fitted values (read from the updated document, with every check).

    Parameters
    ----------
    result : Update

    Returns
    -------
    Case
    """
    require(result, Update, "result", "update's result")
    return case_from_document(result.case.name, result.case.source, result.document)


def case_text(result: Update) -> str:
    """The updated case file: the whole case in SI (what :meth:`Case.to_document` writes) with the fitted
    values, and in comments on top where it came from, each value's 1σ and initial value, and what the data
    did not determine."""
    low, high = result.band_hz
    lines = [
        f"{result.case.title}: updated by lvtorsion update against measured FRFs",
        f"case: {result.case.source}; law: {result.assumption}; data: {result.measured.source}",
        f"channels: {', '.join(c.name for c in result.measured.channels)}; {low:g}-{high:g} Hz, "
        f"{result.measured.frequency_hz.size} frequencies; weighting: {result.weighting}",
        f"cost {result.initial_cost:.6g} -> {result.cost:.6g} ({result.evaluations} model builds)",
        "fitted (1σ from the Jacobian and the residuals, Laplace approximation):",
    ]
    for p, v, s in zip(result.parameters, result.values, result.std, strict=True):
        what = f" ({p.meaning})" if p.meaning else ""
        fitted = f"{v:.6g} ± {s:.3g} {p.unit}".rstrip()
        lines.append(f"  {p.path}{what} = {fitted} (was {p.shown(p.initial)})")
    if any(p.path.startswith("propellant.prony.") and p.path in SCALES for p in result.parameters):
        lines.append("  the Prony series is written as its scaled terms at the reference temperature")
    lines += [f"warning: {w}" for w in result.warnings]
    return dumps(result.document, lines)


#: The outputs whose chug peaks an update reports (a per-slice quantity: its worst slice).
CHUG_OUTPUTS = ("attach_accel", "propellant_interface_torque", "twist", "propellant_interface_shear_stress")


@dataclass(frozen=True)
class ChugEffect:
    """What an update did to the case's chug response: each of :data:`CHUG_OUTPUTS`'s peak |y| (SI, its
    unit) before and after, and the system's first elastic frequencies [Hz] before and after."""

    peaks: dict[str, tuple[float, float]]
    units: dict[str, str]
    frequencies_hz: tuple[np.ndarray, np.ndarray]
    chug: dict


def chug_effect(result: Update, modes: int = 6) -> ChugEffect:
    """The case's chug (its [chug] or the built-in one) run on the model before and after the update (each
    its reduced model, from rest, the exact zero-order-hold stepper)."""
    from .compare import Settings
    from .signals import Chug

    values = dict(result.case.chug)
    duration, step = values.pop("duration", Settings().duration), values.pop("step", Settings().step)
    chug = Chug(**values)
    torque = chug.torque(np.arange(0.0, duration + 0.5 * step, step))
    peaks, units, frequencies = {}, {}, []
    for case in (result.case, updated_case(result)):
        model = torsion_model(case, result.assumption)
        y = np.abs(model.stepper().simulate(torque, step)).max(axis=0)
        for name in CHUG_OUTPUTS:
            rows = [k for k, n in enumerate(model.output_units) if n == name or n.startswith(name + "_")]
            if rows:
                peaks.setdefault(name, []).append(float(y[rows].max()))
                units[name] = list(model.output_units.values())[rows[0]]
        elastic = model.omega[model.omega > 0][:modes] / (2 * np.pi)
        frequencies.append(elastic)
    return ChugEffect(
        {k: (v[0], v[1]) for k, v in peaks.items()},
        units,
        (frequencies[0], frequencies[1]),
        {
            "frequency_hz": chug.frequency,
            "amplitude_n_m": chug.amplitude,
            "duration_s": duration,
            "step_s": step,
        },
    )
