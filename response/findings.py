"""What a comparison shows: the envelope over the propellant laws of every reported quantity, which law
governs it, and a few sentences generated from the numbers (each with the numbers it quotes, so a test can
hold the sentence to the run).

The sentences, each written only where the data show it:

* which law governs which quantity, at the chug and over the sweep;
* the absorber effect: a deformable propellant whose attachment response at the chug is under half the
  rigid one's, with an antiresonance of that response near its first fixed-interface shear frequency (the
  grain moving against the case);
* the causal law's distance from the quasi-elastic one (the report's eq 2-39), at the chug and over the
  sweep;
* where, per unit torque, a deformable propellant's bond torque exceeds the rigid one's (steady state on a
  fine grid over the sweep band);
* the largest section torque and where it is.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from modal_model.propellant.shear_modes import shear_modes
from modal_model.statespace.outputs import SUMMARY, label_of

from .frequency import output_response
from .loads import TorqueDiagram, run_torque_diagram, sweep_torque_diagram

#: A deformable law's attachment response below this fraction of the rigid one's is an absorber effect.
ABSORBED = 0.5
#: How near the fixed-interface shear frequency (relative) an antiresonance must be to be its doing.
NEAR = 0.25


@dataclass(frozen=True)
class Finding:
    """One sentence of the report's conclusions, its topic, and the numbers it quotes."""

    topic: str
    text: str
    numbers: dict = field(default_factory=dict)


#: What the sentences call each quantity (the figures' labels carry parentheses of their own).
NAMES = {
    "attach_accel": "attachment roll acceleration",
    "twist": "vehicle twist",
    "propellant_interface_torque": "total bond torque",
    "propellant_twist": "propellant twist",
    "propellant_interface_shear_stress": "bond shear stress",
    "section_torque": "section torque",
}
#: A band where a law's bond torque exceeds the rigid one's by less than this factor is not reported.
EXCEEDS = 1.1


def format_value(value: float) -> str:
    """Four significant digits, no exponent for the torques and stresses an engineer reads."""
    return f"{value:.0f}" if 1e3 <= abs(value) < 1e7 else f"{value:.4g}"


def envelope(comparison) -> dict[str, dict]:
    """Per reported quantity (and the largest section torque): the largest peak over the laws and the law
    that gives it, over the run and, with a sweep, over the sweep (with its chug frequency)."""
    out = {}
    run_diagram = run_torque_diagram(comparison)
    sweep_diagram = sweep_torque_diagram(comparison) if comparison.sweep is not None else None
    for key, (_, label, unit) in SUMMARY.items():
        peaks = {law: r.peak(key) for law, r in comparison.results.items()}
        law = max(peaks, key=peaks.get)
        entry = {"label": label, "unit": unit, "peak": peaks[law], "governed_by": law}
        if comparison.sweep is not None:
            worst = {a: comparison.sweep.worst_case(a, key) for a in comparison.sweep.peaks}
            top = max(worst, key=lambda a: worst[a]["peak"])
            entry["sweep"] = worst[top] | {"governed_by": top}
        out[key] = entry
    k = run_diagram.largest
    out["section_torque"] = {
        "label": "section torque (largest section)",
        "unit": "N·m",
        "peak": float(run_diagram.envelope[k]),
        "governed_by": run_diagram.governing[k],
        "section": run_diagram.sections[k].label,
    }
    if sweep_diagram is not None:
        k = sweep_diagram.largest
        law = sweep_diagram.governing[k]
        out["section_torque"]["sweep"] = {
            "peak": float(sweep_diagram.envelope[k]),
            "at_hz": float(sweep_diagram.at_hz[law][k]),
            "station": sweep_diagram.sections[k].label,
            "governed_by": law,
        }
    return out


