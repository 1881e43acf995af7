"""Input torque signals: the parametric booster chug, a sine dwell, a chirp, and a measured CSV trace.

All results are linear in the amplitude (the model is linear and starts from rest): doubling the torque
doubles every response, so results are also reported per unit torque where that helps.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from modal_model import InputError
from modal_model.case.chug import CHUG_FREQUENCY_HZ
from modal_model.errors import require
from modal_model.units import quantity_in, read_table, require_finite


def _in_si(signal, name: str, unit: str, rule: str = "positive") -> None:
    """Field `name` of a frozen signal as a number in `unit`, from a number (in `unit`), a string with units
    (``"40 Hz"``) or a pint quantity; `rule` "positive", "non-negative" or "any"."""
    field = f"{signal.kind}.{name}"
    value = quantity_in(getattr(signal, name), unit, field, positive=rule == "positive")
    if rule == "non-negative":
        value = require_finite(value, field, positive=False, minimum=0.0)
    object.__setattr__(signal, name, value)


def sampled_torque(signal: object, time: np.ndarray, field: str = "signal") -> np.ndarray:
    """`signal`'s torque [N·m] at `time`, checked: a signal of this module (anything with ``torque(t)``)
    whose values are finite."""
    if not callable(getattr(signal, "torque", None)):
        raise InputError(
            field, f"must be a torque signal (Chug, SineDwell, Chirp or read_trace's); got {signal!r}"
        )
    torque = np.asarray(signal.torque(time), dtype=float)
    if torque.shape != np.shape(time) or not np.all(np.isfinite(torque)):
        raise InputError(field, "the torque signal must give one finite value per time")
    return torque


@dataclass(frozen=True)
class Chug:
    """Booster-engine "chug" at shutdown (report ch. V; its measured input, fig. 15, is missing).

    A sine of the given frequency that starts at `onset`, ramps linearly to full amplitude over
    `ramp_cycles` cycles, holds for `hold`, then decays exponentially with time constant `decay`.
    Defaults are assumptions, justified in docs/VALIDATION.md (section 6).

    Parameters
    ----------
    frequency : float or str
        [Hz], or with units (``"40 Hz"``, ``"251.3 rad/s"``).
    amplitude : float or str
        [N·m], or with units (``"10 kN*m"``).
    onset, hold, decay : float or str
        [s], or with units (``"100 ms"``).
    ramp_cycles : float
    """

    frequency: float = CHUG_FREQUENCY_HZ
    amplitude: float = 1.0e4
    onset: float = 0.1
    ramp_cycles: float = 3.0
    hold: float = 0.5
    decay: float = 0.2

    kind = "chug"

    def __post_init__(self) -> None:
        _in_si(self, "frequency", "Hz")
        _in_si(self, "amplitude", "N*m", "any")
        _in_si(self, "onset", "s", "non-negative")
        _in_si(self, "ramp_cycles", "dimensionless", "non-negative")
        _in_si(self, "hold", "s", "non-negative")
        _in_si(self, "decay", "s")

    def torque(self, t: np.ndarray) -> np.ndarray:
        tau = np.asarray(t, dtype=float) - self.onset
        ramp = self.ramp_cycles / self.frequency
        envelope = np.where(tau < 0.0, 0.0, 1.0)
        if ramp > 0.0:
            envelope = envelope * np.clip(tau / ramp, 0.0, 1.0)
        envelope = envelope * np.exp(-np.clip(tau - ramp - self.hold, 0.0, None) / self.decay)
        return self.amplitude * envelope * np.sin(2.0 * np.pi * self.frequency * np.clip(tau, 0.0, None))

    def with_frequency(self, frequency: float) -> Chug:
        return Chug(frequency, self.amplitude, self.onset, self.ramp_cycles, self.hold, self.decay)

    def text(self) -> str:
        """The input in words, for a report."""
        return (
            f"booster chug at {self.frequency:g} Hz ({2 * math.pi * self.frequency:.1f} rad/s), amplitude "
            f"{self.amplitude:g} N·m, from {self.onset:g} s, ramped over {self.ramp_cycles:g} cycles, held "
            f"{self.hold:g} s, then decaying with a {self.decay:g} s time constant"
        )

    def describe(self) -> dict:
        d = asdict(self)
        return {
            "kind": self.kind,
            "frequency_hz": d.pop("frequency"),
            "amplitude_n_m": d.pop("amplitude"),
            "onset_s": d.pop("onset"),
            "ramp_cycles": d.pop("ramp_cycles"),
            "hold_s": d.pop("hold"),
            "decay_s": d.pop("decay"),
        }


@dataclass(frozen=True)
class SineDwell:
    """A sine of constant amplitude from `onset` on (frequency [Hz], amplitude [N·m], onset [s]; each a number
    in that unit or a string with units, as :class:`Chug`'s).

    Parameters
    ----------
    frequency : float or str
        [Hz], or with units.
    amplitude : float or str
        [N·m], or with units.
    onset : float or str
        [s], or with units.
    """

    frequency: float
    amplitude: float = 1.0e4
    onset: float = 0.0

    kind = "sine"

    def __post_init__(self) -> None:
        _in_si(self, "frequency", "Hz")
        _in_si(self, "amplitude", "N*m", "any")
        _in_si(self, "onset", "s", "non-negative")

    def torque(self, t: np.ndarray) -> np.ndarray:
        tau = np.asarray(t, dtype=float) - self.onset
        return np.where(tau < 0.0, 0.0, self.amplitude * np.sin(2.0 * np.pi * self.frequency * tau))

    def describe(self) -> dict:
        return {
            "kind": self.kind,
            "frequency_hz": self.frequency,
            "amplitude_n_m": self.amplitude,
            "onset_s": self.onset,
        }

    def text(self) -> str:
        return (
            f"sine dwell at {self.frequency:g} Hz ({2 * math.pi * self.frequency:.1f} rad/s), amplitude "
            f"{self.amplitude:g} N·m, from {self.onset:g} s"
        )


@dataclass(frozen=True)
class Chirp:
    """A swept sine from f0 to f1 [Hz] over `sweep_time` [s], linear or logarithmic in frequency (each a
    number in that unit or a string with units, as :class:`Chug`'s).

    Parameters
    ----------
    f0, f1 : float or str
        [Hz], or with units.
    sweep_time : float or str
        [s], or with units; zero torque after it.
    amplitude : float or str
        [N·m], or with units.
    method : {"linear", "log"}
    """

    f0: float
    f1: float
    sweep_time: float
    amplitude: float = 1.0e4
    method: str = "linear"

    kind = "chirp"

    def __post_init__(self) -> None:
        _in_si(self, "f0", "Hz")
        _in_si(self, "f1", "Hz")
        _in_si(self, "sweep_time", "s")
        _in_si(self, "amplitude", "N*m", "any")
        if self.method not in ("linear", "log"):
            raise InputError("chirp.method", f"must be 'linear' or 'log'; got {self.method!r}")

    def torque(self, t: np.ndarray) -> np.ndarray:
        tau = np.clip(np.asarray(t, dtype=float), 0.0, self.sweep_time)
        if self.method == "linear":
            phase = 2 * np.pi * (self.f0 * tau + 0.5 * (self.f1 - self.f0) / self.sweep_time * tau**2)
        elif self.f1 == self.f0:
            phase = 2 * np.pi * self.f0 * tau
        else:
            k = (self.f1 / self.f0) ** (1.0 / self.sweep_time)
            phase = 2 * np.pi * self.f0 * (k**tau - 1.0) / math.log(k)
        return np.where(np.asarray(t) <= self.sweep_time, self.amplitude * np.sin(phase), 0.0)

    def describe(self) -> dict:
        return {
            "kind": self.kind,
            "f0_hz": self.f0,
            "f1_hz": self.f1,
            "sweep_time_s": self.sweep_time,
            "amplitude_n_m": self.amplitude,
            "method": self.method,
            "frequency_hz": None,
        }

    def text(self) -> str:
        return (
            f"{self.method} chirp from {self.f0:g} to {self.f1:g} Hz over {self.sweep_time:g} s, amplitude "
            f"{self.amplitude:g} N·m"
        )


@dataclass(frozen=True, eq=False)
class MeasuredTrace:
    """A measured torque history, linearly interpolated between its samples and zero before the first and
    after the last (a trace that does not end at zero steps to zero there); each communication step then
    holds the value at its start.

    Attributes
    ----------
    source : str
        The file it was read from.
    time : numpy.ndarray
        [s], strictly increasing.
    values : numpy.ndarray
        The torque [N·m] at `time`.
    """

    source: str
    time: np.ndarray
    values: np.ndarray

    kind = "csv"

    def torque(self, t: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(t, dtype=float), self.time, self.values, left=0.0, right=0.0)

    @property
    def amplitude(self) -> float:
        return float(np.abs(self.values).max())

    def describe(self) -> dict:
        return {
            "kind": self.kind,
            "file": self.source,
            "samples": int(self.time.size),
            "amplitude_n_m": self.amplitude,
            "frequency_hz": None,
            "start_s": float(self.time[0]),
            "end_s": float(self.time[-1]),
        }

    def text(self) -> str:
        return (
            f"measured torque from {Path(self.source).name} ({self.time.size} samples, {self.time[0]:g} to "
            f"{self.time[-1]:g} s, peak {self.amplitude:g} N·m), linearly interpolated between samples, zero "
            "before the first and after the last"
        )


def read_trace(path: str | Path) -> MeasuredTrace:
    """Read a CSV with a header ``time [unit], torque [unit]`` (e.g. ``time [ms], torque [kN*m]``).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    MeasuredTrace

    Raises
    ------
    InputError
        For a missing or unreadable file, a header without units or with wrong dimensions, fewer than two
        rows, non-numeric or non-finite values, or times that do not increase strictly.
    """
    require(path, str | Path, "input_csv", "the path of a CSV file")
    path = Path(path)
    field = "input_csv"
    time, torque = read_table(path, ("s", "N*m"), field, "time [unit], torque [unit]").T
    if np.any(np.diff(time) <= 0.0):
        bad = int(np.flatnonzero(np.diff(time) <= 0.0)[0]) + 3
        raise InputError(field, f"{path.name}: time must increase strictly (line {bad})")
    return MeasuredTrace(str(path), time, torque)
