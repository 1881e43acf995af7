"""Measured frequency response functions: read from CSV or Universal File Format 58 (pyuff), or estimated
from time histories of the input torque and the responses (H1, with coherence).

Every FRF is per unit roll torque at the case's input station, in SI: an angle in rad/(N·m), a rate in
rad/s/(N·m), an acceleration in rad/s²/(N·m), at a named station, over increasing frequencies [Hz].

CSV (one row per frequency)::

    frequency [Hz],accel:29 re [rad/s**2/(N*m)],accel:29 im [rad/s**2/(N*m)],
    angle:19 mag [mrad/(kN*m)],angle:19 phase [deg]        (one header line)

A column is ``<quantity>:<station> re|im|mag|phase [unit]``, quantity one of ``angle``, ``rate``,
``accel``; any unit of the right dimension (pint; the radian is dimensionless in it, so a rate may be given
in deg/s/(N*m), never in the wrong power of time); a channel is re and im, or mag and phase (phase in deg
or rad). The frequency in any cyclic or angular unit (Hz, rad/s: read by kind, never confused).

UFF 58 (function type 4, a frequency response function): response node = station, a rotational response
direction (4, 5 or 6; negative flips the sign), the ordinate's specific data type the quantity (8
displacement: angle, 11 velocity: rate, 12 acceleration), the reference a rotational excitation at one
node; units from the ordinate and denominator unit labels (SI when both are empty, which the record
says).
"""

from __future__ import annotations

import csv
import dataclasses
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from modal_model import InputError
from modal_model.errors import require
from modal_model.units import hz_per, registry

#: Quantity -> its SI unit per N·m of input torque.
QUANTITIES = {"angle": "rad/(N*m)", "rate": "rad/s/(N*m)", "accel": "rad/s**2/(N*m)"}
#: UFF 58's ordinate specific data types of the quantities.
UFF_TYPES = {8: "angle", 11: "rate", 12: "accel"}
UFF_FRF = 4  # function type: frequency response function
UFF_ROTATIONS = (4, 5, 6)
_COLUMN = re.compile(r"^\s*(\w+)\s*:\s*(\S+)\s+(re|im|mag|phase)\s*\[(.+)\]\s*$")
_FREQUENCY = re.compile(r"^\s*frequency\s*\[(.+)\]\s*$")


@dataclass(frozen=True, eq=False)
class MeasuredChannel:
    """One measured FRF (result object).

    Attributes
    ----------
    station : str
    quantity : {"angle", "rate", "accel"}
    values : numpy.ndarray
        Complex, per N·m at the input station, SI (:data:`QUANTITIES`), one per frequency.
    coherence : numpy.ndarray or None
        The ordinary coherence of an estimate from time histories (:func:`h1_estimate`).
    """

    station: str
    quantity: str
    values: np.ndarray = field(repr=False)
    coherence: np.ndarray | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return f"{self.quantity}:{self.station}"


@dataclass(frozen=True, eq=False)
class MeasuredFRF:
    """Measured FRFs on one frequency grid (result object).

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Increasing, > 0 [Hz].
    channels : tuple of MeasuredChannel
    source : str
        Where they came from (a file, or the estimate's settings).
    input_station : str or None
        The station of the input torque when the data says it (UFF's reference node).
    notes : tuple of str
        What a reader assumed (e.g. SI units where a file gave none).
    comments : tuple of str
        The file's own description (a CSV's ``#`` lines).
    """

    frequency_hz: np.ndarray = field(repr=False)
    channels: tuple[MeasuredChannel, ...]
    source: str = ""
    input_station: str | None = None
    notes: tuple[str, ...] = ()
    comments: tuple[str, ...] = ()

    def record(self) -> dict:
        f = self.frequency_hz
        return {
            "source": self.source,
            "frequencies": int(f.size),
            "band_hz": [float(f[0]), float(f[-1])],
            "channels": [c.name for c in self.channels],
            "input_station": self.input_station,
            "notes": list(self.notes),
            "comments": list(self.comments),
        }

    def within(self, band_hz: tuple[float, float], where: str = "band") -> MeasuredFRF:
        """The data at the frequencies in `band_hz` [Hz] (ends included), or InputError if fewer than 2."""
        f = self.frequency_hz
        keep = (f >= band_hz[0]) & (f <= band_hz[1])
        if keep.sum() < 2:
            raise InputError(
                where,
                f"{band_hz[0]:g}-{band_hz[1]:g} Hz holds {int(keep.sum())} of the data's frequencies "
                f"({f[0]:g}-{f[-1]:g} Hz); at least 2 are needed",
            )
        channels = tuple(
            MeasuredChannel(c.station, c.quantity, c.values[keep], None if c.coherence is None else
                            c.coherence[keep])
            for c in self.channels
        )  # fmt: skip
        return dataclasses.replace(self, frequency_hz=f[keep], channels=channels)

    def check_stations(self, stations: Iterable[str], where: str = "--measured") -> None:
        """Refuse a channel at a station the case does not have (naming it and the ones it has)."""
        known = [str(s) for s in stations]
        for c in self.channels:
            if c.station not in known:
                raise InputError(
                    where,
                    f"channel {c.name}: no station {c.station!r} in the case; it has {', '.join(known)}",
                )


