"""``lvtorsion update``: case fields fitted to measured FRFs, the updated case file and its report."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from modal_model import InputError

from ..files import atomic_path
from ..measured import read_measured
from ..progress import Progress
from ..report.comparison import check_output_dir
from ..updating import SCALES, WEIGHTINGS, case_text, chug_effect, update
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Fits case fields to measured FRFs (CSV or UFF 58, per unit torque at the case's input station; "
        "docs/TEST_DATA.md) by least squares on log magnitude and phase (the FRFs smoothed first), then "
        "on the noise model's maximum-likelihood residual, the full modal model "
        "evaluated at every trial value. Prints each estimate with its standard deviation, the correlation "
        "matrix and what the data do not determine; writes the updated case file (the fitted values, their "
        "1σ and the data's name in comments) and report.md with the FRFs before and after and what the "
        "update did to the chug response."
    )
    options.add_case(p)
    options.add_assumption(p, required=False, default="prony")
    options.add_measured(p, "fit the data within this band")
    p.add_argument(
        "--fit", metavar="PATH[=LOW..HIGH]", action="append", required=True,
        help="a case field to fit (repeatable): any numeric field by the path dispersion uses "
        "(propellant.shear_modulus, damping.vehicle_ratio, 'vehicle.springs[2].stiffness', counted from 0) "
        f"or one of {', '.join(SCALES)}; bounds in units of the field (default: a decade either way, a "
        "temperature over the WLF data's range)",
    )  # fmt: skip
    p.add_argument(
        "--weighting", choices=WEIGHTINGS, default="peak",
        help="the data's noise model: peak (default), a level per channel, a fraction of its peak; relative, "
        "a fraction of each point's magnitude (an H1 estimate at constant coherence)",
    )  # fmt: skip
    p.add_argument(
        "-o", "--output", metavar="FILE.toml", default=None,
        help="the updated case file (default CASE-updated.toml in the current folder)",
    )  # fmt: skip
    p.add_argument(
        "--report", metavar="DIR", default=None,
        help="the folder of report.md and its figure (default: the updated case's name with -report)",
    )  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace an existing updated case file")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    modeling.add_case_options(p)
    p.set_defaults(run=run)


def _targets(args, case_name: str) -> tuple[Path, Path]:
    """The updated case's path and the report's folder, checked before any work."""
    output = Path(args.output or f"{case_name}-updated.toml")
    if output.suffix != ".toml":
        options.refuse("-o", f"the updated case is a .toml file; got {str(output)!r}")
    if output.exists() and not args.force:
        options.refuse("-o", f"{str(output)!r} exists (use --force to replace it)")
    report = Path(args.report) if args.report else output.with_name(f"{output.stem}-report")
    for flag, folder, force in (("-o", output.parent, True), ("--report", report, args.force)):
        try:
            check_output_dir(folder, force)  # a folder, writable, and for the report: ours or empty
        except InputError as exc:
            options.refuse(flag, exc.message)
    return output, report


def run(args) -> int:
    case = modeling.load(args, [args.assumption])
    output, report = _targets(args, case.name)
    measured = read_measured(args.measured)
    progress = Progress(200, f"update {case.name}")
    try:
        result = update(
            case, args.assumption, measured, args.fit, band_hz=args.band, weighting=args.weighting,
            on_evaluation=lambda n, cost: progress.advance(1, f"{n} model builds, cost {cost:.4g}"),
        )  # fmt: skip
    finally:
        progress.close()
    effect = chug_effect(result)
    from ..report.update_report import write_report

    # everything is computed: the report (its text made first), then the case file, whole or not at all
    text = case_text(result)
    path = write_report(result, effect, report, str(output))
    output.absolute().parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(output, "-o") as tmp:
        tmp.write_text(text, encoding="utf-8")
    if args.json:
        print(json.dumps(result.record() | {"updated_case": str(output), "report": str(path)}, indent=2))
        return 0
    law = case.laws()[args.assumption]
    low, high = result.band_hz
    print(
        f"lvtorsion update {case.name} ({law.text()}): {measured.source} ({len(measured.channels)} channels, "
        f"{result.measured.frequency_hz.size} frequencies, "
        f"{low:g}-{high:g} Hz; {args.weighting} weighting)"
    )
    width = max(len(p.path) for p in result.parameters)
    print(f"{'field':<{width}} {'initial':>14} {'updated':>14} {'1σ':>11} {'1σ/value':>9}  unit")
    for p, v, s in zip(result.parameters, result.values, result.std, strict=True):
        print(f"{p.path:<{width}} {p.initial:14.6g} {v:14.6g} {s:11.3g} {s / abs(v):9.2%}  {p.unit or '-'}")
    print("correlation:")
    for p, row in zip(result.parameters, result.correlation, strict=True):
        print(f"  {p.path:<{width}} " + " ".join(f"{c:+7.3f}" for c in row))
    print(
        f"cost {result.initial_cost:.4g} -> {result.cost:.4g}; {result.evaluations} model builds, "
        f"{result.seconds:.1f} s; identifiable: {'yes' if result.identifiable else 'no'}"
    )
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    for note in measured.notes:
        print(f"note: {note}", file=sys.stderr)
    print(f"wrote {output} and {path}")
    return 0
