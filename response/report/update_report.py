"""report.md of an update: what was fitted to what, the parameter table with its standard deviations and
correlations, what the data do not determine, the FRFs before and after, and what the update did to the
case's chug response; it concludes."""

from __future__ import annotations

from pathlib import Path

from ..files import atomic_folder
from ..updating import ChugEffect, Update
from .comparison import MARKER
from .plots import plot_update

FIGURE = "update_frf.png"


def _percent(before: float, after: float) -> str:
    return f"{100 * (after / before - 1):+.1f} %" if before else "-"


def report_text(result: Update, effect: ChugEffect, case_file: str) -> str:
    """The report's Markdown (the figure :data:`FIGURE` beside it)."""
    low, high = result.band_hz
    measured = result.measured
    lines = [
        f"# Model update of {result.case.name} ({result.assumption}) against {measured.source}",
        "",
        f"Fitted {len(result.parameters)} parameters of the {result.assumption} model (its full modal model) "
        f"to {len(measured.channels)} measured FRFs ({', '.join(c.name for c in measured.channels)}) per N·m "
        f"at station {result.case.signals.input_station}, {measured.frequency_hz.size} frequencies over "
        f"{low:g}-{high:g} Hz: least squares on log magnitude and phase (smoothed, then as measured), "
        f"then on the {result.weighting} noise model's maximum-likelihood residual; "
        f"{result.evaluations} model builds, {result.seconds:.1f} s. The updated case: `{case_file}`.",
        "",
        f"The updated model: {_settings(result.model)}.",
        "",
        "## Parameters",
        "",
        "| field | what | initial | updated | 1σ | 1σ / value | change |",
        "|---|---|---|---|---|---|---|",
    ]
    for p, v, s in zip(result.parameters, result.values, result.std, strict=True):
        lines.append(
            f"| `{p.path}` | {p.meaning or '-'} | {p.shown(p.initial)} | {p.shown(v)} | {s:.3g} {p.unit} | "
            f"{s / abs(v):.2%} | {_percent(p.initial, v)} |"
        )
    names = [f"`{p.path}`" for p in result.parameters]
    lines += ["", "Correlation of the estimates:", "", "| | " + " | ".join(names) + " |",
              "|---" * (len(names) + 1) + "|"]  # fmt: skip
    for name, row in zip(names, result.correlation, strict=True):
        lines.append(f"| {name} | " + " | ".join(f"{v:+.3f}" for v in row) + " |")
    lines += ["", "## What the data determine", ""]
    if result.warnings:
        lines += [f"- **{w}**" for w in result.warnings]
    else:
        lines.append(
            "Every parameter is determined by the data (the scaled Fisher information is well conditioned) "
            "and none is at its bound."
        )
    noise = ", ".join(f"{c.name} {n:.2%}" for c, n in zip(measured.channels, result.noise, strict=True))
    lines += [
        "",
        f"Cost {result.initial_cost:.4g} before, {result.cost:.4g} after. The residual's level per channel "
        f"(what the standard deviations assume as the data's noise, of each channel's "
        f"{'peak' if result.weighting == 'peak' else 'magnitude'}): {noise}.",
        "",
        f"![measured FRFs with the model before and after]({FIGURE})",
        "",
        "## What the update did to the chug response",
        "",
        f"The case's chug ({effect.chug['frequency_hz']:g} Hz, {effect.chug['amplitude_n_m']:g} N·m), each "
        "model reduced as `lvtorsion compare` runs it, peak |y|:",
        "",
        "| output | before | after | change |",
        "|---|---|---|---|",
    ]
    for name, (before, after) in effect.peaks.items():
        unit = effect.units[name]
        lines.append(f"| {name} | {before:.4g} {unit} | {after:.4g} {unit} | {_percent(before, after)} |")
    before, after = effect.frequencies_hz
    lines += [
        "",
        "First elastic system frequencies [Hz]: before "
        + ", ".join(f"{f:.2f}" for f in before)
        + "; after "
        + ", ".join(f"{f:.2f}" for f in after)
        + ".",
        "",
        "## Conclusion",
        "",
        _conclusion(result, effect),
        "",
        f"The worst case over the chug frequency: `lvtorsion compare {case_file}`.",
        "",
    ]
    return "\n".join(lines)


def _settings(model: dict) -> str:
    """What produced the updated model, from its record: law, temperature, damping, basis, modes, states."""
    damping = model.get("damping", {})
    law = model.get("law", {})
    parts = [f"law {law.get('law', model.get('assumption', '?'))}"]
    if "temperature_c" in law:
        parts.append(f"at {law['temperature_c']:g} °C")
    parts.append(f"vehicle damping ratio {damping.get('vehicle_ratio', 0):g}")
    parts.append(f"propellant damping: {damping.get('propellant_ratio', damping.get('propellant', 'none'))}")
    for key in ("coupling_model", "basis", "propellant_modes", "vehicle_modes", "states"):
        if key in model:
            parts.append(f"{key.replace('_', ' ')} {model[key]}")
    return ", ".join(parts)


def _conclusion(result: Update, effect: ChugEffect) -> str:
    changes = {name: after / before - 1 for name, (before, after) in effect.peaks.items() if before}
    worst = max(changes, key=lambda k: abs(changes[k])) if changes else None
    moved = ", ".join(
        f"{p.path} {_percent(p.initial, v)} (±{s / abs(v):.1%})"
        for p, v, s in zip(result.parameters, result.values, result.std, strict=True)
    )
    verdict = (
        "The data determine every fitted parameter."
        if result.identifiable
        else "The data do not determine every fitted parameter (above): fix or drop the ones named before "
        "using their values."
    )
    effect_text = (
        f" The largest effect on the chug response: {worst} {100 * changes[worst]:+.1f} %." if worst else ""
    )
    return f"The update moved {moved}. {verdict}{effect_text}"


def write_report(result: Update, effect: ChugEffect, folder: Path, case_file: str) -> Path:
    """report.md and its figure as the folder `folder` (replaced whole, or left as it was on an error);
    returns report.md's path. The text is made before anything is written."""
    text = report_text(result, effect, case_file)
    with atomic_folder(folder) as tmp:
        plot_update(result, tmp / FIGURE)
        (tmp / "report.md").write_text(text, encoding="utf-8")
        (tmp / MARKER).write_text("created by lvtorsion update\n")
    return folder / "report.md"