def read_measured(path: str | Path) -> MeasuredFRF:
    """The FRFs of a ``.csv`` or ``.uff``/``.unv`` file (module docstring), or InputError naming the column,
    the data set or the row that is wrong.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    MeasuredFRF
    """
    require(path, str | Path, "measured", "the path of a .csv or .uff file")
    path = Path(path)
    if not path.is_file():
        raise InputError("--measured", f"no such file {str(path)!r}")
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _read_csv(path)
    if suffix in (".uff", ".unv"):
        return _read_uff(path)
    raise InputError(
        "--measured", f"{path.name}: a .csv or .uff/.unv file is read; got {suffix or 'no suffix'!r}"
    )


def _scale(unit: str, quantity: str, where: str) -> float:
    """How many SI units (:data:`QUANTITIES`) one `unit` is, or InputError for one of another dimension."""
    ureg = registry()
    try:
        given = ureg.Quantity(1.0, unit)
    except Exception as exc:  # pint raises several kinds for a string it cannot read
        raise InputError(where, f"cannot read the unit {unit!r} ({exc})") from None
    target = ureg.Unit(QUANTITIES[quantity])
    if "hertz" in str(given.units):  # pint's Hz is 1/s: a rate in Hz would be taken 2π too small
        raise InputError(where, f"{unit!r}: Hz is cycles, not radians; give the rate in rad/s, deg/s or rpm")
    if given.dimensionality != (1.0 * target).dimensionality:
        raise InputError(
            where, f"{unit!r} is not a {quantity} per torque; give e.g. [{QUANTITIES[quantity]}]"
        )
    return float(given.to(target).magnitude)


def _frequencies(values: np.ndarray, unit: str, where: str) -> np.ndarray:
    scale, problem = hz_per(unit)
    if problem:
        raise InputError(where, problem)
    f = values * scale
    if not np.all(np.isfinite(f)):
        row = int(np.flatnonzero(~np.isfinite(f))[0]) + 2
        raise InputError(where, f"row {row}: the frequency is not a number")
    if f.size < 2 or np.any(np.diff(f) <= 0) or f[0] <= 0:
        bad = int(np.flatnonzero(np.diff(f) <= 0)[0]) + 3 if f.size > 1 and np.any(np.diff(f) <= 0) else 2
        raise InputError(where, f"the frequencies must be > 0 and increasing, at least two; row {bad} is not")
    return f


