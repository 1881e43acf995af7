"""The main job: the booster-chug response of a case compared across propellant assumptions (report ch. V).

:func:`run_comparison` builds (or takes from the cache) one FMU per assumption, runs each with fmpy on the
input, checks the runs are complete, optionally verifies them against ``control.forced_response``, sweeps
the chug frequency across the first system modes (exact ZOH of the same state-space models, all
frequencies at once) and evaluates the frequency response. It returns data; :mod:`response.report` writes
the files.
"""

from __future__ import annotations

import time as clock
from dataclasses import dataclass, field

import numpy as np

from modal_model import Case, InputError
from modal_model.statespace import SLICE_OUTPUTS, TorsionStateSpace, slice_output
from modal_model.zoh import ZohStepper

from .fmu_cache import cached_fmu
from .frequency import FrequencyResponse, default_band, frequency_response, output_response
from .progress import Progress
from .run import TimeHistory, max_relative_difference, run_fmu, run_statespace
from .signals import Chug

#: The summary's quantities in report order: key -> (label, unit).
SUMMARY_QUANTITIES = {
    "peak_attach_accel_rad_s2": ("peak roll acceleration at the attachment", "rad/s²"),
    "rms_attach_accel_rad_s2": ("RMS roll acceleration at the attachment", "rad/s²"),
    "peak_propellant_interface_torque_n_m": ("peak torque through the propellant bonds, all slices", "N·m"),
    "peak_propellant_interface_shear_stress_pa": ("peak bond shear stress, worst slice", "Pa"),
    "peak_propellant_twist_rad": ("peak propellant twist (free face vs bond), worst slice", "rad"),
    "peak_twist_rad": ("peak vehicle twist (attachment vs input station)", "rad"),
}

#: Outputs whose peaks the summary reports, with their summary key. A per-slice prefix
#: (:data:`SLICE_PEAKS`) means the peak over the slices, and the summary says which slice it is.
PEAK_KEYS = {
    "attach_accel": "peak_attach_accel_rad_s2",
    "propellant_interface_torque": "peak_propellant_interface_torque_n_m",
    "propellant_interface_shear_stress": "peak_propellant_interface_shear_stress_pa",
    "propellant_twist": "peak_propellant_twist_rad",
    "twist": "peak_twist_rad",
}
SLICE_PEAKS = ("propellant_twist", "propellant_interface_shear_stress")


def slice_outputs(model: TorsionStateSpace, prefix: str) -> dict[str, str]:
    """Station -> output name of one per-slice quantity (e.g. ``propellant_twist``) of `model`."""
    if prefix not in SLICE_OUTPUTS:
        raise KeyError(prefix)
    return {s.station: slice_output(prefix, s.station) for s in model.second_order.coupled.slices}


def output_unit(model: TorsionStateSpace, name: str) -> str:
    """The unit of an output or of a per-slice prefix."""
    return model.output_units.get(name) or SLICE_OUTPUTS[name]


@dataclass(frozen=True)
class Settings:
    """How the comparison runs (SI).

    duration [s] and step [s] of the time histories (the FMU is exact for any step; the input is sampled
    and held per step); sweep on/off with `sweep_points` chug frequencies over `sweep_band` [Hz] (default:
    from half the lowest to 1.15 times the highest sixth elastic system frequency); verify against
    ``control.forced_response``.
    """

    duration: float = 2.0
    step: float = 5e-4
    sweep: bool = True
    sweep_points: int = 60
    sweep_band: tuple[float, float] | None = None
    verify: bool = False
    temperature_sweep: tuple[float, float, int] | None = None

    def __post_init__(self) -> None:
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise InputError("--duration", f"must be > 0 s; got {self.duration!r}")
        if not (np.isfinite(self.step) and 0 < self.step <= self.duration / 10):
            raise InputError(
                "--step", f"must be > 0 and at most a tenth of the duration; got {self.step!r} s"
            )
        if self.duration / self.step > 2_000_000:
            raise InputError("--step", "more than 2,000,000 steps: use a larger step or a shorter duration")
        if self.sweep_points < 3:
            raise InputError("--sweep-points", f"must be >= 3; got {self.sweep_points}")
        if self.sweep_band is not None:
            lo, hi = self.sweep_band
            if not (0 < lo < hi and np.isfinite(hi)):
                raise InputError("--sweep-band", f"needs 0 < low < high; got {self.sweep_band!r}")
        if self.temperature_sweep is not None:
            lo, hi, n = self.temperature_sweep
            if not (0 < lo < hi and np.isfinite(hi)):
                raise InputError("--temperature-sweep", "needs LOW < HIGH (absolute temperatures above 0 K)")
            if not 2 <= n <= 200:
                raise InputError("--temperature-sweep", f"N must lie in [2, 200]; got {n}")


