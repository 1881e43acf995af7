"""Files of a comparison: figures, a CSV of every time history, summary.json and a one-page report.md.

Everything is written into a temporary folder beside the target and renamed into place at the end, so an
error or Ctrl-C never leaves a half-written report. A target folder that is not empty is only replaced if
this tool created it (it holds the marker file) or with ``force``. Every file says what produced it: the
input, each model's settings (law data such as the temperature, basis, modes, coupling model, rigid roll,
ports, reduction with its order and measured error, the damping actually applied) and the numerics.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path

import numpy as np

from modal_model import InputError
from modal_model.errors import require
from modal_model.statespace.outputs import SUMMARY

from ..compare import Comparison
from ..files import atomic_folder
from .conclusions_report import (
    conclusion_lines,
    summary_entries,
    torque_diagrams,
    torque_lines,
    write_section_csv,
)
from .plots import (
    plot_bode,
    plot_bond_stress,
    plot_sweep,
    plot_temperature_sweep,
    plot_time_histories,
    plot_torque_diagram,
)

MARKER = ".lvtorsion-output"

TIME_FIGURES = {
    "time_attach.png": (["attach_accel", "attach_rate"], "Attachment station"),
    "time_interface.png": (
        ["propellant_interface_torque", "propellant_interface_shear_stress"],
        "Propellant bonds (total torque; shear stress of the worst slice)",
    ),
    "time_twist.png": (["propellant_twist", "twist"], "Twist (propellant: worst slice)"),
}
#: The quantities whose worst case over the sweep the summary gives (a per-part one: its worst part's).
SWEEP_OUTPUTS = (*SUMMARY, "section_torque")
#: The per-slice quantities whose worst slice the summary names.
SLICE_PEAKS = ("propellant_twist", "propellant_interface_shear_stress")


def check_output_dir(path: str | Path, force: bool) -> Path:
    """Refuse a non-empty folder that this tool did not create (unless `force`) before any work is done."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError("out", f"{str(path)!r} exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not (path / MARKER).exists() and not force:
        raise InputError("out", f"{str(path)!r} is not empty and was not created by lvtorsion (use --force)")
    ancestor = path.absolute().parent
    while not ancestor.exists():  # missing parents are created when the report is written
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError("out", f"{str(ancestor)!r} is not a folder")
    if not os.access(ancestor, os.W_OK):
        raise InputError("out", f"folder {str(ancestor)!r} is not writable")
    return path


def fmu_name(result) -> str:
    """The name a law's FMU is copied under into the report's folder (``fmus/``)."""
    return f"{result.model.case or 'case'}_{result.assumption}.fmu".replace("-", "_")


def _frequencies(poles) -> list[dict]:
    return [
        {"omega_rad_s": p.omega_n, "frequency_hz": p.frequency_hz}
        | ({"damping_ratio": p.damping_ratio} if p.damping_ratio is not None else {})
        for p in poles
    ]


