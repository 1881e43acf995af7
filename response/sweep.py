"""The chug-frequency sweep: each output's worst case over the chug frequency, found rather than sampled.

An evenly spaced sweep misses resonant peaks narrower than its spacing (atlas-fire: 2.45 Hz apart against
a 1.6 Hz half-power width at 40 Hz), so the worst case it reports errs on the unsafe side. Here:

1. **The band** spans the lightly damped system modes (ζ below :data:`LIGHTLY_DAMPED`; a nearly critically
   damped Prony pole is a relaxation, not a resonance the chug can tune to): from half the lowest to 1.15
   times the sixth (:func:`sweep_band`), or the user's.
2. **Where the peaks are**: every output's steady-state frequency response on a log grid whose spacing is a
   quarter of the lightest half-power width, its local maxima placed by a parabola through log |H| and
   their half-power widths read off the grid (:func:`resonances`). Cheap: the models' modal form.
3. **The transients** run at an even grid over the band (the sweep's points) plus, around each output's
   two highest resonances, three chug frequencies across the half-power width; then, for every output,
   three times more at the midpoints between its best frequency and its neighbours, halving the spacing.
   A finite chug's spectrum is wider than a line, so its worst frequency is near, not at, the
   steady-state peak: the refinement is on the transient itself.

The estimated tolerance (:attr:`Sweep.tolerance`) is the largest gap, over the outputs, between the best
transient peak and the vertex of a parabola through it and its two neighbours: how much a finer search
could still add. Tested against a sweep 15 times finer. The absolute roll angles (``attach_angle``, the
input's ``<name>_angle``, angle ports) are left out of it: under a net torque they carry the rigid roll's
drift, whose size ripples with the chug frequency (the impulse of a held sine) every 1/hold Hz, no
resonance to find; their worst case over the sweep is the largest on the points run.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import numpy as np

from modal_model import InputError
from modal_model.coupled.poles import poles, system_frequencies
from modal_model.statespace.model import TorsionStateSpace
from modal_model.statespace.outputs import worst
from modal_model.statespace.reduction import LIGHTLY_DAMPED, SWEEP_MODES, SWEEP_TOP

from .frequency import as_models, output_response, read_band
from .run import run_length
from .signals import Chug
from .transient import modal_transient

#: The lightest damping ratio the peak search resolves (an undamped model's peaks are infinite).
SMALLEST_RATIO = 2e-3
#: Rounds of halving the spacing around each output's best chug frequency.
REFINEMENTS = 3
#: Transient columns simulated at once (the outputs of each over the whole run are held in memory).
CHUNK = 32


@dataclass(frozen=True, eq=False, kw_only=True)
class Sweep:
    """Peak |output| against chug frequency, per law (result object).

    Attributes
    ----------
    frequency_hz : dict
        Law -> the chug frequencies its transients ran at [Hz], ascending (the even grid and the
        refinement around the resonances: each law has its own).
    chug : Chug
        The chug's shape (its frequency is what varies).
    peaks : dict
        Law -> output name (and, for a per-slice or per-section quantity, its key: the worst part) ->
        peak per frequency.
    worst_station : dict
        Law -> per-part quantity -> the worst part (slice station or section) per frequency.
    band : tuple of float
        The band [Hz].
    even_hz : numpy.ndarray
        The even grid [Hz] (every law ran there; the rest are each law's refinement).
    tolerance : dict
        Law -> the estimated relative gap between each output's reported worst case and the true one
        (module docstring), its largest over the outputs.
    """

    frequency_hz: dict[str, np.ndarray]
    chug: Chug
    peaks: dict[str, dict[str, np.ndarray]]
    worst_station: dict[str, dict[str, list[str]]] = field(default_factory=dict)
    band: tuple[float, float] = (0.0, 0.0)
    even_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tolerance: dict[str, float] = field(default_factory=dict)

    def on_even_grid(self, assumption: str, output: str) -> np.ndarray:
        """One law's peaks at the even grid's frequencies (the points every law ran at)."""
        return self.peaks[assumption][output][np.isin(self.frequency_hz[assumption], self.even_hz)]

    def worst_case(self, assumption: str, output: str) -> dict:
        """The largest peak of one output (or quantity) over the sweep: peak, chug frequency [Hz] and, for
        a per-part quantity, the part."""
        values = self.peaks[assumption][output]
        k = int(np.argmax(values))
        found = {"peak": float(values[k]), "at_hz": float(self.frequency_hz[assumption][k])}
        stations = self.worst_station.get(assumption, {})
        if output in stations and found["peak"] > 0.0:  # a quantity zero everywhere has no worst part
            found["station"] = stations[output][k]
        return found


def _lightly_damped_hz(model: TorsionStateSpace) -> np.ndarray:
    """The model's elastic system frequencies [Hz] with ζ below :data:`LIGHTLY_DAMPED` (undamped modes of a
    law without its own loss count as lightly damped: its damping is the case's small ratios)."""
    found = system_frequencies(model)
    return np.array(
        [p.frequency_hz for p in found if p.damping_ratio is None or p.damping_ratio < LIGHTLY_DAMPED]
    )


def sweep_band(models: dict[str, TorsionStateSpace], modes: int = SWEEP_MODES) -> tuple[float, float]:
    """From half the lowest to :data:`SWEEP_TOP` times the `modes`-th lightly damped elastic system
    frequency [Hz] over the models (the rule the reduction's automatic bandwidth takes too, stated once in
    :mod:`modal_model.statespace.reduction`).

    Parameters
    ----------
    models : dict
        Law -> model.
    modes : int

    Returns
    -------
    tuple of float
    """
    models = as_models(models)
    frequencies = [_lightly_damped_hz(m) for m in models.values()]
    frequencies = [f for f in frequencies if f.size]
    if not frequencies:
        raise InputError("sweep_band", "no lightly damped system mode to sweep over: give --sweep-band")
    lowest = min(f[0] for f in frequencies)
    highest = max(f[min(modes, f.size) - 1] for f in frequencies)
    return 0.5 * lowest, SWEEP_TOP * highest


@dataclass(frozen=True)
class Resonance:
    """A local maximum of some output's steady-state response: where [Hz] and its half-power width [Hz]."""

    frequency_hz: float
    width_hz: float


def _smallest_ratio(model: TorsionStateSpace) -> float:
    """The lightest damping ratio of the model's poles (the grid's spacing follows it)."""
    ratios = [p.damping_ratio for p in poles(model) if p.kind == "oscillatory"]
    return max(min(ratios, default=0.02), SMALLEST_RATIO)


def resonances(model: TorsionStateSpace, band: tuple[float, float], per_output: int = 2) -> list[Resonance]:
    """The `per_output` highest local maxima in `band` of every output's |H(iω)| (module docstring, step 2),
    merged where two outputs peak within half a width of each other."""
    ratio = _smallest_ratio(model)
    step = 0.5 * ratio  # a quarter of the relative half-power width 2ζ
    count = int(np.ceil(np.log(band[1] / band[0]) / np.log1p(step))) + 1
    f = np.geomspace(band[0], band[1], max(count, 16))
    magnitude = np.abs(output_response(model, slice(None), 2 * np.pi * f))  # (outputs, frequencies)
    log = np.log(np.maximum(magnitude, 1e-300))
    inner = (log[:, 1:-1] > log[:, :-2]) & (log[:, 1:-1] >= log[:, 2:]) & (magnitude[:, 1:-1] > 0)
    found: list[Resonance] = []
    for row, k in _highest(inner, magnitude[:, 1:-1], per_output):
        k = k + 1
        left, centre, right = log[row, k - 1 : k + 2]
        curvature = left - 2 * centre + right
        offset = 0.5 * (left - right) / curvature if curvature < 0 else 0.0
        at = float(np.exp(np.log(f[k]) + offset * np.log(f[k + 1] / f[k])))
        half = centre - 0.5 * np.log(2.0)
        below = np.flatnonzero(log[row, :k] < half)
        above = np.flatnonzero(log[row, k:] < half)
        low = f[below[-1]] if below.size else f[0]
        high = f[k + above[0]] if above.size else f[-1]
        found.append(Resonance(at, float(min(high - low, 2.0 * at))))
    found.sort(key=lambda r: r.frequency_hz)
    merged: list[Resonance] = []
    for r in found:
        if merged and r.frequency_hz - merged[-1].frequency_hz < 0.5 * min(r.width_hz, merged[-1].width_hz):
            continue
        merged.append(r)
    return merged


def _highest(maxima: np.ndarray, magnitude: np.ndarray, count: int) -> list[tuple[int, int]]:
    """(output, grid index) of each output's `count` highest local maxima."""
    chosen = []
    for row in range(maxima.shape[0]):
        at = np.flatnonzero(maxima[row])
        chosen += [(row, int(k)) for k in at[np.argsort(magnitude[row, at])[::-1][:count]]]
    return chosen


def _transient_peaks(model, chug: Chug, t: np.ndarray, step: float, frequencies: np.ndarray) -> np.ndarray:
    """Peak |y| over the run per output and chug frequency: (outputs, frequencies), by the exact modal
    transient (FFT convolution, 1.6 times the stepper's speed on the prony model; the stepper where the
    eigenvectors are too ill conditioned for it)."""
    try:
        transient = modal_transient(model)
    except np.linalg.LinAlgError:
        transient = model.stepper()
    out = np.empty((len(model.output_units), frequencies.size))
    for start in range(0, frequencies.size, CHUNK):
        chunk = frequencies[start : start + CHUNK]
        inputs = np.stack([chug.with_frequency(f).torque(t) for f in chunk], axis=1)
        out[:, start : start + chunk.size] = np.abs(transient.simulate(inputs, step)).max(axis=0)
    return out


def _refine(frequencies: np.ndarray, peaks: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    """New chug frequencies: for every output, the midpoints between its best one and its neighbours."""
    order = np.argsort(frequencies)
    f, p = frequencies[order], peaks[:, order]
    added = set()
    for k in np.unique(p.argmax(axis=1)):
        if k > 0:
            added.add(float(0.5 * (f[k - 1] + f[k])))
        if k + 1 < f.size:
            added.add(float(0.5 * (f[k] + f[k + 1])))
    new = np.array(sorted(added - set(f.tolist())))
    return new[(new >= band[0]) & (new <= band[1])]


def _drifts(output) -> bool:
    """An absolute roll angle: the rigid roll's drift under the chug's net impulse, which ripples with the
    chug frequency (the impulse of a held sine) instead of peaking at a resonance: reported, not refined."""
    return output.motion and output.unit == "rad"


def _gap(frequencies: np.ndarray, peaks: np.ndarray) -> float:
    """The largest relative amount a parabola through each output's best point and its neighbours puts
    above that point (the module docstring's tolerance)."""
    order = np.argsort(frequencies)
    f, p = frequencies[order], peaks[:, order]
    gap = 0.0
    for row in p:
        k = int(row.argmax())
        if row[k] <= 0.0 or k == 0 or k == f.size - 1:
            continue
        x, y = f[k - 1 : k + 2], row[k - 1 : k + 2]
        a, b, c = np.polyfit(x - x[1], y, 2)
        if a < 0:
            vertex = c - b * b / (4 * a)
            gap = max(gap, float(vertex / row[k] - 1.0))
    return gap


def even_points(value: object, field: str) -> int:
    """The sweep's even grid: an integer >= 3."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 3:
        raise InputError(field, f"must be an integer >= 3; got {value!r}")
    return int(value)


def run_sweep(
    models: dict[str, TorsionStateSpace],
    chug: Chug | None = None,
    *,
    duration: float | str = 2.0,
    step: float | str = 5e-4,
    points: int = 60,
    band: tuple | None = None,
    progress=None,
) -> Sweep:
    """The sweep of every law (module docstring): the transient at the chug frequencies that find each
    output's worst case.

    Parameters
    ----------
    models : dict or TorsionStateSpace
        Law -> model (:func:`modal_model.case_models`), or one model.
    chug : Chug, optional
        The chug's shape (default :class:`Chug`'s); its frequency varies.
    duration, step : float or str
        The run [s], or with units (``"2 s"``, ``"0.5 ms"``).
    points : int
        The even grid's points (>= 3).
    band : tuple, optional
        (low, high) [Hz] or with units (``("5 Hz", "60 Hz")``); default :func:`sweep_band`.
    progress : Progress, optional
        Advanced once per law (:class:`response.progress.Progress`).

    Returns
    -------
    Sweep
    """
    models = as_models(models)
    duration, step = run_length(duration, step)
    points = even_points(points, "sweep_points")
    chug = Chug() if chug is None else chug
    t = np.arange(0.0, duration + 0.5 * step, step)
    band = sweep_band(models) if band is None else read_band(band, "sweep_band")
    even = np.linspace(band[0], band[1], points)
    frequencies, peaks, stations, tolerance = {}, {}, {}, {}
    for name, model in models.items():
        found = resonances(model, band)
        around = [r.frequency_hz + x * r.width_hz for r in found for x in (-0.25, 0.0, 0.25)]
        f = np.unique(np.concatenate([even, np.clip(around, band[0], band[1])]))
        y = _transient_peaks(model, chug, t, step, f)
        for _ in range(REFINEMENTS):
            new = _refine(f, y, band)
            if new.size:
                f = np.concatenate([f, new])
                y = np.concatenate([y, _transient_peaks(model, chug, t, step, new)], axis=1)
        order = np.argsort(f)
        f, y = f[order], y[:, order]
        resonant = [k for k, o in enumerate(model.outputs) if not _drifts(o)]
        frequencies[name], tolerance[name] = f, _gap(f, y[resonant])
        by_name = dict(zip(model.output_units, y, strict=True))
        peaks[name], stations[name] = dict(by_name), {}
        for o in model.outputs:  # each per-part quantity once: its worst slice or section per frequency
            if o.spec is not None and o.spec.per_part and o.spec.key not in peaks[name]:
                peaks[name][o.spec.key], stations[name][o.spec.key] = worst(
                    model.outputs, o.spec.key, by_name
                )
        if progress is not None:
            progress.advance(note=f"sweep {name}")
    return Sweep(
        frequency_hz=frequencies,
        chug=chug,
        peaks=peaks,
        worst_station=stations,
        band=(float(band[0]), float(band[1])),
        even_hz=even,
        tolerance=tolerance,
    )