def _read_csv(path: Path) -> MeasuredFRF:
    where = f"--measured {path.name}"
    with path.open(newline="", encoding="utf-8") as handle:
        lines = handle.read().splitlines()
    comments = tuple(line.lstrip("#").strip() for line in lines if line.lstrip().startswith("#"))
    rows = [
        row
        for row in csv.reader(line for line in lines if not line.lstrip().startswith("#"))
        if row and any(cell.strip() for cell in row)
    ]
    if len(rows) < 3:
        raise InputError(where, "a header row and at least two rows of data are needed")
    header, body = rows[0], rows[1:]
    match = _FREQUENCY.match(header[0])
    if not match:
        raise InputError(where, f"the first column must be 'frequency [unit]'; got {header[0]!r}")
    for k, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise InputError(where, f"row {k} has {len(row)} values; the header has {len(header)} columns")
    try:
        table = np.array([[float(x) for x in row] for row in body])
    except ValueError as exc:
        raise InputError(where, f"not a number: {exc}") from None
    frequency = _frequencies(table[:, 0], match.group(1), f"{where} column 1")
    parts: dict[tuple[str, str], dict[str, tuple[np.ndarray, str]]] = {}
    for k, name in enumerate(header[1:], start=1):
        column = _COLUMN.match(name)
        if not column:
            raise InputError(
                where,
                f"column {k + 1} {name!r}: expected '<angle|rate|accel>:<station> re|im|mag|phase [unit]'",
            )
        quantity, station, part, unit = column.groups()
        if quantity not in QUANTITIES:
            raise InputError(where, f"column {k + 1} {name!r}: quantity one of {', '.join(QUANTITIES)}")
        values = table[:, k]
        if not np.all(np.isfinite(values)):
            row = int(np.flatnonzero(~np.isfinite(values))[0]) + 2
            raise InputError(where, f"column {k + 1} {name!r}, row {row}: not a finite number")
        parts.setdefault((quantity, station), {})[part] = (values, unit)
    channels = []
    for (quantity, station), given in parts.items():
        name = f"{quantity}:{station}"
        if set(given) == {"re", "im"}:
            (re_, re_unit), (im_, im_unit) = given["re"], given["im"]
            values = re_ * _scale(re_unit, quantity, f"{where} {name} re") + 1j * im_ * _scale(
                im_unit, quantity, f"{where} {name} im"
            )
        elif set(given) == {"mag", "phase"}:
            (mag, mag_unit), (phase, phase_unit) = given["mag"], given["phase"]
            radians = _angle(phase, phase_unit, f"{where} {name} phase")
            values = mag * _scale(mag_unit, quantity, f"{where} {name} mag") * np.exp(1j * radians)
        else:
            raise InputError(
                where, f"channel {name}: give re and im, or mag and phase; got {', '.join(given)}"
            )
        channels.append(MeasuredChannel(station, quantity, values))
    if not channels:
        raise InputError(where, "no channel after the frequency column")
    return MeasuredFRF(frequency, tuple(channels), str(path), comments=comments)


def _angle(values: np.ndarray, unit: str, where: str) -> np.ndarray:
    ureg = registry()
    try:
        return np.asarray(ureg.Quantity(values, unit).to("rad").magnitude, dtype=float)
    except Exception:  # not an angle unit
        raise InputError(where, f"a phase in deg or rad; got [{unit}]") from None