def summary(comparison: Comparison) -> dict:
    """The summary.json contract."""
    assumptions = {}
    for name, result in comparison.results.items():
        entry = {key: result.peak(output) for output, (key, _, _) in SUMMARY.items()}
        for prefix in SLICE_PEAKS:  # which slice the peak over slices comes from (none for a zero quantity)
            entry[f"peak_{prefix}_station"] = result.worst_slice(prefix) if result.peak(prefix) > 0 else None
        entry["rms_attach_accel_rad_s2"] = result.rms("attach_accel")
        kind = "damped poles" if result.model.law.own_loss else "undamped modes"
        entry["system_frequencies"] = {"kind": kind, "modes": _frequencies(result.system_frequencies[:12])}
        entry["fmu"] = f"fmus/{fmu_name(result)}"
        entry["model"] = result.model.record()
        assumptions[name] = dict(sorted(entry.items()))
    out = {
        "case": comparison.case.name,
        "input": comparison.signal.describe() | comparison.settings.describe(),
        "options": comparison.options.effective(next(iter(comparison.results.values())).model.record()),
        "assumptions": assumptions,
        "verification": comparison.verification,
        "backend": comparison.backend,
        "numerics": comparison.numerics,
        "timings_s": {k: round(v, 3) for k, v in comparison.timings.items()},
        **summary_entries(comparison),
    }
    if comparison.causal is not None:
        out["causal"] = comparison.causal
    if comparison.temperatures is not None:
        ts = comparison.temperatures
        out["temperature_sweep"] = {
            "assumption": ts.assumption,
            "temperature_c": [float(t - 273.15) for t in ts.temperature_k],
            **{f"peak_{k}": [float(v) for v in values] for k, values in ts.peaks.items()},
            **{f"peak_{k}_station": stations for k, stations in ts.stations.items()},
        }
    if comparison.bond_stress:
        out["bond_stress"] = {b.assumption: b.record() for b in comparison.bond_stress}
    if comparison.sweep is not None:
        sweep = comparison.sweep
        out["sweep"] = {
            "band_hz": list(sweep.band),
            "even_grid_points": int(sweep.even_hz.size),
            "estimated_tolerance_relative": sweep.tolerance,
            "worst_case": {a: {o: sweep.worst_case(a, o) for o in SWEEP_OUTPUTS} for a in sweep.peaks},
            "curves": {
                a: {"frequency_hz": sweep.frequency_hz[a].tolist()}
                | {f"peak_{o}": sweep.peaks[a][o].tolist() for o in SWEEP_OUTPUTS}
                for a in sweep.peaks
            },
        }
    return out


def _worst_text(worst: dict) -> str:
    """A sweep's worst case in a table cell ("—" for a quantity that is zero at every frequency)."""
    if worst["peak"] == 0.0:
        return "— (zero)"
    where = f", slice {worst['station']}" if "station" in worst else ""
    return f"{worst['peak']:.4g} at {worst['at_hz']:.1f} Hz{where}"


def _provenance_lines(comparison: Comparison) -> list[str]:
    """The CSV's leading comment lines: what produced the numbers below them."""
    lines = [
        f"# lvtorsion compare {comparison.case.name}: input "
        + json.dumps(comparison.signal.describe() | comparison.settings.describe(), sort_keys=True),
        f"# numerics {json.dumps(comparison.numerics, sort_keys=True)}",
    ]
    for name, result in comparison.results.items():
        lines.append(f"# {name}: {json.dumps(_compact(result.model.record()), sort_keys=True, default=str)}")
    return lines


def _compact(record: dict) -> dict:
    """A model record without the per-output error table (one line of a CSV header)."""
    reduction = dict(record.get("reduction", {}))
    reduction.pop("measured_error_relative", None)
    return record | {"reduction": reduction}


def write_csv(comparison: Comparison, path: Path) -> None:
    """Comment lines saying what produced it, then time, input torque and every output of every law, each
    column's unit in its header: ``name [unit]``."""
    first = next(iter(comparison.results.values()))
    header = ["time [s]", f"{first.history.input_name} [N·m]"]
    columns = [comparison.time, first.history.input]
    for name, result in comparison.results.items():
        for output, unit in result.model.output_units.items():
            header.append(f"{name}.{output} [{unit}]")
            columns.append(result.history.outputs[output])
    with path.open("w", newline="", encoding="utf-8") as handle:
        handle.write("\n".join(_provenance_lines(comparison)) + "\n")
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in np.column_stack(columns):
            writer.writerow([f"{v:.10g}" for v in row])