@dataclass(frozen=True, eq=False)
class AssumptionResult:
    """One assumption's run (result object): the FMU's time history, its peaks and RMS values."""

    assumption: str
    model: TorsionStateSpace
    history: TimeHistory
    fmu: str
    from_cache: bool

    @property
    def system_frequencies_rad_s(self) -> list[float]:
        return [float(w) for w in self.model.omega[1:]]

    def worst_slice(self, prefix: str) -> str:
        """The station of the slice whose `prefix` output peaks highest."""
        names = slice_outputs(self.model, prefix)
        return max(names, key=lambda station: np.abs(self.history.outputs[names[station]]).max())

    def series(self, name: str) -> tuple[np.ndarray, str]:
        """An output's history, or for a per-slice prefix the worst slice's; with a label suffix."""
        if name in self.history.outputs:
            return self.history.outputs[name], ""
        station = self.worst_slice(name)
        return self.history.outputs[slice_outputs(self.model, name)[station]], f" (slice {station})"

    def peak(self, output: str) -> float:
        """Peak |output|; for a per-slice prefix the peak over the slices."""
        return float(np.abs(self.series(output)[0]).max())

    def rms(self, output: str) -> float:
        return float(np.sqrt(np.mean(self.history.outputs[output] ** 2)))


@dataclass(frozen=True, eq=False)
class Sweep:
    """Peak |output| against chug frequency, per assumption (result object)."""

    frequency_hz: np.ndarray
    chug: Chug
    peaks: dict[str, dict[str, np.ndarray]]
    worst_station: dict[str, dict[str, list[str]]] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class TemperatureSweep:
    """Peaks of the causal (prony) model against the propellant temperature (result object).

    Attributes
    ----------
    temperature_k : numpy.ndarray
    peaks : dict
        Output or per-slice prefix -> peak per temperature (the worst slice's for a prefix).
    stations : dict
        Per-slice prefix -> the worst slice per temperature.
    """

    temperature_k: np.ndarray
    peaks: dict[str, np.ndarray]
    stations: dict[str, list[str]]


#: What the causal comparison and the temperature sweep report: output or per-slice prefix.
CAUSAL_OUTPUTS = (
    "attach_accel",
    "propellant_interface_torque",
    "propellant_twist",
    "propellant_interface_shear_stress",
)


def _peaks_over_slices(model: TorsionStateSpace, y: np.ndarray) -> tuple[dict[str, float], dict[str, str]]:
    """Peak |y| of each causal output of one run (y: time x outputs); for a prefix the worst slice's."""
    names = list(model.output_units)
    peaks, stations = {}, {}
    for output in CAUSAL_OUTPUTS:
        if output in model.output_units:
            peaks[output] = float(np.abs(y[:, names.index(output)]).max())
            continue
        by_station = {
            s: float(np.abs(y[:, names.index(n)]).max()) for s, n in slice_outputs(model, output).items()
        }
        stations[output] = max(by_station, key=by_station.get)
        peaks[output] = by_station[stations[output]]
    return peaks, stations


