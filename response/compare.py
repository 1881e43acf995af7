"""The main job: the booster-chug response of a case compared across propellant laws (report ch. V).

:func:`run_comparison` builds (or takes from the cache) one FMU per law, runs each with fmpy on the input,
checks the runs are complete, optionally verifies them against ``control.forced_response`` of the model
they were built from and the reduced model against the full one, sweeps the chug frequency across the
first system modes (exact ZOH of the same state-space models, all frequencies at once) and evaluates the
frequency response. It returns data; :mod:`response.report.comparison` writes the files.
"""

from __future__ import annotations

import dataclasses
import numbers
import time as clock
from dataclasses import dataclass, field

import numpy as np

from fmu_build.builder import check_request
from modal_model import Case, InputError
from modal_model.coupled.poles import Pole, system_frequencies
from modal_model.errors import require
from modal_model.models import ModelOptions, full_torsion_model, torsion_model
from modal_model.statespace.model import TorsionStateSpace
from modal_model.statespace.outputs import SUMMARY, worst
from modal_model.units import temperature_in

from .bond_stress import bond_stress_at
from .fmu_cache import cached_fmu
from .frequency import FrequencyResponse, default_band, frequency_response, output_response, read_band
from .progress import Progress
from .run import TimeHistory, max_relative_difference, run_fmu, run_length, run_statespace
from .signals import Chug, sampled_torque
from .sweep import Sweep, even_points, run_sweep
from .threads import describe as threads

#: The quantities the causal comparison and the temperature sweep report (per-slice ones: worst slice).
CAUSAL_OUTPUTS = (
    "attach_accel",
    "propellant_interface_torque",
    "propellant_twist",
    "propellant_interface_shear_stress",
)


@dataclass(frozen=True, kw_only=True)
class Settings:
    """How the comparison runs (SI; every duration, frequency and temperature may carry units: ``"2 s"``,
    ``("5 Hz", "60 Hz")``, ``("-40 degC", "60 degC", 11)``).

    Parameters
    ----------
    duration, step : float or str
        The time histories' length and step [s] (default 2 s, 0.5 ms), or with units; the FMU is exact for
        any step, the input is sampled and held over each.
    sweep : bool
        Each output's worst case over the chug frequency (:func:`~response.sweep.run_sweep`).
    sweep_points : int
        The sweep's even grid (>= 3).
    sweep_band : tuple, optional
        (low, high) [Hz] or with units (default :func:`~response.sweep.sweep_band`).
    verify : bool
        Also run ``control.forced_response`` of each FMU's model and the full model.
    temperature_sweep : tuple, optional
        (low, high, N) of the temperature-dependent law: temperatures in K or with units, N in [2, 200].
    """

    duration: float = 2.0
    step: float = 5e-4
    sweep: bool = True
    sweep_points: int = 60
    sweep_band: tuple[float, float] | None = None
    verify: bool = False
    temperature_sweep: tuple[float, float, int] | None = None

    def __post_init__(self) -> None:
        duration, step = run_length(self.duration, self.step)
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "step", step)
        if self.sweep_band is not None:
            object.__setattr__(self, "sweep_band", read_band(self.sweep_band, "sweep_band"))
        even_points(self.sweep_points, "sweep_points")
        if self.temperature_sweep is not None:
            given = self.temperature_sweep
            if not (isinstance(given, tuple | list) and len(given) == 3):
                raise InputError("temperature_sweep", f"must be (LOW, HIGH, N); got {given!r}")
            low, high, count = given
            if isinstance(count, bool) or not isinstance(count, numbers.Integral):
                raise InputError("temperature_sweep", f"N must be an integer; got {count!r}")
            lo, hi = (temperature_in(low, "temperature_sweep"), temperature_in(high, "temperature_sweep"))
            if not lo < hi:
                raise InputError("temperature_sweep", "needs LOW < HIGH (absolute temperatures above 0 K)")
            if not 2 <= count <= 200:
                raise InputError("temperature_sweep", f"N must lie in [2, 200]; got {count}")
            object.__setattr__(self, "temperature_sweep", (lo, hi, int(count)))

    def describe(self) -> dict:
        return {"duration_s": self.duration, "step_s": self.step, "sweep": self.sweep, "verify": self.verify}


