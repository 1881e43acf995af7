"""Files of a comparison: figures, a CSV of every time history, summary.json and a one-page report.md.

Everything is written into a temporary folder beside the target and renamed into place at the end, so an
error or Ctrl-C never leaves a half-written report. A target folder that is not empty is only replaced if
this tool created it (it holds the marker file) or with ``force``.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np

from modal_model import InputError

from .compare import PEAK_KEYS, SLICE_PEAKS, SUMMARY_QUANTITIES, Comparison
from .files import atomic_folder
from .plots import plot_bode, plot_sweep, plot_temperature_sweep, plot_time_histories

MARKER = ".lvtorsion-output"

TIME_FIGURES = {
    "time_attach.png": (["attach_accel", "attach_rate"], "Attachment station"),
    "time_interface.png": (
        ["propellant_interface_torque", "propellant_interface_shear_stress"],
        "Propellant bonds (total torque; shear stress of the worst slice)",
    ),
    "time_twist.png": (["propellant_twist", "twist"], "Twist (propellant: worst slice)"),
}


def check_output_dir(path: str | Path, force: bool) -> Path:
    """Refuse a non-empty folder that this tool did not create (unless `force`) before any work is done."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError("--out", f"{str(path)!r} exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not (path / MARKER).exists() and not force:
        raise InputError(
            "--out", f"{str(path)!r} is not empty and was not created by lvtorsion (use --force)"
        )
    ancestor = path.absolute().parent
    while not ancestor.exists():  # missing parents are created when the report is written
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError("--out", f"{str(ancestor)!r} is not a folder")
    if not os.access(ancestor, os.W_OK):
        raise InputError("--out", f"folder {str(ancestor)!r} is not writable")
    return path


def summary(comparison: Comparison) -> dict:
    """The summary.json contract."""
    assumptions = {}
    for name, result in comparison.results.items():
        entry = {key: result.peak(output) for output, key in PEAK_KEYS.items()}
        for prefix in SLICE_PEAKS:  # which slice the peak over slices comes from
            entry[f"peak_{prefix}_station"] = result.worst_slice(prefix)
        entry["rms_attach_accel_rad_s2"] = result.rms("attach_accel")
        entry["system_frequencies_rad_s"] = result.system_frequencies_rad_s[:12]
        entry["fmu"] = Path(result.fmu).name
        assumptions[name] = dict(sorted(entry.items()))
    out = {
        "case": comparison.case.name,
        "input": comparison.signal.describe()
        | {"duration_s": comparison.settings.duration, "step_s": comparison.settings.step},
        "assumptions": assumptions,
        "verification": {"max_rel_diff_fmu_vs_statespace": comparison.verification},
        "backend": comparison.backend,
        "timings_s": {k: round(v, 3) for k, v in comparison.timings.items()},
    }
    if comparison.causal is not None:
        out["causal"] = comparison.causal
    if comparison.temperatures is not None:
        ts = comparison.temperatures
        out["temperature_sweep"] = {
            "assumption": "prony",
            "temperature_c": [float(t - 273.15) for t in ts.temperature_k],
            **{f"peak_{k}": [float(v) for v in values] for k, values in ts.peaks.items()},
            **{f"peak_{k}_station": stations for k, stations in ts.stations.items()},
        }
    if comparison.sweep is not None:
        sweep = comparison.sweep
        out["sweep"] = {
            "frequency_hz": [float(f) for f in sweep.frequency_hz],
            "worst_case": {a: _worst_case(sweep, a) for a in sweep.peaks},
        }
    return out


def _worst_case(sweep, assumption: str) -> dict:
    """Per summary output: the largest peak over the sweep, its chug frequency (and slice)."""
    out = {}
    for output in PEAK_KEYS:
        values = sweep.peaks[assumption][output]
        k = int(np.argmax(values))
        out[output] = {"peak": float(values[k]), "at_hz": float(sweep.frequency_hz[k])}
        if output in SLICE_PEAKS:
            out[output]["station"] = sweep.worst_station[assumption][output][k]
    return out


