"""Test against model: the measured modes (:mod:`response.identification`) paired with the model's by MAC
over the measured channels, with their frequency and damping errors (the compute side of ``lvtorsion
correlate``; its command is still to come).

The model's modes at the channels are its full modal model's poles in the band with their residues in
receptance (an angle port at each measured station: the residue of its angle per torque at the input
station), so that both sides compare the same quantity: the mode shape at the channel times its
participation at the input.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from modal_model import Case, InputError
from modal_model.errors import require
from modal_model.models import full_torsion_model, torsion_model

from .frequency import read_band
from .identification import IdentifiedModes, identify_modes, mac
from .measured import MeasuredFRF

#: The model's poles a correlation counts: oscillatory, damping ratio below this.
OSCILLATORY = 0.3


@dataclass(frozen=True, eq=False)
class Correlation:
    """Measured modes against the model's (result object).

    Attributes
    ----------
    assumption : str
        The model's law.
    identified : IdentifiedModes
        From the data, the band's modes plus one above it (which stands for the modes there).
    model_frequency_hz, model_damping_ratio : numpy.ndarray
        The model's modes in the band.
    mac : numpy.ndarray
        Measured (rows, in-band ones) × model modes.
    pairs : tuple of tuple
        (measured index, model index, MAC, frequency error (measured/model − 1), damping error (measured −
        model)), each mode at most once, by decreasing MAC.
    model : dict
        What produced the model's modes (its record: law and temperature, damping applied, basis, modes).
    """

    assumption: str
    identified: IdentifiedModes
    model_frequency_hz: np.ndarray
    model_damping_ratio: np.ndarray
    mac: np.ndarray = field(repr=False)
    pairs: tuple[tuple[int, int, float, float, float], ...]
    model: dict = field(default_factory=dict)


def model_frf(case: Case, assumption: str, measured: MeasuredFRF) -> np.ndarray:
    """The model's FRFs at the measured channels (their quantity and station), channels × frequencies, per
    N·m at the input station: the case's reduced model with a port per channel (its error 1e-6 of peak)."""
    ports = [f"correlate_{k}={c.quantity}:{c.station}" for k, c in enumerate(measured.channels)]
    model = torsion_model(case.with_ports((), ports), assumption)
    a, b, c, d = (np.asarray(x) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
    names = list(model.output_units)
    rows = [names.index(p.split("=")[0]) for p in ports]
    eye = np.eye(a.shape[0])
    states = np.stack([np.linalg.solve(2j * np.pi * f * eye - a, b[:, 0]) for f in measured.frequency_hz])
    return (states @ c[rows].T + d[rows, 0]).T


def model_modes(case: Case, assumption: str, measured: MeasuredFRF, band_hz: tuple[float, float]):
    """(frequency [Hz], damping ratio, residues channels × modes in receptance, the model's record) of the
    model's oscillatory poles in `band_hz`, at the measured channels' stations."""
    stations = [c.station for c in measured.channels]
    ports = [f"correlate_{k}=angle:{station}" for k, station in enumerate(stations)]
    model = full_torsion_model(case.with_ports((), ports), assumption)
    a, b, c = (np.asarray(x) for x in (model.ss.A, model.ss.B, model.ss.C))
    names = list(model.output_units)
    rows = c[[names.index(p.split("=")[0]) for p in ports]]
    lam, vectors = np.linalg.eig(a)
    keep = (
        (lam.imag > 2 * np.pi * band_hz[0])
        & (lam.imag < 2 * np.pi * band_hz[1])
        & (-lam.real < OSCILLATORY * np.abs(lam))
    )
    order = np.flatnonzero(keep)[np.argsort(np.abs(lam[keep]))]
    left = np.linalg.solve(vectors, b[:, :1])[order, 0]  # participation of the input in each mode
    residues = (rows @ vectors[:, order]) * left[None]
    record = {k: v for k, v in model.record().items() if k != "ports"}
    return np.abs(lam[order]) / (2 * np.pi), -lam[order].real / np.abs(lam[order]), residues, record


def correlate(
    case: Case, assumption: str, measured: MeasuredFRF, band_hz: tuple | None = None
) -> Correlation:
    """Identify the measured modes in `band_hz` (the data's band by default) and pair them with the model's
    by MAC (module docstring).

    Parameters
    ----------
    case : Case
    assumption : str
        The propellant law of the model.
    measured : MeasuredFRF
        :func:`~response.measured.read_measured` of a UFF or CSV file.
    band_hz : tuple, optional
        (low, high) [Hz] or with units (``("5 Hz", "60 Hz")``).

    Returns
    -------
    Correlation

    Raises
    ------
    InputError
        For a channel at a station the case does not have, or a band with no model mode in it.
    """
    require(case, Case, "case", "a Case (load_case)")
    require(measured, MeasuredFRF, "measured", "read_measured's result")
    measured.check_stations([s.name for s in case.vehicle.stations])
    f = measured.frequency_hz
    band = (float(f[0]), float(f[-1])) if band_hz is None else read_band(band_hz, "band")
    frequency, damping, shapes, record = model_modes(case, assumption, measured, band)
    if frequency.size == 0:
        raise InputError("band", f"the model has no mode in {band[0]:g}-{band[1]:g} Hz")
    identified = identify_modes(measured, frequency.size + 1, band)
    inside = np.flatnonzero(identified.frequency_hz <= band[1])
    matrix = mac(identified.residues[:, inside], shapes)
    pairs, used_test, used_model = [], set(), set()
    for flat in np.argsort(matrix, axis=None)[::-1]:
        i, j = np.unravel_index(flat, matrix.shape)
        if i in used_test or j in used_model:
            continue
        used_test.add(i)
        used_model.add(j)
        test = inside[i]
        pairs.append(
            (
                int(test),
                int(j),
                float(matrix[i, j]),
                float(identified.frequency_hz[test] / frequency[j] - 1),
                float(identified.damping_ratio[test] - damping[j]),
            )
        )
    pairs.sort(key=lambda p: p[1])
    return Correlation(assumption, identified, frequency, damping, matrix, tuple(pairs), record)
