"""The files of a dispersion study: samples.csv, summary.json, exceedance and sensitivity figures, report.md.

Written into a temporary folder that replaces the output folder only when everything is written (the same
contract as ``compare``): an error or Ctrl-C leaves nothing half-written.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from modal_model.case import case_from_document
from modal_model.errors import require
from modal_model.statespace.outputs import KEY_OUTPUTS
from modal_model.statespace.projection import GROWTH_LIMIT
from modal_model.statespace.sections import vehicle_sections

from ..files import atomic_folder
from ..findings import format_value
from ..loads import TorqueDiagram
from ..report.comparison import MARKER
from ..report.plots import plot_exceedance, plot_sensitivity, plot_torque_diagram
from .dispersion import PERCENTILES, ROUTES, DispersionResult, rank_correlations, statistics
from .study_parts import KEPT


def summary(result: DispersionResult, units: dict[str, str]) -> dict:
    """The summary.json contract: per assumption and output the statistics of the peaks, and the inputs of
    the worst sample; the study's seed, size and engine; failures; rank correlations of the key outputs."""
    study = result.study
    labels = [v.label for v in study.variations]
    ran = [s for s in result.samples if s.error is None]
    assumptions = {}
    for assumption in study.assumptions:
        entry = {}
        for output in result.outputs(assumption):
            values = result.values(assumption, output)
            worst = ran[int(values.argmax())]
            entry[output] = {"unit": units.get(output, ""), **statistics(values)} | {
                "worst_sample": {"index": worst.index, "inputs": dict(zip(labels, worst.inputs, strict=True))}
            }
        assumptions[assumption] = entry
    sensitivity = {
        a: {o: dict(zip(labels, rank_correlations(result, a, o), strict=True)) for o in KEY_OUTPUTS}
        for a in study.assumptions
        if result.outputs(a)
    }
    return {
        "case": study.case_name,
        "samples": study.samples,
        "seed": study.seed,
        "variations": [v.describe() for v in study.variations],
        "route": route_record(result),
        "options": study.options.describe(),
        "engine": result.engine,
        "workers": result.workers,
        "numerics": {
            "native_threads": 1,
            "set_by": "one thread per sample on every engine (response.threads)",
        },
        "resumed_samples": result.resumed,
        "seconds": round(result.seconds, 3),
        "samples_per_second": round(result.ran / result.seconds, 3) if result.seconds > 0 else None,
        "percentiles": PERCENTILES,
        "failed": [
            {"index": s.index, "error": s.error, "inputs": dict(zip(labels, s.inputs, strict=True))}
            for s in result.failed
        ],
        "assumptions": assumptions,
        "sensitivity_spearman": sensitivity,
    }


#: How each route's transients are computed (the record's words).
EXACT_TRANSIENT = "modal, exact discrete impulse response by FFT convolution (response.transient)"
REDUCED_TRANSIENT = "lifted ZOH recursion, no eigendecomposition (response.lifted)"


def _reduced_record(result: DispersionResult, assumption: str) -> dict:
    """A reduced law's points, transient, certificate and the samples that fell back to its full model."""
    fell_back = [s.index for s in result.samples if assumption in s.fell_back]
    return {
        "interpolation_points": len(result.study.points[assumption]),
        "transient": REDUCED_TRANSIENT,
        "passivity": f"certified per sample, energy growth rate below {GROWTH_LIMIT:g}/s",
        "fell_back_to_exact": fell_back,
    }


def route_record(result: DispersionResult) -> dict:
    """How the samples ran: the route, each assumption's model order, and the reduced route's check."""
    study = result.study
    record: dict = {"name": study.route, "description": ROUTES[study.route], "models": {}}
    for assumption in study.assumptions:
        states = result.states(assumption)
        reduced = assumption in study.points and study.route == "reduced"
        record["models"][assumption] = {
            "method": "rational Krylov (structured solves)" if reduced else "exact (full modal model)",
            "states_min": states[0] if states else None,
            "states_max": states[1] if states else None,
        } | (_reduced_record(result, assumption) if reduced else {"transient": EXACT_TRANSIENT})
        if study.ignored.get(assumption):
            record["models"][assumption]["independent_of"] = list(study.ignored[assumption])
    if study.grain is not None:
        record["grain_mesh"] = study.grain
    check = result.check()
    if check is not None:
        record["check"] = {
            "samples": list(check.samples),
            "tolerance": check.tolerance,
            "within_tolerance": check.within,
            "largest_relative_peak_difference": None
            if check.worst is None
            else {"value": check.worst[0], "sample": check.worst[1], "assumption": check.worst[2],
                  "output": check.worst[3]},
            "per_output": check.difference,
        }  # fmt: skip
    return record


