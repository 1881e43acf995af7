"""``lvtorsion propellant``: the propellant's shear modes, the grain's modes, or the Prony material."""

from __future__ import annotations

import sys

from modal_model import BOUNDARIES
from modal_model.coupled.system import COUPLING_MODELS

from ..files import atomic_path
from ..report import propellant_report
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Pure circumferential shear modes of the propellant (report ch. II, App. A-C) at the "
        "frequencies of a propellant law; with --assumption prony the causal material's terms, fit and loss "
        "factor; with --coupling-model continuum the grain's modes with its bonded face held."
    )
    options.add_case(p)
    p.add_argument(
        "--assumption",
        choices=("elastic", "viscoelastic", "prony"),
        default=None,
        help="elastic (G0, default), viscoelastic (eq 2-39), prony (the causal material)",
    )
    p.add_argument(
        "--model", choices=("elastic", "viscoelastic", "prony"), default=None, help="deprecated: --assumption"
    )
    p.add_argument(
        "--boundary", choices=BOUNDARIES, default=None, help="inner-outer faces (default free-free)"
    )
    p.add_argument(
        "--propellant-modes",
        type=options.positive_int,
        default=None,
        help="number of modes, rigid rotation included (default 9)",
    )
    p.add_argument("--modes", type=options.positive_int, default=None, help="deprecated: --propellant-modes")
    p.add_argument(
        "--method",
        choices=("exact", "asymptotic"),
        default=None,
        help="Bessel solution (default), or the Appendix C approximation (free-free only)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument(
        "--coupling-model",
        choices=COUPLING_MODELS,
        default=None,
        help="continuum: the grain's modes with its bonded face held (axisymmetric FE); solid: the same "
        "for the 3-D solid grain ([coupling.solid]), each mode's character labelled",
    )
    options.add_figure(p, what="prony: a figure of G', G'' and tan(delta)")
    modeling.add_case_options(p)
    p.set_defaults(run=run)


def _deprecated(args, old: str, new: str):
    value = getattr(args, old)
    if value is not None:
        if getattr(args, new) is not None:
            options.refuse(f"--{old}", f"is the old name of --{new.replace('_', '-')}: give one")
        print(f"lvtorsion: warning: --{old} is deprecated, use --{new.replace('_', '-')}", file=sys.stderr)
        setattr(args, new, value)


def run(args) -> int:
    _deprecated(args, "model", "assumption")
    _deprecated(args, "modes", "propellant_modes")
    assumption = args.assumption or "elastic"
    options.check_figure(args.output)
    case = modeling.load(args, [assumption])
    grain = case.system is not None and case.system.coupling_model != "slices"
    if assumption == "prony":
        for flag, value in (
            ("--boundary", args.boundary),
            ("--method", args.method),
            ("--propellant-modes", args.propellant_modes),
        ):
            if value is not None:
                options.refuse(flag, "does not apply to --assumption prony (the material's terms and fit)")
        report = propellant_report.prony_report(case)
        if args.output:
            from ..report.plots import plot_prony

            with atomic_path(args.output, "-o") as tmp:
                plot_prony(report, tmp)
        print(propellant_report.prony_json(report) if args.json else propellant_report.prony_table(report))
        if args.output and not args.json:
            print(f"wrote {args.output}")
        return 0
    if args.output:
        options.refuse("-o", "a figure is drawn for --assumption prony only (the Prony fit)")
    if grain:
        for flag, value in (("--boundary", args.boundary), ("--method", args.method)):
            if value is not None:
                model = case.system.coupling_model
                options.refuse(flag, f"does not apply to the grain's modes (--coupling-model {model})")
        result = propellant_report.grain_modes(case, assumption, args.propellant_modes or 24)
        print(
            propellant_report.grain_to_json(result) if args.json else propellant_report.grain_to_table(result)
        )
        return 0
    result = propellant_report.propellant_modes(
        case, assumption, args.propellant_modes or 9, args.boundary or "free-free", args.method or "exact"
    )
    print(propellant_report.to_json(result) if args.json else propellant_report.to_table(result))
    return 0