def write_csv(comparison: Comparison, path: Path) -> None:
    """time, input torque, then every output of every assumption, units in the header."""
    first = next(iter(comparison.results.values()))
    units = first.model.output_units
    header = ["time [s]", f"{first.history.input_name} [N*m]"]
    columns = [comparison.time, first.history.input]
    for name, result in comparison.results.items():
        for output, unit in units.items():
            header.append(f"{name}.{output} [{unit}]")
            columns.append(result.history.outputs[output])
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in np.column_stack(columns):
            writer.writerow([f"{v:.10g}" for v in row])


def _table(rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    return "\n".join(lines)


def report_markdown(comparison: Comparison, data: dict) -> str:
    """One page an engineer can paste into a review."""
    case = comparison.case
    signal = data["input"]
    names = list(comparison.results)
    rows = [["quantity", *names]]
    for key, (label, u) in SUMMARY_QUANTITIES.items():
        rows.append([f"{label} [{u}]", *(f"{data['assumptions'][n][key]:.4g}" for n in names)])
    amplitude = signal.get("amplitude_n_m") or 1.0
    per_unit = [["peak per unit input torque", *names]]
    for key in ("peak_attach_accel_rad_s2", "peak_propellant_interface_torque_n_m"):
        label, u = SUMMARY_QUANTITIES[key]
        per_unit.append(
            [f"{label} [{u}/(N·m)]", *(f"{data['assumptions'][n][key] / amplitude:.4g}" for n in names)]
        )
    stations = [["slice with the peak", *names]]
    for prefix in SLICE_PEAKS:
        stations.append(
            [
                prefix.replace("_", " "),
                *(str(data["assumptions"][n][f"peak_{prefix}_station"]) for n in names),
            ]
        )
    freqs = [["mode", *names]]
    for k in range(6):
        freqs.append(
            [str(k + 1), *(f"{comparison.results[n].system_frequencies_rad_s[k]:.1f}" for n in names)]
        )
    described = ", ".join(f"{k} {v}" for k, v in signal.items() if v is not None)
    lines = [
        f"# Booster-chug response: {case.name}",
        "",
        f"{case.title}. Input: {described}. Propellant assumptions: {', '.join(names)}.",
        "Responses are linear in the input amplitude (the model is linear and starts from rest).",
        "",
        "## Peaks and RMS over the run",
        "",
        _table(rows),
        "",
        _table(per_unit),
        "",
        _table(stations),
        "",
        "## System frequencies [rad/s] (undamped, rigid roll excluded)",
        "",
        _table(freqs),
        "",
    ]
    if comparison.sweep is not None:
        worst = data["sweep"]["worst_case"]
        band = comparison.sweep.frequency_hz
        sweep_rows = [["worst case over the sweep", *names]]
        for output in ("attach_accel", "propellant_interface_torque", "propellant_twist"):
            sweep_rows.append(
                [
                    f"peak {output}" + (" (worst slice)" if output in SLICE_PEAKS else ""),
                    *(
                        f"{worst[n][output]['peak']:.4g} at {worst[n][output]['at_hz']:.1f} Hz"
                        + (f", slice {worst[n][output]['station']}" if output in SLICE_PEAKS else "")
                        for n in names
                    ),
                ]
            )
        lines += [
            f"## Chug-frequency sweep ({band[0]:.1f} to {band[-1]:.1f} Hz, {band.size} frequencies)",
            "",
            _table(sweep_rows),
            "",
            "![sweep](sweep.png)",
            "",
        ]
    if comparison.causal is not None:
        causal = comparison.causal
        rows = [["viscoelastic (quasi-elastic, eq 2-39) / prony (causal)", "at the chug frequency"]]
        if "ratio_over_sweep" in causal:
            rows[0].append("over the sweep (min to max)")
        for output, ratio in causal["ratio_at_chug"].items():
            row = [output + (" (worst slice)" if output in SLICE_PEAKS else ""), f"{ratio:.3g}"]
            if "ratio_over_sweep" in causal:
                span = causal["ratio_over_sweep"][output]
                row.append(f"{span['min']:.3g} to {span['max']:.3g}")
            rows.append(row)
        lines += [
            "## Causal propellant",
            "",
            "`prony` is the causal assumption: a Prony-series (generalized Maxwell) propellant, damped by "
            "its own loss. `viscoelastic` is the report's quasi-elastic law, which freezes the storage "
            "modulus at each shear mode's own frequency and has no loss. How far apart they are, per unit "
            "torque at "
            f"{causal['at_chug_frequency_hz']:g} Hz and over the sweep's peaks:",
            "",
            _table(rows),
            "",
        ]
    if comparison.temperatures is not None:
        ts = data["temperature_sweep"]
        rows = [
            [
                "temperature [°C]",
                "peak propellant twist [rad]",
                "slice",
                "peak bond shear stress [Pa]",
                "slice",
            ]
        ]
        for k, temp in enumerate(ts["temperature_c"]):
            rows.append(
                [
                    f"{temp:.1f}",
                    f"{ts['peak_propellant_twist'][k]:.4g}",
                    ts["peak_propellant_twist_station"][k],
                    f"{ts['peak_propellant_interface_shear_stress'][k]:.4g}",
                    ts["peak_propellant_interface_shear_stress_station"][k],
                ]
            )
        lines += [
            "## Launch temperature (prony propellant, WLF shift)",
            "",
            _table(rows),
            "",
            "![temperature](temperature.png)",
            "",
        ]
    lines += [
        "## Time histories",
        "",
        "![attachment](time_attach.png)",
        "",
        "![bond](time_interface.png)",
        "",
        "![twist](time_twist.png)",
        "",
        "## Frequency response",
        "",
        "![bode](bode.png)",
        "",
    ]
    verification = data["verification"]["max_rel_diff_fmu_vs_statespace"]
    check = (
        "not run (use --verify)"
        if verification is None
        else f"max relative difference FMU vs control.forced_response: {verification:.2e}"
    )
    lines += [
        "## Provenance",
        "",
        f"FMUs (fmpy, exact zero-order hold, step {comparison.settings.step:g} s): "
        + ", ".join(f"`{data['assumptions'][n]['fmu']}`" for n in names)
        + f". Verification: {check}.",
        "Damping: " + json.dumps(next(iter(comparison.results.values())).model.damping.describe()) + ".",
        "",
    ]
    return "\n".join(lines)


def write_outputs(comparison: Comparison, out_dir: str | Path, *, force: bool = False) -> Path:
    """Write all files of `comparison` into `out_dir` atomically (see the module docstring)."""
    out_dir = check_output_dir(out_dir, force)
    with atomic_folder(out_dir) as tmp:
        data = summary(comparison)
        for filename, (outputs, title) in TIME_FIGURES.items():
            plot_time_histories(comparison, outputs, tmp / filename, title=f"{comparison.case.name}: {title}")
        if comparison.sweep is not None:
            plot_sweep(comparison, tmp / "sweep.png")
        if comparison.temperatures is not None:
            plot_temperature_sweep(comparison, tmp / "temperature.png")
        plot_bode(
            comparison.bode,
            tmp / "bode.png",
            title=f"{comparison.case.name}: {comparison.bode.output} per unit {comparison.bode.input}",
        )
        write_csv(comparison, tmp / "time_histories.csv")
        (tmp / "summary.json").write_text(json.dumps(data, indent=2) + "\n")
        (tmp / "report.md").write_text(report_markdown(comparison, data))
        (tmp / MARKER).write_text("created by lvtorsion compare\n")
    return out_dir