def write_samples_csv(result: DispersionResult, units: dict[str, str], path: Path) -> None:
    """One row per sample: its inputs (units in the header), every peak per assumption, its error."""
    study = result.study
    columns = [(a, o) for a in study.assumptions for o in result.outputs(a)]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["sample", *(v.label for v in study.variations)]
            + [f"{a}.{o} [{units.get(o, '')}]" for a, o in columns]
            + ["error"]
        )
        for s in result.samples:
            peaks = [repr(s.peaks[a][o]) if s.error is None else "" for a, o in columns]
            writer.writerow([s.index, *(repr(x) for x in s.inputs), *peaks, s.error or ""])


def _listing(indices: list[int], most: int = 8) -> str:
    shown = ", ".join(map(str, indices[:most]))
    return shown if len(indices) <= most else f"{shown}, ... {indices[-1]}"


def _route_lines(route: dict) -> list[str]:
    lines = [
        f"## Route: {route['name']}",
        "",
        f"{route['description'][0].upper()}{route['description'][1:]}.",
        "",
        "| assumption | model | states | transient |",
        "|---|---|---|---|",
    ]
    fell_back = {}
    for assumption, m in route["models"].items():
        states = (
            m["states_min"] if m["states_min"] == m["states_max"] else f"{m['states_min']}-{m['states_max']}"
        )
        lines.append(f"| {assumption} | {m['method']} | {states} | {m['transient']} |")
        if m.get("fell_back_to_exact"):
            fell_back[assumption] = m["fell_back_to_exact"]
    lines.append("")
    for assumption, m in route["models"].items():
        if m.get("independent_of"):
            lines += [
                f"{assumption}: its model does not depend on {', '.join(m['independent_of'])}: one model.",
                "",
            ]
    if "grain_mesh" in route:
        lines += [f"The grain's mesh: {route['grain_mesh']}.", ""]
    passivity = next((m["passivity"] for m in route["models"].values() if "passivity" in m), None)
    if passivity is not None:
        lines += [f"Passivity of the reduced models: {passivity} (a Cholesky factorization).", ""]
    for assumption, indices in fell_back.items():
        count = f"{len(indices)} sample{'s' if len(indices) > 1 else ''}"
        lines += [
            f"{assumption}: {count} ran the full model instead, the reduced model not certified passive "
            f"({_listing(indices)}).",
            "",
        ]
    check = route.get("check")
    if check is None:
        return lines
    worst = check["largest_relative_peak_difference"]
    if worst is None:
        return [
            *lines,
            "Not checked against the exact route (`--check 0`): the reduced route's error is unknown.",
            "",
        ]
    verdict = "within" if check["within_tolerance"] else "**above**"
    lines += [
        f"Checked against the exact route on {len(check['samples'])} samples "
        f"({_listing(check['samples'])}): "
        f"the largest relative peak difference is {worst['value']:.2g} ({worst['assumption']} "
        f"`{worst['output']}`, sample {worst['sample']}), {verdict} the tolerance {check['tolerance']:g}. "
        "Per assumption, over its outputs:",
        "",
        "| assumption | largest relative peak difference |",
        "|---|---|",
        *(f"| {a} | {max(v.values()):.2g} |" for a, v in check["per_output"].items() if v),
        "",
    ]
    return lines


def percentile_torque_diagram(result: DispersionResult) -> TorqueDiagram | None:
    """Every section's P99.87 peak torque over the samples, per assumption (None: no sample ran)."""
    study = result.study
    laws = [a for a in study.assumptions if result.outputs(a)]
    if not laws or not study.options.section_torques:
        return None
    case = case_from_document(study.case_name, study.source, study.document)
    sections = vehicle_sections(case.vehicle, case.damping)
    peaks = {a: np.array([statistics(result.values(a, s.name))["p99_87"] for s in sections]) for a in laws}
    positions = {s.name: s.position for s in case.vehicle.stations}
    return TorqueDiagram(sections, positions, peaks, "P99.87 of the samples")


def _torque_lines(diagram: TorqueDiagram) -> list[str]:
    laws = list(diagram.peaks)
    rows = ["| section | " + " | ".join(f"{a} [N·m]" for a in laws) + " | envelope [N·m] | governed by |"]
    rows.append("|---|" + "---|" * (len(laws) + 2))
    for k, s in enumerate(diagram.sections):
        values = " | ".join(format_value(diagram.peaks[a][k]) for a in laws)
        rows.append(
            f"| {s.label} | {values} | **{format_value(diagram.envelope[k])}** | {diagram.governing[k]} |"
        )
    return [
        "## Torque diagram (P99.87 per section)",
        "",
        "Each vehicle section's peak torque (`section_torque_<A>_<B>`), its 99.87th percentile over the "
        "samples per assumption, and the envelope over the assumptions.",
        "",
        "![torque diagram](torque_diagram.png)",
        "",
        *rows,
        "",
    ]


