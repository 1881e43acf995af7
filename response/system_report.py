"""Text and JSON renderings of system modes (``lvtorsion system``)."""

from __future__ import annotations

import json

from modal_model import Case
from modal_model.coupling import SystemModes
from modal_model.statespace import TorsionStateSpace

from . import statespace_report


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


def poles_records(model: TorsionStateSpace, count: int) -> tuple[list[dict], dict]:
    """A lossy (prony) model's poles: the rigid roll and the lowest `count` − 1 oscillatory pairs (the
    system's modes, with their damping), and a summary of the real relaxation poles."""
    rows, relax = [], []
    for p in statespace_report.poles(model):
        zeta = p["damping_ratio"]
        if zeta is not None and zeta >= 1.0 - 1e-9:
            relax.append(p["omega_n_rad_s"])
        elif len(rows) < count:
            rows.append(
                {
                    "index": len(rows),
                    "omega_rad_s": p["omega_n_rad_s"],
                    "frequency_hz": p["frequency_hz"],
                    "damping_ratio": zeta,
                    "rigid_body": zeta is None,
                }
            )
    summary = {
        "count": len(relax),
        "min_rad_s": min(relax, default=None),
        "max_rad_s": max(relax, default=None),
    }
    return rows, summary


def poles_json(case: Case, model: TorsionStateSpace, count: int) -> str:
    """``lvtorsion system --assumption prony --json``: the same keys as the modes, plus damping."""
    rows, relax = poles_records(model, count)
    return json.dumps(
        {
            "case": case.name,
            "assumption": model.assumption,
            "method": "poles",
            "settings": model.settings,
            "modes": rows,
            "relaxation_poles": relax,
        },
        indent=2,
    )


def poles_table(case: Case, model: TorsionStateSpace, count: int) -> str:
    settings = ", ".join(f"{k} {v}" for k, v in model.settings.items() if v is not None)
    rows, relax = poles_records(model, count)
    lines = [
        f"System poles: {case.name} ({case.title})",
        "assumption prony (causal viscoelastic propellant damped by its own loss; vehicle undamped)",
        f"({settings})",
        "",
        f"{'index':>5} {'omega_n [rad/s]':>16} {'f [Hz]':>12} {'zeta':>8}  note",
    ]
    for row in rows:
        zeta = "-" if row["damping_ratio"] is None else f"{row['damping_ratio']:.4f}"
        note = "rigid roll" if row["rigid_body"] else ""
        lines.append(
            f"{row['index']:>5d} {row['omega_rad_s']:>16.4f} {row['frequency_hz']:>12.4f} {zeta:>8}  {note}"
        )
    if relax["count"]:
        lines.append(
            f"and {relax['count']} real relaxation poles from {relax['min_rad_s']:.4g} to "
            f"{relax['max_rad_s']:.4g} rad/s"
        )
    return "\n".join(lines)