@dataclass(frozen=True, eq=False, kw_only=True)
class AssumptionResult:
    """One law's run (result object): the FMU's time history, its peaks and RMS values."""

    assumption: str
    model: TorsionStateSpace
    history: TimeHistory
    fmu: str
    from_cache: bool

    @property
    def system_frequencies(self) -> list[Pole]:
        """Undamped modes, or damped poles for a law with its own loss (:mod:`modal_model.coupled.poles`)."""
        return system_frequencies(self.model)

    def worst_slice(self, key: str) -> str:
        """The station of the slice whose `key` output peaks highest."""
        peaks = {n: np.abs(v).max() for n, v in self.history.outputs.items()}
        return worst(self.model.outputs, key, peaks)[1]

    def series(self, key: str) -> tuple[np.ndarray, str]:
        """An output's history, or for a per-slice quantity the worst slice's; with a label suffix."""
        if key in self.history.outputs:
            return self.history.outputs[key], ""
        station = self.worst_slice(key)
        name = next(
            o.name for o in self.model.outputs if o.station == station and o.spec and o.spec.key == key
        )
        return self.history.outputs[name], f" (slice {station})"

    def peak(self, key: str) -> float:
        """Peak |output|; for a per-slice quantity the peak over the slices."""
        return float(np.abs(self.series(key)[0]).max())

    def rms(self, key: str) -> float:
        return float(np.sqrt(np.mean(self.series(key)[0] ** 2)))


@dataclass(frozen=True, eq=False, kw_only=True)
class TemperatureSweep:
    """Peaks of the temperature-dependent law against the propellant temperature (result object).

    Attributes
    ----------
    assumption : str
    temperature_k : numpy.ndarray
    peaks : dict
        Quantity -> peak per temperature (the worst slice's for a per-slice one).
    stations : dict
        Per-slice quantity -> the worst slice per temperature.
    """

    assumption: str
    temperature_k: np.ndarray
    peaks: dict[str, np.ndarray]
    stations: dict[str, list[str]]


def _peaks(model: TorsionStateSpace, y: np.ndarray, keys) -> tuple[dict[str, np.ndarray], dict[str, list]]:
    """Peak |y| (y: time x outputs [x runs]) of each quantity, the worst slice's for a per-slice one."""
    by_name = dict(zip(model.output_units, np.abs(y).max(axis=0), strict=True))
    peaks, stations = {}, {}
    for key in keys:
        peaks[key], where = worst(model.outputs, key, by_name)
        if where is not None:
            stations[key] = where
    return peaks, stations


def _temperature_sweep(
    case: Case, options: ModelOptions, settings: Settings, torque: np.ndarray, progress: Progress
) -> TemperatureSweep:
    law = next((name for name, law in case.laws().items() if law.temperature_dependent), None)
    if law is None:
        raise InputError(
            "temperature_sweep", f"case {case.name!r} has no temperature-dependent propellant law"
        )
    low, high, n = settings.temperature_sweep
    temperatures = np.linspace(low, high, n)
    peaks: dict[str, list] = {o: [] for o in CAUSAL_OUTPUTS}
    stations: dict[str, list[str]] = {}
    for temperature in temperatures:
        model = torsion_model(case.with_temperature(float(temperature)), law, options)
        values, where = _peaks(model, model.stepper().simulate(torque, settings.step), CAUSAL_OUTPUTS)
        for key, value in values.items():
            peaks[key].append(float(value))
        for key, station in where.items():
            stations.setdefault(key, []).append(station)
    progress.advance(note="temperature sweep")
    return TemperatureSweep(
        assumption=law,
        temperature_k=temperatures,
        peaks={k: np.array(v) for k, v in peaks.items()},
        stations=stations,
    )


