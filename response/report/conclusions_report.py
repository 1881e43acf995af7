"""The parts of a comparison's report that answer its question: the conclusions, the envelope over the
propellant laws, and the torque diagram (report.md's sections, section_torques.csv, summary.json's
entries)."""

from __future__ import annotations

import csv
from pathlib import Path

from ..findings import NAMES, envelope, findings, format_value
from ..loads import TorqueDiagram, run_torque_diagram, sweep_torque_diagram


def _table(rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows[1:]])


def conclusion_lines(comparison, data: dict) -> list[str]:
    """ "What this shows" (:func:`response.findings.findings`) and the envelope table, from summary.json's
    entries (:func:`summary_entries`)."""
    table = data["envelope"]
    station = next(iter(comparison.results.values())).model.attach_station
    rows = [["quantity", "envelope over the run", "governed by"]]
    if comparison.sweep is not None:
        rows[0] += ["envelope over the sweep", "governed by", "chug frequency"]
    for key, entry in table.items():
        name = NAMES.get(key, entry["label"])
        if key.startswith("attach"):
            name += f" (station {station})"
        where = f", section {entry['section']}" if "section" in entry else ""
        row = [f"{name} [{entry['unit']}]", f"{format_value(entry['peak'])}{where}", entry["governed_by"]]
        if "sweep" in entry:
            s = entry["sweep"]
            part = (
                f", {'section' if key == 'section_torque' else 'slice'} {s['station']}"
                if "station" in s
                else ""
            )
            row += [f"{format_value(s['peak'])}{part}", s["governed_by"], f"{s['at_hz']:.1f} Hz"]
        rows.append(row)
    return [
        "## What this shows",
        "",
        *(f"- {f['text']}" for f in data["conclusions"]),
        "",
        "## Envelope over the propellant laws",
        "",
        "The largest peak of each quantity over the assumptions, and the assumption that gives it: the value "
        "to design to when the propellant's behaviour is uncertain between them (per-slice quantities: the "
        "worst slice; section torque: the worst section).",
        "",
        _table(rows),
        "",
    ]


def torque_diagrams(comparison) -> list[TorqueDiagram]:
    """The run's torque diagram, and the sweep's where there is one."""
    return [run_torque_diagram(comparison)] + (
        [sweep_torque_diagram(comparison)] if comparison.sweep is not None else []
    )


def torque_lines(comparison) -> list[str]:
    """The torque diagram's section of report.md: the figure and every section's peaks."""
    diagrams = torque_diagrams(comparison)
    run, sweep = diagrams[0], diagrams[1] if len(diagrams) > 1 else None
    laws = list(run.peaks)
    rows = [["section", "x [m]", *(f"{law} [N·m]" for law in laws), "envelope [N·m]", "governed by"]]
    if sweep is not None:
        rows[0] += ["sweep envelope [N·m]", "governed by, at"]
    for k, s in enumerate(run.sections):
        x = f"{run.positions[s.a]:.2f} to {run.positions[s.b]:.2f}"
        row = [s.label, x, *(format_value(run.peaks[law][k]) for law in laws)]
        row += [f"**{format_value(run.envelope[k])}**", run.governing[k]]
        if sweep is not None:
            law = sweep.governing[k]
            row += [format_value(sweep.envelope[k]), f"{law}, {sweep.at_hz[law][k]:.1f} Hz"]
        rows.append(row)
    return [
        "## Torque diagram",
        "",
        "The internal torque of every vehicle section (the spring between two stations with its parallel "
        "damper, the vehicle's modal damping routed through the springs: `section_torque_<A>_<B>`, what A's "
        "side applies to B's), peak over the run per assumption and the envelope over them; with the sweep, "
        "each section's worst case over the chug frequency. Every station's section torques balance its "
        "inertial, applied and bond torques (tested). Also in `section_torques.csv`.",
        "",
        "![torque diagram](torque_diagram.png)",
        "",
        _table(rows),
        "",
    ]


def write_section_csv(comparison, path: Path) -> None:
    """Every section's peaks: per law over the run, the envelope, and the sweep's worst cases."""
    diagrams = torque_diagrams(comparison)
    run = diagrams[0]
    laws = list(run.peaks)
    header = ["section", "output", "x_a [m]", "x_b [m]", *(f"run {law} [N·m]" for law in laws)]
    header += ["run envelope [N·m]", "run governed by"]
    if len(diagrams) > 1:
        header += [f"sweep {law} [N·m]" for law in laws] + [f"sweep {law} at [Hz]" for law in laws]
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for k, s in enumerate(run.sections):
            row = [s.label, s.name, run.positions[s.a], run.positions[s.b]]
            row += [f"{run.peaks[law][k]:.10g}" for law in laws] + [
                f"{run.envelope[k]:.10g}",
                run.governing[k],
            ]
            if len(diagrams) > 1:
                sweep = diagrams[1]
                row += [f"{sweep.peaks[law][k]:.10g}" for law in laws]
                row += [f"{sweep.at_hz[law][k]:.6g}" for law in laws]
            writer.writerow(row)


def summary_entries(comparison) -> dict:
    """summary.json's conclusions, envelope and torque diagrams."""
    table = envelope(comparison)
    return {
        "conclusions": [{"topic": f.topic, "text": f.text} for f in findings(comparison, table)],
        "envelope": table,
        "torque_diagram": [d.record() for d in torque_diagrams(comparison)],
    }
