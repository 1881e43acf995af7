"""``lvtorsion analog``: the propellant's equivalent mechanical model (a GN&C simulation's table)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from modal_model.coupled.system import COUPLING_MODELS

from ..analog import analog_answer
from ..files import atomic_path
from . import modeling, options

TABLE_FORMATS = (".csv", ".md")


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "The propellant's equivalent mechanical model: per slice the residual inertia riding rigidly on its "
        "station and one torsional oscillator per fixed-interface shear mode (effective inertia, stiffness, "
        "damping; the Prony law's Maxwell branches). A continuum or solid grain couples several stations: "
        "its Craig-Bampton form instead. SI units."
    )
    options.add_case(p)
    options.add_assumption(p, required=False, default="elastic")
    p.add_argument(
        "--coupling-model",
        choices=COUPLING_MODELS,
        default=None,
        help="the grain as the case's [coupling] says, else this (continuum, solid: the multi-station form)",
    )
    p.add_argument(
        "--propellant-modes", type=options.positive_int, default=None, help="modes per slice (default 12)"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("-o", "--output", metavar="FILE", help="write the table (.csv or .md)")
    p.add_argument(
        "--figure",
        metavar="FILE.png",
        help="the analog's driving-point dynamic stiffness against the exact one",
    )
    modeling.add_temperature(p)
    p.set_defaults(run=run)


def run(args) -> int:
    if args.output is not None and Path(args.output).suffix.lower() not in TABLE_FORMATS:
        options.refuse(
            "--output", f"the table is written as {' or '.join(TABLE_FORMATS)}; got {args.output!r}"
        )
    options.check_figure(args.figure, "--figure")
    case = modeling.load(args, [args.assumption])
    answer = analog_answer(case, args.assumption, propellant_modes=args.propellant_modes)
    if args.figure is not None and answer.multi_station:
        options.refuse("--figure", "draws the slices' analog; a continuum or solid grain has none")
    rows = answer.rows()
    if args.output is not None:
        with atomic_path(args.output, "--output") as tmp:
            tmp.write_text(_csv(rows) if args.output.lower().endswith(".csv") else _markdown(rows))
    if args.figure is not None:
        from ..report.plots import plot_analog

        first = min(m.frequency_hz for s in answer.analog.slices() for m in s.oscillators[:1])
        plot_analog(answer, np.geomspace(0.05 * first, 4.0 * first, 600), args.figure)
    print(json.dumps(answer.record(), indent=2) if args.json else _markdown(rows, answer))
    return 0


def _csv(rows: list[dict]) -> str:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    out = io.StringIO()
    writer = csv.DictWriter(out, keys, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def _markdown(rows: list[dict], answer=None) -> str:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    lines = []
    if answer is not None:
        form = answer.record()["form"]
        lines += [f"{answer.case.title}: equivalent mechanical model, {answer.assumption} ({form})", ""]
    lines += ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        lines.append("| " + " | ".join(_cell(row.get(k, "")) for k in keys) + " |")
    return "\n".join(lines) + "\n"


def _cell(value) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
