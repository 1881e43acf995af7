"""Text and JSON renderings of system modes (``lvtorsion system``)."""

from __future__ import annotations

import json

from modal_model import Case
from modal_model.coupling import SystemModes


def records(modes: SystemModes) -> list[dict]:
    """One dict per system mode with the names of the JSON contract."""
    return [
        {
            "index": i,
            "omega_rad_s": float(modes.omega[i]),
            "frequency_hz": float(modes.frequency_hz[i]),
            "rigid_body": bool(modes.rigid[i]),
        }
        for i in range(modes.n_modes)
    ]


def to_json(case: Case, modes: SystemModes, count: int) -> str:
    """The ``--json`` object: case, assumption, method, settings and the lowest `count` modes."""
    return json.dumps(
        {
            "case": case.name,
            "assumption": modes.assumption,
            "method": modes.method,
            "settings": modes.settings,
            "modes": records(modes)[:count],
        },
        indent=2,
    )


def to_table(case: Case, modes: SystemModes, count: int) -> str:
    """A readable table of the lowest `count` system modes."""
    settings = ", ".join(f"{k} {v}" for k, v in modes.settings.items() if k != "method")
    lines = [
        f"System modes: {case.name} ({case.title})",
        f"assumption {modes.assumption}, method {modes.method}" + (f" ({settings})" if settings else ""),
        "",
        f"{'index':>5} {'omega [rad/s]':>14} {'f [Hz]':>12}  note",
    ]
    for row in records(modes)[:count]:
        note = "rigid roll" if row["rigid_body"] else ""
        lines.append(f"{row['index']:>5d} {row['omega_rad_s']:>14.4f} {row['frequency_hz']:>12.4f}  {note}")
    return "\n".join(lines)
