"""Summaries of state-space models and frequency responses (``lvtorsion statespace``, ``bode``)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from modal_model import Case
from modal_model.coupled.poles import poles
from modal_model.statespace.model import TorsionStateSpace

from ..frequency import FrequencyResponse


def pole_records(model: TorsionStateSpace) -> list[dict]:
    """Poles as (natural frequency, damping ratio) pairs, one entry per conjugate pair, ascending."""
    return [
        {
            "omega_n_rad_s": p.omega_n,
            "frequency_hz": p.frequency_hz,
            "damping_ratio": p.damping_ratio,
            **({"note": "rigid roll (double integrator)"} if p.kind == "rigid roll" else {}),
            **({"note": "real (relaxation)"} if p.kind == "relaxation" else {}),
        }
        for p in poles(model)
    ]


def summary(case: Case, model: TorsionStateSpace) -> dict:
    """Sizes, signals with units, what produced the model (damping applied, settings, reduction), poles."""
    return {
        "case": case.name,
        "assumption": model.assumption,
        "states": model.nstates,
        "inputs": model.input_units,
        "outputs": model.output_units,
        "model": model.record(),
        "damping_text": model.damping.text(model.law),
        "law_text": model.law.text(),
        "poles": pole_records(model),
    }


def to_json(data: dict) -> str:
    return json.dumps(data, indent=2, default=str)


def to_text(data: dict, count: int = 12) -> str:
    record = data["model"]
    reduction = record.get("reduction", {})
    if reduction.get("method", "none") == "none":
        reduced = "full model (no reduction" + (f": {reduction['why']}" if "why" in reduction else "") + ")"
    elif reduction["full_states"] == data["states"]:
        reduced = (
            f"all {data['states']} states kept: no balanced state could go within the tolerance "
            f"({reduction['method']}; measured error {reduction['max_measured_error_relative']:.2g})"
        )
    else:
        reduced = (
            f"reduced from {reduction['full_states']} states: {reduction['method']}, a-priori bound "
            f"{reduction['bound_relative']:.2g}, measured error "
            f"{reduction['max_measured_error_relative']:.2g} "
            "(relative to each output's peak gain, worst output)"
        )
    lines = [
        f"State-space model: {data['case']}, {data['assumption']} propellant, {data['states']} states",
        reduced,
        "inputs:  " + ", ".join(f"{k} [{v}]" for k, v in data["inputs"].items()),
        "outputs: " + ", ".join(f"{k} [{v}]" for k, v in data["outputs"].items()),
        "damping applied: " + data["damping_text"],
        "law: " + data["law_text"],
        "",
        f"{'pole':>5} {'omega_n [rad/s]':>16} {'f [Hz]':>10} {'zeta':>8}",
    ]
    for k, p in enumerate(data["poles"][:count]):
        zeta = "-" if p["damping_ratio"] is None else f"{p['damping_ratio']:.4f}"
        note = f"  {p['note']}" if "note" in p else ""
        lines.append(f"{k:>5} {p['omega_n_rad_s']:>16.4f} {p['frequency_hz']:>10.4f} {zeta:>8}{note}")
    if len(data["poles"]) > count:
        lines.append(f"... {len(data['poles']) - count} more pole pairs (--json lists all)")
    return "\n".join(lines)


def write_response_csv(fr: FrequencyResponse, path: str | Path, provenance: list[str] = ()) -> None:
    """Comment lines (what produced it), then ``frequency [Hz]`` and per law ``<law>.magnitude [unit]``,
    ``<law>.phase [deg]``: the header style of every CSV."""
    with open(path, "w", newline="", encoding="utf-8") as handle:
        for line in provenance:
            handle.write(f"# {line}\n")
        writer = csv.writer(handle)
        header = ["frequency [Hz]"]
        for name in fr.response:
            header += [f"{name}.magnitude [{fr.unit}]", f"{name}.phase [deg]"]
        writer.writerow(header)
        for i, f in enumerate(fr.frequency_hz):
            row = [f"{f:.9g}"]
            for h in fr.response.values():
                row += [f"{abs(h[i]):.9g}", f"{np.degrees(np.angle(h[i])):.6f}"]
            writer.writerow(row)


def response_peaks(fr: FrequencyResponse) -> str:
    """A short text: the largest |H| of each law and where it occurs."""
    lines = [f"{fr.output} per unit {fr.input} [{fr.unit}]:"]
    for name, h in fr.response.items():
        k = int(np.argmax(np.abs(h)))
        lines.append(f"  {name:12s} peak {abs(h[k]):.4g} at {fr.frequency_hz[k]:.3f} Hz")
    return "\n".join(lines)