def _governs(comparison, table: dict, where: str) -> Finding:
    """Which law governs which quantities (`where`: "run" or "sweep")."""
    by_law: dict[str, list[str]] = {}
    for key, entry in table.items():
        law = entry["governed_by"] if where == "run" else entry["sweep"]["governed_by"]
        by_law.setdefault(law, []).append(key)
    chug = getattr(comparison.signal, "frequency", None)
    at = f"At the {chug:g} Hz chug" if where == "run" and chug else "Over the run"
    if where == "sweep":
        at = "Over the chug sweep"
    parts = []
    for law, keys in by_law.items():
        quantities = ", ".join(
            f"{NAMES.get(k, table[k]['label'])} ({format_value(_value(table[k], where))} {table[k]['unit']}"
            + (f" at {table[k]['sweep']['at_hz']:.1f} Hz" if where == "sweep" else "")
            + ")"
            for k in keys
        )
        parts.append(f"the {law} propellant gives the largest {quantities}")
    numbers = {k: {"law": e["governed_by"] if where == "run" else e["sweep"]["governed_by"],
                   "value": _value(e, where)} for k, e in table.items()}  # fmt: skip
    return Finding(f"governs ({where})", f"{at}, " + "; ".join(parts) + ".", numbers)


def _value(entry: dict, where: str) -> float:
    return entry["peak"] if where == "run" else entry["sweep"]["peak"]


def _absorber(comparison) -> list[Finding]:
    """A deformable law whose attachment response is under :data:`ABSORBED` of the rigid one's at the chug,
    with an antiresonance of its attachment response near the first fixed-interface shear frequency."""
    chug = getattr(comparison.signal, "frequency", None)
    if chug is None or "rigid" not in comparison.results or comparison.case.system.coupling_model != "slices":
        return []
    rigid = comparison.results["rigid"].peak("attach_accel")
    if rigid <= 0.0:  # a run with no input yet (it ends before the onset)
        return []
    system = comparison.case.system
    shear_hz = min(shear_modes(s, 1, "free-pinned").omega[0] for s in system.slices) / (2 * np.pi)
    found = []
    for law, result in comparison.results.items():
        if not result.model.law.deformable or law == "rigid":
            continue
        ratio = result.peak("attach_accel") / rigid
        if ratio >= ABSORBED:
            continue
        f = np.geomspace(shear_hz * (1 - NEAR), shear_hz * (1 + NEAR), 801)
        k = list(result.model.output_units).index("attach_accel")
        h = np.abs(output_response(result.model, k, 2 * np.pi * f))
        minima = np.flatnonzero((h[1:-1] < h[:-2]) & (h[1:-1] < h[2:])) + 1
        if not minima.size:
            continue
        anti = float(f[minima[np.argmin(h[minima])]])
        station = result.model.attach_station
        text = (
            f"The {law} propellant's roll acceleration at the attachment station {station} is "
            f"{format_value(result.peak('attach_accel'))} rad/s² at {chug:g} Hz, {ratio:.3g} of the rigid "
            f"propellant's {format_value(rigid)}: its attachment response has an antiresonance at "
            f"{anti:.1f} Hz, near its first fixed-interface shear frequency ({shear_hz:.1f} Hz), where the "
            "grain moves against the case and absorbs the chug (a tuned-absorber effect)."
        )
        numbers = {"law": law, "ratio": ratio, "shear_hz": shear_hz, "antiresonance_hz": anti}
        found.append(Finding(f"absorber ({law})", text, numbers))
    return found


def _causal(comparison) -> list[Finding]:
    causal = comparison.causal
    if causal is None:
        return []
    at = causal["ratio_at_chug"]
    low, high = min(at.values()), max(at.values())
    text = (
        f"The report's quasi-elastic law (viscoelastic) gives {low:.2f} to {high:.2f} times the causal "
        f"(prony) propellant's response per unit torque at {causal['at_chug_frequency_hz']:g} Hz"
    )
    numbers = {"at_chug_min": low, "at_chug_max": high}
    if "ratio_over_sweep" in causal:
        spans = causal["ratio_over_sweep"]
        key = max(spans, key=lambda k: spans[k]["max"])
        text += (
            f", and up to {spans[key]['max']:.3g} times ({NAMES.get(key, label_of(key))}) across the sweep: "
            "it has no loss, so its resonances are not damped by the material"
        )
        numbers |= {"over_sweep_max": spans[key]["max"], "over_sweep_quantity": key}
    return [Finding("causal", text + ".", numbers)]