def _temperature_sweep(
    case: Case, model_options: dict, settings: Settings, t: np.ndarray, torque: np.ndarray, progress: Progress
) -> TemperatureSweep:
    low, high, n = settings.temperature_sweep
    temperatures = np.linspace(low, high, n)
    peaks: dict[str, list[float]] = {o: [] for o in CAUSAL_OUTPUTS}
    stations: dict[str, list[str]] = {}
    for temperature in temperatures:
        model = case.with_temperature(float(temperature)).statespace("prony", **model_options)
        stepper = ZohStepper(
            *(np.asarray(x, dtype=float) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
        )
        values, where = _peaks_over_slices(model, stepper.simulate(torque, settings.step))
        for output, value in values.items():
            peaks[output].append(value)
        for output, station in where.items():
            stations.setdefault(output, []).append(station)
    progress.advance(note="temperature sweep")
    return TemperatureSweep(temperatures, {k: np.array(v) for k, v in peaks.items()}, stations)


def _causal_comparison(
    models: dict[str, TorsionStateSpace], sweep: Sweep | None, frequency_hz: float
) -> dict:
    """How far the report's quasi-elastic propellant (eq 2-39) is from the causal one: the ratio
    viscoelastic / prony of each output's response per unit torque at the chug frequency (worst slice for
    the per-slice ones), and of the sweep's peaks, min and max over the band."""
    w = np.array([2.0 * np.pi * frequency_hz])
    responses = {
        name: np.abs(output_response(models[name], slice(None), w)[:, 0])
        for name in ("viscoelastic", "prony")
    }

    def gain(name: str, output: str) -> float:
        model = models[name]
        names = [output] if output in model.output_units else list(slice_outputs(model, output).values())
        index = list(model.output_units)
        return max(responses[name][index.index(n)] for n in names)

    out = {
        "causal_assumption": "prony",
        "quasi_elastic_assumption": "viscoelastic",
        "at_chug_frequency_hz": frequency_hz,
        "ratio_at_chug": {o: gain("viscoelastic", o) / gain("prony", o) for o in CAUSAL_OUTPUTS},
    }
    if sweep is not None:
        out["ratio_over_sweep"] = {}
        for o in CAUSAL_OUTPUTS:
            ratio = sweep.peaks["viscoelastic"][o] / sweep.peaks["prony"][o]
            out["ratio_over_sweep"][o] = {"min": float(ratio.min()), "max": float(ratio.max())}
    return out


@dataclass(frozen=True, eq=False)
class Comparison:
    """Everything the report shows (result object)."""

    case: Case
    signal: object
    settings: Settings
    results: dict[str, AssumptionResult]
    bode: FrequencyResponse
    sweep: Sweep | None = None
    verification: float | None = None
    timings: dict[str, float] = field(default_factory=dict)
    backend: str = "pythonfmu"
    causal: dict | None = None
    temperatures: TemperatureSweep | None = None

    @property
    def time(self) -> np.ndarray:
        return next(iter(self.results.values())).history.time


def _sweep(
    models: dict[str, TorsionStateSpace], chug: Chug, settings: Settings, t: np.ndarray, progress: Progress
) -> Sweep:
    if settings.sweep_band is None:
        lowest = min(m.omega[1] for m in models.values()) / (2 * np.pi)
        sixth = max(m.omega[min(6, m.omega.size - 1)] for m in models.values()) / (2 * np.pi)
        band = (0.5 * lowest, 1.15 * sixth)
    else:
        band = settings.sweep_band
    freqs = np.linspace(band[0], band[1], settings.sweep_points)
    inputs = np.stack([chug.with_frequency(f).torque(t) for f in freqs], axis=1)
    peaks: dict[str, dict[str, np.ndarray]] = {}
    worst: dict[str, dict[str, list[str]]] = {}
    for name, model in models.items():
        stepper = ZohStepper(
            *(np.asarray(x, dtype=float) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
        )
        y = stepper.simulate(inputs, settings.step)  # (time, output, frequency)
        peaks[name] = {out: np.abs(y[:, i, :]).max(axis=0) for i, out in enumerate(model.output_units)}
        worst[name] = {}
        for prefix in SLICE_PEAKS:  # the peak over slices at each frequency, and which slice
            names = slice_outputs(model, prefix)
            stack = np.array([peaks[name][n] for n in names.values()])
            peaks[name][prefix] = stack.max(axis=0)
            worst[name][prefix] = [list(names)[k] for k in stack.argmax(axis=0)]
        progress.advance(note=f"sweep {name}")
    return Sweep(freqs, chug, peaks, worst)


def run_comparison(
    case: Case,
    signal,
    settings: Settings,
    sweep_chug: Chug | None = None,
    backend: str = "pythonfmu",
    model_options: dict | None = None,
) -> Comparison:
    """Run the comparison for every assumption the case has data for.

    Parameters
    ----------
    case : Case
        With [vehicle], [coupling] and an input station.
    signal
        A torque signal from :mod:`response.signals` (its ``torque(t)`` gives N·m).
    settings : Settings
    sweep_chug : Chug, optional
        Shape of the chug used by the frequency sweep (default: `signal` if it is a chug, else the default
        chug at the signal's amplitude).
    backend : {"pythonfmu", "native"}
        Which FMUs run the time histories.
    model_options : dict, optional
        Keyword arguments of :meth:`modal_model.Case.statespace` (basis, numbers of modes).
    """
    timings: dict[str, float] = {}
    start = clock.perf_counter()
    assumptions = case.assumptions()
    t = np.arange(0.0, settings.duration + 0.5 * settings.step, settings.step)
    torque = signal.torque(t)
    if not np.all(np.isfinite(torque)):
        raise InputError("input", "the torque signal has non-finite values")
    steps = (
        len(assumptions) * (2 if settings.sweep else 1)
        + (len(assumptions) if settings.verify else 0)
        + (1 if settings.temperature_sweep else 0)
        + 1
    )
    progress = Progress(steps, f"compare {case.name}")
    models = {a: case.statespace(a, **(model_options or {})) for a in assumptions}
    timings["models_s"] = clock.perf_counter() - start
    results = {}
    attach = case.system.attachments[0].station
    t0 = clock.perf_counter()
    for a, model in models.items():
        path, hit = cached_fmu(model, case.name, attach, backend)
        history = run_fmu(path, t, torque, next(iter(model.input_units)), list(model.output_units))
        results[a] = AssumptionResult(a, model, history, str(path), hit)
        progress.advance(note=f"FMU {a}")
    timings["fmu_build_and_run_s"] = clock.perf_counter() - t0
    verification = None
    if settings.verify:
        t0 = clock.perf_counter()
        verification = 0.0
        for a, model in models.items():
            reference = run_statespace(model, t, torque)
            verification = max(verification, max_relative_difference(results[a].history, reference))
            progress.advance(note=f"verify {a}")
        timings["verify_s"] = clock.perf_counter() - t0
    sweep = None
    if settings.sweep:
        t0 = clock.perf_counter()
        if sweep_chug is None:
            sweep_chug = (
                signal if isinstance(signal, Chug) else Chug(amplitude=float(np.abs(torque).max()) or 1.0)
            )
        sweep = _sweep(models, sweep_chug, settings, t, progress)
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
        if "prony" not in models:
            raise InputError("--temperature-sweep", f"case {case.name!r} has no prony propellant to sweep")
        t0 = clock.perf_counter()
        temperatures = _temperature_sweep(case, model_options or {}, settings, t, torque, progress)
        timings["temperature_sweep_s"] = clock.perf_counter() - t0
    progress.close()
    timings["total_compute_s"] = clock.perf_counter() - start
    return Comparison(
        case, signal, settings, results, bode, sweep, verification, timings, backend, causal, temperatures
    )
