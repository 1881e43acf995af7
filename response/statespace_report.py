"""Summaries of state-space models and frequency responses (``lvtorsion statespace``, ``bode``)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from modal_model import Case
from modal_model.statespace import TorsionStateSpace

from .frequency import FrequencyResponse


def poles(model: TorsionStateSpace) -> list[dict]:
    """Poles as (natural frequency, damping ratio) pairs, one entry per conjugate pair, ascending."""
    eig = np.linalg.eigvals(np.asarray(model.ss.A))
    upper = eig[eig.imag >= 0.0]
    zero = np.abs(eig) <= 1e-9 * max(np.abs(eig).max(), 1.0)
    rows = []
    if zero.any():  # the rigid roll, unless the model excludes it
        rows.append(
            {
                "omega_n_rad_s": 0.0,
                "frequency_hz": 0.0,
                "damping_ratio": None,
                "note": "rigid roll (double integrator)",
            }
        )
    for lam in sorted(upper[~zero[eig.imag >= 0.0]], key=abs):
        wn = float(abs(lam))
        rows.append(
            {"omega_n_rad_s": wn, "frequency_hz": wn / (2 * np.pi), "damping_ratio": float(-lam.real / wn)}
        )
    return rows


def summary(case: Case, model: TorsionStateSpace) -> dict:
    """Sizes, signals with units, damping, settings and poles."""
    return {
        "case": case.name,
        "assumption": model.assumption,
        "states": int(model.ss.nstates),
        "inputs": model.input_units,
        "outputs": model.output_units,
        "damping": model.damping.describe(),
        "settings": model.settings,
        "poles": poles(model),
    }


def to_json(data: dict) -> str:
    return json.dumps(data, indent=2)


def to_text(data: dict, count: int = 12) -> str:
    lines = [
        f"State-space model: {data['case']}, {data['assumption']} propellant, {data['states']} states",
        "inputs:  " + ", ".join(f"{k} [{v}]" for k, v in data["inputs"].items()),
        "outputs: " + ", ".join(f"{k} [{v}]" for k, v in data["outputs"].items()),
        "damping: " + ", ".join(f"{k} {v}" for k, v in data["damping"].items()),
        *(
            ["(prony: damped by the material's own loss; the propellant damping settings are not used)"]
            if data["assumption"] == "prony"
            else []
        ),
        "",
        f"{'pole':>5} {'omega_n [rad/s]':>16} {'f [Hz]':>10} {'zeta':>8}",
    ]
    for k, p in enumerate(data["poles"][:count]):
        zeta = "-" if p["damping_ratio"] is None else f"{p['damping_ratio']:.4f}"
        real = p["damping_ratio"] is not None and p["damping_ratio"] >= 1.0 - 1e-9
        note = "  real (relaxation)" if real else ""
        lines.append(f"{k:>5} {p['omega_n_rad_s']:>16.4f} {p['frequency_hz']:>10.4f} {zeta:>8}{note}")
    if len(data["poles"]) > count:
        lines.append(f"... {len(data['poles']) - count} more pole pairs (--json lists all)")
    return "\n".join(lines)


def write_response_csv(fr: FrequencyResponse, path: str | Path) -> None:
    """Columns: frequency_hz, then |H| [unit] and phase [deg] per assumption."""
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        header = ["frequency_hz"]
        for name in fr.response:
            header += [f"{name}_magnitude_{fr.unit}", f"{name}_phase_deg"]
        writer.writerow(header)
        for i, f in enumerate(fr.frequency_hz):
            row = [f"{f:.9g}"]
            for h in fr.response.values():
                row += [f"{abs(h[i]):.9g}", f"{np.degrees(np.angle(h[i])):.6f}"]
            writer.writerow(row)


def response_peaks(fr: FrequencyResponse) -> str:
    """A short text: the largest |H| of each assumption and where it occurs."""
    lines = [f"{fr.output} per unit {fr.input} [{fr.unit}]:"]
    for name, h in fr.response.items():
        k = int(np.argmax(np.abs(h)))
        lines.append(f"  {name:12s} peak {abs(h[k]):.4g} at {fr.frequency_hz[k]:.3f} Hz")
    return "\n".join(lines)
