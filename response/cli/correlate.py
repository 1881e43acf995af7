"""``lvtorsion correlate``: measured FRFs against the model (modes identified, paired by MAC, errors)."""

from __future__ import annotations

import json
import sys

import numpy as np

from ..correlation import correlate, model_frf
from ..files import atomic_path
from ..measured import read_measured
from ..tables import check_table_path, table_text
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Measured FRFs (CSV or UFF 58, per unit torque at the case's input station; docs/TEST_DATA.md) "
        "against the model: the measured modes identified (global pole-residue least squares over every "
        "channel, the band's modes plus one), paired with the model's by MAC over the measured stations, "
        "with their frequency and damping errors."
    )
    options.add_case(p)
    options.add_assumption(p, required=False, default="prony")
    options.add_measured(p, "the band to identify in")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("-o", "--output", metavar="FILE", help="write the pairs' table (.csv or .md), SI and Hz")
    p.add_argument(
        "--figure", metavar="FILE.png", help="the MAC matrix and each channel's measured FRF over the model's"
    )
    modeling.add_case_options(p)
    p.set_defaults(run=run)


def run(args) -> int:
    options.check_figure(args.figure, "--figure")
    check_table_path(args.output)
    case = modeling.load(args, [args.assumption])
    measured = read_measured(args.measured)
    result = correlate(case, args.assumption, measured, args.band)
    identified = result.identified
    pairs = [
        {
            "measured_hz": float(identified.frequency_hz[i]),
            "model_hz": float(result.model_frequency_hz[j]),
            "frequency_error": e_f,
            "measured_damping_ratio": float(identified.damping_ratio[i]),
            "model_damping_ratio": float(result.model_damping_ratio[j]),
            "damping_error": e_z,
            "mac": value,
        }
        for i, j, value, e_f, e_z in result.pairs
    ]
    if args.output is not None:
        with atomic_path(args.output, "--output") as tmp:
            tmp.write_text(table_text(pairs, args.output))
    if args.json:
        data = {
            "case": case.name,
            "assumption": args.assumption,
            "measured": measured.record(),
            "band_hz": list(identified.band_hz),
            "identification": {"method": identified.method, "modes": identified.frequency_hz.size,
                               "fit_error": identified.fit_error},
            "model": result.model,
            "pairs": pairs,
            "mac": np.round(result.mac, 6).tolist(),
        }  # fmt: skip
        print(json.dumps(data, indent=2))
    else:
        low, high = identified.band_hz
        law = case.laws()[args.assumption]
        print(
            f"lvtorsion correlate {case.name} ({law.text()}; {case.damping.text(law)}): {measured.source} "
            f"({len(measured.channels)} channels, {low:g}-{high:g} Hz)"
        )
        header = ("test [Hz]", "model [Hz]", "error", "test ζ", "model ζ", "Δζ", "MAC")
        print(" ".join(f"{h:>{w}}" for h, w in zip(header, (10, 10, 9, 8, 8, 9, 7), strict=True)))
        for p in pairs:
            print(
                f"{p['measured_hz']:10.3f} {p['model_hz']:10.3f} {p['frequency_error']:+9.2e} "
                f"{p['measured_damping_ratio']:8.4f} {p['model_damping_ratio']:8.4f} "
                f"{p['damping_error']:+9.2e} {p['mac']:7.4f}"
            )
        print(
            f"identified: {identified.method}; {identified.frequency_hz.size} modes (the band's and one "
            f"above it), fit error {identified.fit_error:.1e}"
        )
        for note in measured.notes:
            print(f"note: {note}", file=sys.stderr)
    if args.figure is not None:
        from ..report.plots import plot_correlation

        path = plot_correlation(result, measured, model_frf(case, args.assumption, measured), args.figure)
        if not args.json:
            print(f"wrote {path}")
    if args.output is not None and not args.json:
        print(f"wrote {args.output}")
    return 0