def report_markdown(result: DispersionResult, data: dict) -> str:
    study = result.study
    lines = [
        f"# Dispersion study: {study.case_name}",
        "",
        f"{study.samples} samples, seed {study.seed}, {result.engine}: {result.seconds:.1f} s "
        f"({data['samples_per_second']} samples/s"
        + (f"; {result.resumed} samples read back from an earlier run" if result.resumed else "")
        + "). Each sample builds the case with the sampled values and every assumption's full state-space "
        "model, and runs the chug transient from rest.",
        "",
        "Varied:",
        "",
        *(f"* `{text}`" for text in data["variations"]),
        "",
        *_route_lines(data["route"]),
    ]
    if not study.variations:
        lines += ["Nothing is varied: every sample is the nominal case (zero spread).", ""]
    lines += [
        "## Peaks (3-sigma: the 99.87th percentile)",
        "",
        "| assumption | output | unit | mean | sd | P99.87 | max | worst sample |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for assumption, entry in data["assumptions"].items():
        for output in (*KEY_OUTPUTS, "section_torque"):
            if output in entry:
                e = entry[output]
                lines.append(
                    f"| {assumption} | {output} | {e['unit']} | {e['mean']:.4g} | {e['sd']:.3g} | "
                    f"{e['p99_87']:.4g} | {e['max']:.4g} | {e['worst_sample']['index']} |"
                )
    lines += [
        "",
        f"P99.87 of {study.samples} samples interpolates at rank {0.9987 * (study.samples - 1):.1f} of the "
        "sorted peaks (numpy's linear rule): below about 770 samples it lies between the two largest, so "
        "it is resolved no better than the sample maximum; the exceedance curves show how far the tail is.",
        "",
        "![exceedance](exceedance.png)",
        "",
    ]
    diagram = percentile_torque_diagram(result)
    if diagram is not None:
        lines += _torque_lines(diagram)
    elif not study.options.section_torques:
        lines += [
            "Section torques were not recorded (`--section-torques` adds them and their torque diagram).",
            "",
        ]
    if study.variations:
        lines += [
            "## Which inputs drive the peaks (Spearman rank correlation)",
            "",
            "![sensitivity](sensitivity.png)",
            "",
        ]
    if result.failed:
        lines += [f"## Failed samples ({len(result.failed)})", ""]
        lines += [f"* sample {f['index']}: {f['error']}" for f in data["failed"]]
        lines.append("")
    lines += [
        "Every output's statistics and the worst sample's inputs are in `summary.json`; every sample in "
        "`samples.csv` (peaks in SI units).",
        "",
    ]
    return "\n".join(lines)


def write_dispersion(result: DispersionResult, out_dir: str | Path) -> Path:
    """Write every file of the study into its folder `out_dir` (report.md, summary.json, samples.csv and
    figures), atomically, the batches :func:`response.study.study_parts.open_store` saved there kept.

    Parameters
    ----------
    result : DispersionResult
    out_dir : str or Path

    Returns
    -------
    Path
    """
    require(result, DispersionResult, "result", "run_dispersion's or run_study's result")
    out_dir = Path(out_dir)
    units = result.study.units
    with atomic_folder(out_dir, keep=KEPT) as tmp:
        data = summary(result, units)
        write_samples_csv(result, units, tmp / "samples.csv")
        (tmp / "summary.json").write_text(json.dumps(data, indent=2) + "\n")
        if result.outputs(result.study.assumptions[0]) or any(
            result.outputs(a) for a in result.study.assumptions
        ):
            plot_exceedance(result, list(KEY_OUTPUTS), units, tmp / "exceedance.png")
        if result.study.variations and data["sensitivity_spearman"]:
            correlations = {
                o: {a: list(v[o].values()) for a, v in data["sensitivity_spearman"].items()}
                for o in KEY_OUTPUTS
            }
            plot_sensitivity(
                correlations, [v.label for v in result.study.variations], tmp / "sensitivity.png"
            )
        diagram = percentile_torque_diagram(result)
        if diagram is not None:
            plot_torque_diagram(
                [diagram],
                tmp / "torque_diagram.png",
                title=f"{result.study.case_name}: dispersion torque diagram",
            )
        (tmp / "report.md").write_text(report_markdown(result, data))
        (tmp / MARKER).write_text("created by lvtorsion dispersion\n")
    return out_dir