def _causal_comparison(
    models: dict[str, TorsionStateSpace], sweep: Sweep | None, frequency_hz: float
) -> dict:
    """How far the report's quasi-elastic propellant (eq 2-39) is from the causal one: the ratio
    viscoelastic / prony of each quantity's response per unit torque at the chug frequency (worst slice for
    the per-slice ones), and of the sweep's peaks, min and max over the band."""
    w = np.array([2.0 * np.pi * frequency_hz])

    def gain(name: str, key: str) -> float:
        model = models[name]
        h = np.abs(output_response(model, slice(None), w)[:, 0])
        return float(worst(model.outputs, key, dict(zip(model.output_units, h, strict=True)))[0])

    out = {
        "causal_assumption": "prony",
        "quasi_elastic_assumption": "viscoelastic",
        "at_chug_frequency_hz": frequency_hz,
        "ratio_at_chug": {o: gain("viscoelastic", o) / gain("prony", o) for o in CAUSAL_OUTPUTS},
    }
    if sweep is not None:
        out["ratio_over_sweep"] = {}
        for o in CAUSAL_OUTPUTS:
            ratio = sweep.on_even_grid("viscoelastic", o) / sweep.on_even_grid("prony", o)
            out["ratio_over_sweep"][o] = {"min": float(ratio.min()), "max": float(ratio.max())}
    return out


@dataclass(frozen=True, eq=False, kw_only=True)
class Comparison:
    """Everything the report shows (result object).

    `verification`: the largest relative difference of the FMUs' runs against ``control.forced_response``
    of the models they were built from, and of those (reduced) models against the full ones.
    """

    case: Case
    signal: object
    settings: Settings
    options: ModelOptions
    results: dict[str, AssumptionResult]
    bode: FrequencyResponse
    sweep: Sweep | None = None
    verification: dict[str, float] | None = None
    timings: dict[str, float] = field(default_factory=dict)
    backend: str = "pythonfmu"
    causal: dict | None = None
    temperatures: TemperatureSweep | None = None
    numerics: dict = field(default_factory=dict)
    bond_stress: list = field(default_factory=list)

    @property
    def time(self) -> np.ndarray:
        return next(iter(self.results.values())).history.time


