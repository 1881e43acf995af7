"""``lvtorsion bode``: one output per unit input torque, every propellant law overlaid."""

from __future__ import annotations

import json

from modal_model.models import torsion_model

from ..files import atomic_path
from ..frequency import default_band, frequency_range, frequency_response
from ..report import statespace_report
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Magnitude and phase of one output per unit input torque for every propellant law the "
        "case "
        "has data for (or those --assumption names), from the models every command builds (reduced unless "
        "--reduce none)."
    )
    options.add_case(p)
    p.add_argument(
        "--signal",
        default="attach_accel",
        help="output signal, e.g. propellant_twist_36 (default attach_accel; `lvtorsion statespace CASE "
        "--assumption rigid` lists them)",
    )
    p.add_argument("--input", default=None, help="input signal: the case's default torque, or a port input")
    options.add_assumption(p, required=False, repeat=True)
    options.add_frequency_band(p)
    options.add_figure(p, what="the Bode figure")
    p.add_argument("--csv", metavar="FILE", help="write frequency, magnitude and phase per law")
    modeling.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


def run(args) -> int:
    from ..report.plots import plot_bode

    options.check_figure(args.output)
    case = modeling.load(args, args.assumption)
    chosen = args.assumption or case.assumptions()
    model_options = modeling.model_options(args)
    given = None if args.frequency_range is None else frequency_range(*args.frequency_range, args.points)
    models = {a: torsion_model(case, a, model_options) for a in chosen}
    band = default_band(models, points=args.points) if given is None else given
    fr = frequency_response(models, args.signal, band, args.input)
    if args.csv:
        provenance = [f"lvtorsion bode {case.name}: {fr.output} per unit {fr.input}"] + [
            f"{a}: {json.dumps(m.record(), sort_keys=True, default=str)}" for a, m in models.items()
        ]
        with atomic_path(args.csv, "--csv") as tmp:
            statespace_report.write_response_csv(fr, tmp, provenance)
        print(f"wrote {args.csv}")
    if args.output:
        with atomic_path(args.output, "-o") as tmp:
            plot_bode(fr, tmp, title=case.title)
        print(f"wrote {args.output}")
    if not (args.csv or args.output):
        print(statespace_report.response_peaks(fr))
    return 0
