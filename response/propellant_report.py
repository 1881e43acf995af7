"""Text and JSON renderings of propellant shear modes (``lvtorsion propellant``)."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from modal_model import Case, ShearModes


@dataclass(frozen=True, eq=False)
class PropellantModes:
    """Shear modes of a case's propellant for one model (result object).

    Attributes
    ----------
    case : Case
    model : {"elastic", "viscoelastic"}
    modes : ShearModes
        Elastic modes (shapes are shared by both models, eq 2-36).
    omega : numpy.ndarray
        Frequencies of the requested model [rad/s]: ω_e, or ω_v from eq 2-39.
    """

    case: Case
    model: str
    modes: ShearModes
    omega: np.ndarray


def records(result: PropellantModes) -> list[dict]:
    """One dict per mode with the names of the JSON contract."""
    m = result.modes
    return [
        {
            "index": i,
            "lambda_per_m": float(m.eigenvalues[i]),
            "omega_rad_s": float(result.omega[i]),
            "omega_elastic_rad_s": float(m.omega[i]),
            "frequency_hz": float(result.omega[i] / (2.0 * np.pi)),
            "generalized_inertia_kg_m2": float(m.generalized_inertia[i]),
        }
        for i in range(m.n_modes)
    ]


def to_json(result: PropellantModes) -> str:
    """The ``--json`` object: case, boundary, model, method and the modes."""
    return json.dumps(
        {
            "case": result.case.name,
            "boundary": result.modes.boundary,
            "model": result.model,
            "method": result.modes.method,
            "modes": records(result),
        },
        indent=2,
    )


def to_table(result: PropellantModes) -> str:
    """A readable table with units in the header."""
    c = result.case.propellant
    m = result.modes
    lines = [
        f"Propellant shear modes: {result.case.name} ({result.case.title})",
        f"boundary {m.boundary} (inner-outer), model {result.model}, method {m.method}",
        f"R0 = {c.outer_radius:.5g} m, Ri = {c.inner_radius:.5g} m, l = {c.length:.5g} m, "
        f"density = {c.density:.5g} kg/m^3, G0 = {c.shear_modulus:.5g} Pa",
        "",
    ]
    visco = result.model == "viscoelastic"
    header = f"{'index':>5} {'lambda [1/m]':>14} {'omega [rad/s]':>14}"
    header += f" {'omega_e [rad/s]':>16}" if visco else ""
    header += f" {'f [Hz]':>12} {'I_F [kg*m^2]':>14}"
    lines.append(header)
    for row in records(result):
        line = f"{row['index']:>5d} {row['lambda_per_m']:>14.6f} {row['omega_rad_s']:>14.4f}"
        line += f" {row['omega_elastic_rad_s']:>16.4f}" if visco else ""
        line += f" {row['frequency_hz']:>12.4f} {row['generalized_inertia_kg_m2']:>14.6g}"
        lines.append(line)
    if m.boundary == "free-pinned":
        lines.append("(free-pinned shapes are normalized to 1 at Ri: they vanish at R0)")
    return "\n".join(lines)
