"""A synthetic modal survey: the FRFs a shaker test of a case would measure, from the exact frequency-domain
reference (each slice by its closed-form Bessel dynamic stiffness with the law's own G*(ω), nothing
truncated: :func:`modal_model.statespace.dynamic_stiffness.exact_response`), not from the model's matrices,
with measurement noise of a stated level; and FRFs written as the CSV :mod:`response.measured` reads.

What a correlation or an update is checked against: data whose generating parameters are known.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from modal_model import Case, InputError
from modal_model.statespace.dynamic_stiffness import exact_response

from .measured import QUANTITIES, MeasuredChannel, MeasuredFRF


def synthetic_survey(
    case: Case,
    assumption: str,
    channels: Sequence[str],
    *,
    band_hz: tuple[float, float] = (2.0, 300.0),
    points: int = 500,
    noise: float = 0.0,
    seed: int = 0,
) -> MeasuredFRF:
    """FRFs per unit torque at the case's input station, at `channels` (``quantity:station``), on `points`
    frequencies even over `band_hz`, with complex Gaussian noise of standard deviation `noise` times each
    channel's largest magnitude (the real and imaginary parts each `noise`/√2 of it).

    Raises
    ------
    InputError
        For a law without a material modulus G*(ω) (the quasi-elastic law's is per mode) or with a
        propellant damping per mode (the exact reference has only the material's loss), a coupling model
        other than slices, a channel that is not ``angle|rate|accel:station`` or names no station.
    """
    law = case.laws().get(assumption)
    if law is None:
        raise InputError("--assumption", f"the case has no {assumption} law")
    g0 = case.propellant.shear_modulus
    modulus = None
    if law.deformable:
        if law.complex_modulus(np.ones(1), g0) is None:
            raise InputError(
                "--assumption", f"the {assumption} law has no material G*(ω): no exact reference"
            )

        def modulus(w):
            return law.complex_modulus(w, g0)

        damping = case.damping.for_law(law)
        if damping.kind != "none" and getattr(damping, "ratio", None) != 0.0:
            raise InputError(
                "damping.propellant",
                f"the {assumption} law's propellant damping ({damping.text()}) acts per model mode, not "
                "through the material: the exact reference has no equivalent; use a law with its own loss "
                "(prony) or no propellant damping",
            )

    if not (0 < band_hz[0] < band_hz[1]) or points < 2:
        raise InputError("band", f"0 < low < high and at least 2 points; got {band_hz}, {points}")
    if not 0 <= noise < 1:
        raise InputError("noise", f"a fraction of each channel's peak in [0, 1); got {noise!r}")
    ports = []
    for name in channels:
        quantity, _, station = name.partition(":")
        if quantity not in QUANTITIES or not station:
            raise InputError("channel", f"{name!r}: expected <{'|'.join(QUANTITIES)}>:<station>")
        ports.append(f"survey_{quantity}_{station}={quantity}:{station}")
    surveyed = case.with_ports((), ports)
    frequency = np.linspace(*band_hz, points)
    exact = exact_response(surveyed.require_system(), surveyed.signals, frequency, modulus, case.damping)
    rng = np.random.default_rng(seed)
    measured = []
    for name, port in zip(channels, ports, strict=True):
        values = exact[port.split("=")[0]]
        scale = noise * np.abs(values).max() / np.sqrt(2.0)
        values = values + scale * (rng.standard_normal(points) + 1j * rng.standard_normal(points))
        quantity, _, station = name.partition(":")
        measured.append(MeasuredChannel(station, quantity, values))
    source = (
        f"synthetic survey of {case.name} ({assumption}), exact bonded-annulus reference, noise {noise:g} of "
        f"each channel's peak, seed {seed}"
    )
    return MeasuredFRF(frequency, tuple(measured), source, case.signals.input_station)


def write_csv(measured: MeasuredFRF, path: str | Path, comments: Sequence[str] = ()) -> Path:
    """`measured` as the CSV :func:`response.measured.read_measured` reads: `comments` (and the data's
    source) as ``#`` lines, frequency [Hz], then re and im of each channel in SI, every value as Python's
    shortest exact repr."""
    path = Path(path)
    header = ["frequency [Hz]"]
    for c in measured.channels:
        unit = QUANTITIES[c.quantity]
        header += [f"{c.name} re [{unit}]", f"{c.name} im [{unit}]"]
    with path.open("w", newline="", encoding="utf-8") as handle:
        for line in (*measured.comments, *comments, *([measured.source] if measured.source else [])):
            handle.write(f"# {line}\n")
        writer = csv.writer(handle)
        writer.writerow(header)
        for k, f in enumerate(measured.frequency_hz):
            row = [repr(float(f))]
            for c in measured.channels:
                row += [repr(float(c.values[k].real)), repr(float(c.values[k].imag))]
            writer.writerow(row)
    return path