def _read_uff(path: Path) -> MeasuredFRF:
    import pyuff

    where = f"--measured {path.name}"
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # pyuff raises whatever its parsing meets
        raise InputError(where, f"not a readable UFF file ({exc})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    frfs = [(k, s) for k, s in enumerate(sets) if s.get("type") == 58 and s.get("func_type") == UFF_FRF]
    if not frfs:
        raise InputError(where, "no data set 58 with a frequency response function (function type 4)")
    skipped = [
        f"{k + 1} (type {s.get('type')}"
        + (f", function type {s.get('func_type')})" if s.get("type") == 58 else ")")
        for k, s in enumerate(sets)
        if not (s.get("type") == 58 and s.get("func_type") == UFF_FRF)
    ]
    notes = [f"not FRFs, not read: data sets {', '.join(skipped)}"] if skipped else []
    frequency, channels, references = None, [], set()
    for k, s in frfs:
        here = f"{where} data set {k + 1}"
        quantity = UFF_TYPES.get(int(s.get("ordinate_spec_data_type", 0)))
        if quantity is None:
            raise InputError(
                here, "ordinate specific data type 8, 11 or 12 (displacement, velocity, acceleration)"
            )
        direction = int(s.get("rsp_dir", 0))
        if abs(direction) not in UFF_ROTATIONS or abs(int(s.get("ref_dir", 0))) not in UFF_ROTATIONS:
            raise InputError(here, "response and reference directions must be rotations (4, 5 or 6)")
        f = _frequencies(np.asarray(s["x"], dtype=float), "Hz", here)
        if frequency is None:
            frequency = f
        elif f.size != frequency.size or np.any(np.abs(f - frequency) > 1e-9 * frequency[-1]):
            raise InputError(here, "every data set must have the same frequencies")
        values = np.asarray(s["data"], dtype=complex)
        if not np.all(np.isfinite(values)):
            raise InputError(here, "a value is not finite")
        numerator, denominator = (
            str(s.get(key, "")).strip() for key in ("ordinate_axis_units_lab", "orddenom_axis_units_lab")
        )
        if numerator.upper() not in ("", "NONE") and denominator.upper() not in ("", "NONE"):
            scale = _scale(f"({numerator})/({denominator})", quantity, here)
        else:
            scale = 1.0
            notes.append(f"data set {k + 1}: no unit labels, read as SI ({QUANTITIES[quantity]})")
        station = str(int(s["rsp_node"]))
        channels.append(MeasuredChannel(station, quantity, np.sign(direction) * scale * values))
        references.add(str(int(s["ref_node"])))
    if len(references) != 1:
        raise InputError(where, f"one reference (the input station) for every FRF; got {sorted(references)}")
    return MeasuredFRF(frequency, tuple(channels), str(path), references.pop(), tuple(notes))


def write_uff(measured: MeasuredFRF, path: str | Path, input_station: str) -> Path:
    """`measured` as UFF 58 data sets (ASCII, SI unit labels, rotations about x), one per channel, with
    pyuff: what a test lab's software reads, and what :func:`read_measured` reads back. Station names
    must be integers (UFF node numbers)."""
    import pyuff

    path = Path(path)
    types = {q: t for t, q in UFF_TYPES.items()}
    for name in (input_station, *(c.station for c in measured.channels)):
        if not str(name).isdigit():
            raise InputError("station", f"UFF nodes are numbers; station {name!r} is not")
    if path.exists():
        path.unlink()  # pyuff appends
    uff = pyuff.UFF(str(path))
    for c in measured.channels:
        numerator = QUANTITIES[c.quantity].split("/(")[0]
        uff.write_sets(
            pyuff.prepare_58(
                binary=0,
                id1=f"{c.name} per torque at {input_station}",
                func_type=UFF_FRF,
                rsp_node=int(c.station),
                rsp_dir=4,
                ref_node=int(input_station),
                ref_dir=4,
                abscissa_spec_data_type=18,
                abscissa_axis_units_lab="Hz",
                ordinate_spec_data_type=types[c.quantity],
                ordinate_axis_units_lab=numerator,
                orddenom_spec_data_type=13,
                orddenom_axis_units_lab="N*m",
                data=np.asarray(c.values, dtype=complex),
                x=np.asarray(measured.frequency_hz, dtype=float),
            ),
            mode="add",
        )
    return path


def h1_estimate(
    time: np.ndarray,
    torque: np.ndarray,
    responses: Mapping[tuple[str, str], np.ndarray],
    *,
    segment: float,
    band_hz: tuple[float, float] | None = None,
    source: str = "time histories",
) -> MeasuredFRF:
    """FRFs by the H1 estimator from time histories: H1 = S_uy / S_uu and the coherence
    |S_uy|² / (S_uu S_yy), Welch averages of Hann-windowed segments of `segment` [s] with half overlap
    (scipy.signal.csd), which suppresses noise on the responses (not on the input).

    Parameters
    ----------
    time : numpy.ndarray
        Uniform times [s].
    torque : numpy.ndarray
        The input torque [N·m] at the case's input station.
    responses : mapping
        (quantity, station) -> the response history in SI (rad, rad/s, rad/s²).
    segment : float
        Welch segment length [s]: the frequency resolution is 1/segment.
    band_hz : tuple of float, optional
        Keep only these frequencies (the excited band).
    """
    from scipy import signal

    time, torque = np.asarray(time, dtype=float), np.asarray(torque, dtype=float)
    step = np.diff(time)
    if time.size < 8 or np.any(step <= 0) or np.ptp(step) > 1e-6 * step.mean():
        raise InputError("time", "uniform, increasing times are needed (at least 8)")
    rate = 1.0 / step.mean()
    length = round(segment * rate)
    if not 8 <= length <= time.size:
        raise InputError(
            "segment", f"{segment:g} s gives {length} samples; between 8 and the record's {time.size}"
        )
    kw = dict(fs=rate, window="hann", nperseg=length, noverlap=length // 2)
    f, s_uu = signal.welch(torque, **kw)
    keep = f > 0 if band_hz is None else (f >= band_hz[0]) & (f <= band_hz[1]) & (f > 0)
    channels = []
    for (quantity, station), y in responses.items():
        if quantity not in QUANTITIES:
            raise InputError("responses", f"quantity one of {', '.join(QUANTITIES)}; got {quantity!r}")
        y = np.asarray(y, dtype=float)
        if y.shape != torque.shape or not np.all(np.isfinite(y)):
            raise InputError("responses", f"{quantity}:{station}: finite values, one per time")
        _, s_uy = signal.csd(torque, y, **kw)
        _, s_yy = signal.welch(y, **kw)
        h1 = s_uy / s_uu
        coherence = np.abs(s_uy) ** 2 / (s_uu * s_yy)
        channels.append(MeasuredChannel(str(station), quantity, h1[keep], coherence[keep]))
    settings = f"{source}: H1, Welch, Hann, {segment:g} s segments, half overlap"
    return MeasuredFRF(f[keep], tuple(channels), settings)