def exceedance_bands(
    comparison, law: str, key: str = "propellant_interface_torque", points: int = 2000
) -> list[tuple[float, float, float, float]]:
    """Where `law`'s steady-state response of `key` per unit torque exceeds the rigid law's over the sweep
    band: (from [Hz], to [Hz], largest ratio, at [Hz]) per band."""
    band = comparison.sweep.band
    f = np.geomspace(band[0], band[1], points)
    h = {}
    for name in (law, "rigid"):
        model = comparison.results[name].model
        h[name] = np.abs(output_response(model, list(model.output_units).index(key), 2 * np.pi * f))
    ratio = np.divide(h[law], h["rigid"], out=np.zeros_like(h[law]), where=h["rigid"] > 0)
    above = ratio > 1.0
    bands = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], above.astype(int), [0]])))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        k = start + int(np.argmax(ratio[start:stop]))
        bands.append((float(f[start]), float(f[stop - 1]), float(ratio[k]), float(f[k])))
    return bands


def _above_rigid(comparison) -> list[Finding]:
    if comparison.sweep is None or "rigid" not in comparison.results:
        return []
    found = []
    for law, result in comparison.results.items():
        if not result.model.law.deformable:
            continue
        bands = [b for b in exceedance_bands(comparison, law) if b[2] >= EXCEEDS]
        low, high = comparison.sweep.band
        what = f"Per unit torque the {law} propellant's total bond torque"
        if not bands:
            text = (
                f"{what} is nowhere more than {100 * (EXCEEDS - 1):.0f} % above the rigid one's over the "
                f"sweep band ({low:.1f} to {high:.1f} Hz)."
            )
        else:
            spans = "; ".join(
                f"{a:.1f} to {b:.1f} Hz (up to {r:.3g} times at {at:.1f} Hz)" for a, b, r, at in bands
            )
            text = (
                f"{what} is above the rigid one's from {spans} (bands where it is at most "
                f"{100 * (EXCEEDS - 1):.0f} % above left out)."
            )
        found.append(Finding(f"above rigid ({law})", text, {"law": law, "bands": bands}))
    return found


def _largest_section(table: dict) -> Finding:
    entry = table["section_torque"]
    text = (
        f"The largest section torque over the run is {format_value(entry['peak'])} N·m in section "
        f"{entry['section']} ({entry['governed_by']} propellant)"
    )
    if "sweep" in entry:
        s = entry["sweep"]
        text += (
            f"; over the sweep {format_value(s['peak'])} N·m in section {s['station']} ({s['governed_by']}, "
            f"{s['at_hz']:.1f} Hz)"
        )
    return Finding(
        "sections", text + ".", {"run": entry["peak"], "sweep": entry.get("sweep", {}).get("peak")}
    )


def findings(comparison, table: dict | None = None) -> list[Finding]:
    """The conclusions of a comparison (module docstring), in report order (`table`: its
    :func:`envelope`, computed here if not given)."""
    table = envelope(comparison) if table is None else table
    out = [_governs(comparison, table, "run")]
    if comparison.sweep is not None:
        out.append(_governs(comparison, table, "sweep"))
    return (
        out
        + _absorber(comparison)
        + _causal(comparison)
        + _above_rigid(comparison)
        + [_largest_section(table)]
    )


__all__ = ["Finding", "TorqueDiagram", "envelope", "exceedance_bands", "findings"]