def _table(rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    return "\n".join(lines)


def _frequency_table(comparison: Comparison, count: int = 6) -> list[str]:
    """System frequencies per law, saying what each column is: undamped modes, or damped poles with their
    damping ratio for a law with its own loss."""
    names = list(comparison.results)
    rows = [["mode", *(f"{n} [{_kind(comparison, n)}]" for n in names)]]
    for k in range(count):
        row = [str(k + 1)]
        for n in names:
            poles = comparison.results[n].system_frequencies
            if k >= len(poles):
                row.append("")
                continue
            p = poles[k]
            row.append(
                f"{p.omega_n:.1f}" + ("" if p.damping_ratio is None else f" (ζ {p.damping_ratio:.3f})")
            )
        rows.append(row)
    return [
        "## System frequencies ω [rad/s], rigid roll excluded",
        "",
        "Each column says what its numbers are: the undamped system's natural frequencies (the damping "
        "applied is small and listed below), or, for a propellant that damps itself, the natural frequencies "
        "ω_n = |λ| of the model's damped poles λ with their damping ratio ζ = −Re λ / |λ|.",
        "",
        _table(rows),
        "",
    ]


def _kind(comparison: Comparison, name: str) -> str:
    return "damped poles" if comparison.results[name].model.law.own_loss else "undamped modes"


def _settings_table(comparison: Comparison) -> list[str]:
    """What produced each model, one row per setting that can differ (report.md's provenance)."""
    names = list(comparison.results)
    records = {n: comparison.results[n].model.record() for n in names}
    rows = [["setting", *names]]

    def row(label: str, value) -> None:
        rows.append([label, *(value(records[n]) for n in names)])

    rows.append(["propellant law", *(comparison.results[n].model.law.text() for n in names)])
    row("coupling model", lambda r: r.get("coupling_model", "slices"))
    row("basis", lambda r: r.get("basis", ""))
    row("propellant modes", lambda r: str(r.get("propellant_modes", r.get("grain_modes", ""))))
    row("vehicle modes", lambda r: str(r.get("vehicle_modes", "")))
    row("rigid roll", lambda r: r.get("rigid_roll", "keep"))
    damping = {n: comparison.results[n].model for n in names}
    rows.append(["damping applied", *(damping[n].damping.text(damping[n].law) for n in names)])
    row("states (full → model)", lambda r: f"{r.get('full_states', r['states'])} → {r['states']}")
    row("reduction", _reduction_text)
    ports = records[names[0]].get("input_ports") or records[names[0]].get("output_ports")
    if ports:
        row("ports", lambda r: f"in {r.get('input_ports', {})}, out {r.get('output_ports', {})}")
    return ["## What produced these numbers", "", _table(rows), ""]


def _reduction_text(record: dict) -> str:
    r = record.get("reduction", {})
    if r.get("method", "none") == "none":
        return "none" + (f" ({r['why']})" if "why" in r else "")
    return (
        f"{r['method']}; bound {r['bound_relative']:.2g}, measured {r['max_measured_error_relative']:.2g} "
        "(relative, worst output)"
    )


def report_markdown(comparison: Comparison, data: dict) -> str:
    """One page an engineer can paste into a review.

    Long because it lays the page out in its order; each section with tables of its own is a function of its
    own (the conclusions, the torque diagram, the sweep, the causal law, the temperatures, the settings)."""
    case = comparison.case
    signal = data["input"]
    names = list(comparison.results)
    attach = next(iter(comparison.results.values())).model.attach_station
    rows = [["quantity", *names]]
    for key, (summary_key, label, unit) in SUMMARY.items():
        worst = " (worst slice)" if key in SLICE_PEAKS else ""
        where = f" (station {attach})" if key.startswith("attach") else ""
        rows.append(
            [
                f"peak {label}{where}{worst} [{unit}]",
                *(f"{data['assumptions'][n][summary_key]:.4g}" for n in names),
            ]
        )
    rows.append(
        [
            f"RMS roll acceleration at the attachment (station {attach}) [rad/s²]",
            *(f"{data['assumptions'][n]['rms_attach_accel_rad_s2']:.4g}" for n in names),
        ]
    )
    amplitude = signal.get("amplitude_n_m") or 1.0
    per_unit = [["peak per unit input torque", *names]]
    for key in ("attach_accel", "propellant_interface_torque"):
        summary_key, label, unit = SUMMARY[key]
        per_unit.append(
            [
                f"{label} [{unit}/(N·m)]",
                *(f"{data['assumptions'][n][summary_key] / amplitude:.4g}" for n in names),
            ]
        )
    stations = [["slice with the peak (— where the quantity is zero)", *names]]
    for prefix in SLICE_PEAKS:
        stations.append(
            [
                prefix.replace("_", " "),
                *(str(data["assumptions"][n][f"peak_{prefix}_station"] or "—") for n in names),
            ]
        )
    settings = comparison.settings
    run = f"run {settings.duration:g} s at {1e3 * settings.step:g} ms steps"
    input_station = comparison.case.require_signals().input_station
    lines = [
        f"# Booster-chug response: {case.name}",
        "",
        f"{case.title}.",
        "",
        f"Input: {comparison.signal.text()}, at station {input_station}; {run}. Propellant assumptions: "
        f"{', '.join(names)}. The attachment station (the attach_* outputs and the vehicle twist) is "
        f"{attach}. Responses are linear in the input amplitude (the model is linear and starts from rest).",
        "",
        *conclusion_lines(comparison, data),
        "## Peaks and RMS over the run",
        "",
        _table(rows),
        "",
        _table(per_unit),
        "",
        _table(stations),
        "",
        *torque_lines(comparison),
        *_frequency_table(comparison),
    ]
    lines += [
        *_sweep_lines(comparison, data),
        *_causal_lines(comparison),
        *_temperature_lines(comparison, data),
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
        *_bond_stress_lines(data.get("bond_stress")),
        *_settings_table(comparison),
    ]
    verification = data["verification"]
    check = (
        "not run (use --verify)"
        if verification is None
        else f"largest relative difference FMU vs control.forced_response of the model it was built from "
        f"{verification['fmu_vs_statespace']:.2e}; reduced vs full model "
        f"{verification['reduced_vs_full']:.2e}"
    )
    numerics = data["numerics"]
    lines += [
        f"FMUs (fmpy, {comparison.backend} backend, FMI co-simulation, exact zero-order hold, step "
        f"{comparison.settings.step:g} s; the section torques among their outputs), copied into this folder: "
        + ", ".join(f"`{data['assumptions'][n]['fmu']}`" for n in names)
        + f". Verification: {check}. Native threads: {numerics.get('native_threads')} "
        f"({numerics.get('set_by')}).",
        "",
    ]
    return "\n".join(lines)


def _sweep_lines(comparison: Comparison, data: dict) -> list[str]:
    """The sweep's section: how it ran, the estimated gap, the worst cases (none without a sweep)."""
    if comparison.sweep is None:
        return []
    names = list(comparison.results)
    worst = data["sweep"]["worst_case"]
    sweep = comparison.sweep
    sweep_rows = [["worst case over the sweep", *names]]
    for output in ("attach_accel", "propellant_interface_torque", "propellant_twist"):
        sweep_rows.append(
            [
                f"peak {output}" + (" (worst slice)" if output in SLICE_PEAKS else ""),
                *(_worst_text(worst[n][output]) for n in names),
            ]
        )
    runs = ", ".join(f"{n} {sweep.frequency_hz[n].size}" for n in names)
    return [
        f"## Chug-frequency sweep ({sweep.band[0]:.1f} to {sweep.band[1]:.1f} Hz)",
        "",
        f"The transient at {sweep.even_hz.size} evenly spaced chug frequencies, at three across the "
        "half-power width of every output's two highest resonances (found on its steady-state response), "
        "then three times at the midpoints around every output's best one ("
        f"{runs} chug frequencies in all). Estimated gap to the true worst case, largest over the "
        "outputs: "
        + ", ".join(f"{n} {sweep.tolerance[n]:.1e}" for n in names)
        + " (absolute roll angles aside: their rigid drift is no resonance).",
        "",
        _table(sweep_rows),
        "",
        "![sweep](sweep.png)",
        "",
    ]


def _causal_lines(comparison: Comparison) -> list[str]:
    """The causal law against the quasi-elastic one (none without both)."""
    if comparison.causal is None:
        return []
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
    return [
        "## Causal propellant",
        "",
        "`prony` is the causal law: a Prony-series (generalized Maxwell) propellant, damped by its "
        "own loss. "
        "`viscoelastic` is the report's quasi-elastic law, which freezes the storage modulus at each "
        "shear "
        "mode's own frequency and has no loss. How far apart they are, per unit torque at "
        f"{causal['at_chug_frequency_hz']:g} Hz and over the sweep's peaks:",
        "",
        _table(rows),
        "",
    ]


def _temperature_lines(comparison: Comparison, data: dict) -> list[str]:
    """The temperature sweep's table (none without one)."""
    if comparison.temperatures is None:
        return []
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
    return [
        f"## Launch temperature ({ts['assumption']} propellant, WLF shift)",
        "",
        _table(rows),
        "",
        "![temperature](temperature.png)",
        "",
    ]


def _bond_stress_lines(records: dict | None) -> list[str]:
    """The solid grain's bond stress over the whole face (compare's bond_stress.png)."""
    if not records:
        return []
    first = next(iter(records.values()))
    lines = [
        "## Bond shear stress over the bonded face (solid grain)",
        "",
        f"Steady state at {first['frequency_hz']:g} Hz for a {first['input_amplitude_n_m']:g} N·m input: the "
        "amplitude of τ_rθ at the bond, recovered from the bonded nodes' reactions. The peak leaves out "
        f"{first['ends_left_out_m']:.3g} m at each end of the grain, where the bond meets a free end and the "
        "stress is singular. The time histories above give each station's mean bond stress.",
        "",
        "| law | peak [Pa] | at x [m], θ [°] | mean over the face [Pa] | peak / mean |",
        "|---|---|---|---|---|",
    ]
    for law, r in records.items():
        lines.append(
            f"| {law} | {r['peak_pa']:.4g} | {r['peak_x_m']:.3f}, {r['peak_theta_deg']:.0f} | "
            f"{r['mean_abs_pa']:.4g} | {r['peak_over_mean']:.3f} |"
        )
    return [*lines, "", "![bond stress](bond_stress.png)", ""]


def write_comparison(comparison: Comparison, out_dir: str | Path, *, force: bool = False) -> Path:
    """Write all files of `comparison` into `out_dir` atomically (see the module docstring).

    Parameters
    ----------
    comparison : Comparison
    out_dir : str or Path
        Created if missing; an existing folder must be one lvtorsion wrote, or empty.
    force : bool
        Replace a non-empty folder lvtorsion did not write.

    Returns
    -------
    Path
        `out_dir`.
    """
    require(comparison, Comparison, "comparison", "run_comparison's result")
    out_dir = check_output_dir(out_dir, force)
    with atomic_folder(out_dir) as tmp:
        data = summary(comparison)
        for filename, (outputs, title) in TIME_FIGURES.items():
            plot_time_histories(comparison, outputs, tmp / filename, title=f"{comparison.case.name}: {title}")
        if comparison.sweep is not None:
            plot_sweep(comparison, tmp / "sweep.png")
        if comparison.temperatures is not None:
            plot_temperature_sweep(comparison, tmp / "temperature.png")
        if comparison.bond_stress:
            plot_bond_stress(comparison.bond_stress, tmp / "bond_stress.png")
        plot_bode(comparison.bode, tmp / "bode.png", title=comparison.case.name)
        plot_torque_diagram(
            torque_diagrams(comparison),
            tmp / "torque_diagram.png",
            title=f"{comparison.case.name}: torque diagram",
        )
        write_csv(comparison, tmp / "time_histories.csv")
        write_section_csv(comparison, tmp / "section_torques.csv")
        (tmp / "fmus").mkdir()
        for result in comparison.results.values():
            shutil.copyfile(result.fmu, tmp / "fmus" / fmu_name(result))
        (tmp / "summary.json").write_text(json.dumps(data, indent=2, default=str) + "\n")
        (tmp / "report.md").write_text(report_markdown(comparison, data))
        (tmp / MARKER).write_text("created by lvtorsion compare\n")
    return out_dir
