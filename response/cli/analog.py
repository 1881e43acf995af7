"""``lvtorsion analog``: the propellant's equivalent mechanical model (a GN&C simulation's table)."""

from __future__ import annotations

import json

import numpy as np

from modal_model.coupled.system import COUPLING_MODELS

from ..analog import analog_answer
from ..files import atomic_path
from ..tables import check_table_path, markdown_text, table_text
from . import modeling, options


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
    modeling.add_case_options(p)
    p.set_defaults(run=run)


def run(args) -> int:
    check_table_path(args.output)
    options.check_figure(args.figure, "--figure")
    case = modeling.load(args, [args.assumption])
    answer = analog_answer(case, args.assumption, propellant_modes=args.propellant_modes)
    if args.figure is not None and answer.multi_station:
        options.refuse("--figure", "draws the slices' analog; a continuum or solid grain has none")
    rows = answer.rows()
    if args.output is not None:
        with atomic_path(args.output, "--output") as tmp:
            tmp.write_text(table_text(rows, args.output))
    if args.figure is not None:
        from ..report.plots import plot_analog

        first = min(m.frequency_hz for s in answer.analog.slices() for m in s.oscillators[:1])
        plot_analog(answer, np.geomspace(0.05 * first, 4.0 * first, 600), args.figure)
    if args.json:
        print(json.dumps(answer.record(), indent=2))
    else:
        form = answer.record()["form"]
        print(
            markdown_text(
                rows, f"{answer.case.title}: equivalent mechanical model, {answer.assumption} ({form})"
            )
        )
    return 0