def run_comparison(
    case: Case,
    signal=None,
    settings: Settings | None = None,
    sweep_chug: Chug | None = None,
    backend: str = "pythonfmu",
    options: ModelOptions | None = None,
) -> Comparison:
    """Run the comparison for every propellant law the case has data for.

    Long because it runs the job's steps in order, each timed (models, FMUs, verification, sweep, frequency
    response, causal and temperature comparisons, bond stress); each step's work is in its own module.

    Parameters
    ----------
    case : Case
        With [vehicle], [coupling] and an input station.
    signal : Chug, SineDwell, Chirp or MeasuredTrace, optional
        A torque signal from :mod:`response.signals` (its ``torque(t)`` gives N·m); default the case's
        ``[chug]``.
    settings : Settings, optional
        Default: the case's ``[chug]`` duration and step, the sweep on.
    sweep_chug : Chug, optional
        Shape of the chug used by the frequency sweep (default: `signal` if it is a chug, else the default
        chug at the signal's amplitude).
    backend : {"pythonfmu", "native"}
        Which FMUs run the time histories.
    options : ModelOptions, optional
        How the models are built (:mod:`modal_model.models`).
    """
    require(case, Case, "case", "a Case (load_case)")
    if signal is None or settings is None:
        values = dict(case.chug)
        run = {k: values.pop(k) for k in ("duration", "step") if k in values}
        signal = Chug(**values) if signal is None else signal
        settings = Settings(**run) if settings is None else settings
    check_request(backend, 2)
    # the torque diagram needs every section's torque
    options = dataclasses.replace(ModelOptions() if options is None else options, section_torques=True)
    timings: dict[str, float] = {}
    start = clock.perf_counter()
    assumptions = case.assumptions()
    t = np.arange(0.0, settings.duration + 0.5 * settings.step, settings.step)
    torque = sampled_torque(signal, t)
    steps = (
        len(assumptions) * (2 if settings.sweep else 1)
        + (len(assumptions) if settings.verify else 0)
        + (1 if settings.temperature_sweep else 0)
        + 1
    )
    progress = Progress(steps, f"compare {case.name}")
    models = {a: torsion_model(case, a, options) for a in assumptions}
    timings["models_s"] = clock.perf_counter() - start
    results = {}
    t0 = clock.perf_counter()
    for a, model in models.items():
        path, hit = cached_fmu(model, backend)
        history = run_fmu(path, t, torque, next(iter(model.input_units)), list(model.output_units))
        results[a] = AssumptionResult(
            assumption=a, model=model, history=history, fmu=str(path), from_cache=hit
        )
        progress.advance(note=f"FMU {a}")
    timings["fmu_build_and_run_s"] = clock.perf_counter() - t0
    verification = None
    if settings.verify:
        t0 = clock.perf_counter()
        verification = {"fmu_vs_statespace": 0.0, "reduced_vs_full": 0.0}
        for a, model in models.items():
            reference = run_statespace(model, t, torque)
            verification["fmu_vs_statespace"] = max(
                verification["fmu_vs_statespace"], max_relative_difference(results[a].history, reference)
            )
            full = full_torsion_model(case, a, options)
            y_full = full.stepper().simulate(torque, settings.step)
            y = model.stepper().simulate(torque, settings.step)
            scale = np.abs(y_full).max(axis=0)
            scale = np.where(scale > 0, scale, 1.0)
            verification["reduced_vs_full"] = max(
                verification["reduced_vs_full"], float((np.abs(y - y_full).max(axis=0) / scale).max())
            )
            progress.advance(note=f"verify {a}")
        timings["verify_s"] = clock.perf_counter() - t0
    sweep = None
    if settings.sweep:
        t0 = clock.perf_counter()
        if sweep_chug is None:
            sweep_chug = (
                signal if isinstance(signal, Chug) else Chug(amplitude=float(np.abs(torque).max()) or 1.0)
            )
        sweep = run_sweep(
            models, sweep_chug, duration=settings.duration, step=settings.step, points=settings.sweep_points,
            band=settings.sweep_band, progress=progress,
        )  # fmt: skip
        timings["sweep_s"] = clock.perf_counter() - t0
    t0 = clock.perf_counter()
    bode = frequency_response(models, "attach_accel", default_band(models, points=240))
    progress.advance(note="frequency response")
    timings["bode_s"] = clock.perf_counter() - t0
    causal = None
    if {"viscoelastic", "prony"} <= set(models):
        chug_f = getattr(signal, "frequency", None) or (
            sweep_chug.frequency if sweep_chug else Chug().frequency
        )
        causal = _causal_comparison(models, sweep, float(chug_f))
    temperatures = None
    if settings.temperature_sweep is not None:
        t0 = clock.perf_counter()
        temperatures = _temperature_sweep(case, options, settings, torque, progress)
        timings["temperature_sweep_s"] = clock.perf_counter() - t0
    bond = []
    if case.require_system().coupling_model == "solid":  # the stress over the whole face, at the chug's f
        t0 = clock.perf_counter()
        chug_f = getattr(signal, "frequency", None) or Chug().frequency
        amplitude = getattr(signal, "amplitude", None) or float(np.abs(torque).max())
        bond = [
            bond_stress_at(case, a, float(chug_f), float(amplitude), options)
            for a, m in models.items()
            if m.law.deformable
        ]
        timings["bond_stress_s"] = clock.perf_counter() - t0
    progress.close()
    timings["total_compute_s"] = clock.perf_counter() - start
    return Comparison(
        case=case,
        signal=signal,
        settings=settings,
        options=options,
        results=results,
        bode=bode,
        sweep=sweep,
        verification=verification,
        timings=timings,
        backend=backend,
        causal=causal,
        temperatures=temperatures,
        numerics=threads(),
        bond_stress=bond,
    )


__all__ = [
    "CAUSAL_OUTPUTS",
    "SUMMARY",
    "AssumptionResult",
    "Comparison",
    "Settings",
    "Sweep",
    "run_comparison",
]
