"""The ``lvtorsion`` command line.

Exit codes: 0 success, 2 bad input (one line on stderr naming the field), 1 internal failure.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence

from modal_model import BOUNDARIES, InputError, load_case, shear_modes
from modal_model.asymptotic import asymptotic_shear_modes
from modal_model.coupling import (
    ASSUMPTIONS,
    DEFAULT_PROPELLANT_MODES,
    METHODS,
    StressConstraintWarning,
    couple,
)
from modal_model.viscoelastic import viscoelastic_frequency

from . import propellant_report, system_report
from .files import atomic_path
from .propellant_report import PropellantModes


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {value}")
    return value


def _cmd_propellant(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    solve = asymptotic_shear_modes if args.method == "asymptotic" else shear_modes
    modes = solve(case.propellant, args.modes, args.boundary)
    if args.model == "viscoelastic":
        if case.viscoelastic is None:
            raise InputError("model", f"case {case.name!r} has no [propellant.viscoelastic] section")
        omega = viscoelastic_frequency(modes.omega, case.propellant.shear_modulus, case.viscoelastic)
    else:
        omega = modes.omega
    result = PropellantModes(case, args.model, modes, omega)
    print(propellant_report.to_json(result) if args.json else propellant_report.to_table(result))
    return 0


def _system_modes(args: argparse.Namespace):
    case = load_case(args.case)
    system = case.require_system()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StressConstraintWarning)
        modes = couple(
            system,
            args.assumption,
            method=args.method,
            propellant_modes=args.propellant_modes,
            vehicle_modes_count=args.vehicle_modes,
            stress_constraint=args.stress_constraint,
        )
    for w in caught:
        print(f"lvtorsion: warning: {w.message}", file=sys.stderr)
    return case, modes


def _cmd_system(args: argparse.Namespace) -> int:
    case, modes = _system_modes(args)
    render = system_report.to_json if args.json else system_report.to_table
    print(render(case, modes, args.count))
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from .plots import plot_system_modes  # matplotlib only for the commands that draw

    case, modes = _system_modes(args)
    with atomic_path(args.output, "-o") as tmp:
        plot_system_modes(modes, tmp, count=args.count, title=f"{case.title}: {modes.assumption} propellant")
    print(f"wrote {args.output}")
    return 0


def _add_system_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", metavar="CASE", help="built-in case name (e.g. atlas-fire) or path to a TOML file")
    p.add_argument("--assumption", choices=ASSUMPTIONS, required=True, help="propellant assumption (ch. V)")
    p.add_argument(
        "--method",
        choices=METHODS,
        default="primal",
        help="primal: constraint eliminated by a null-space basis (default); lagrange: the report's "
        "multipliers with frequency shift (eqs 3-48..3-54); fe: radial FE propellant in the lumped vehicle, "
        "no modal truncation (elastic only)",
    )
    p.add_argument(
        "--propellant-modes",
        type=_positive_int,
        default=DEFAULT_PROPELLANT_MODES,
        help=f"free-free shear modes per propellant slice, rigid rotation included (default "
        f"{DEFAULT_PROPELLANT_MODES}: frequencies within 0.5 %% of the FE reference; the report used 9)",
    )
    p.add_argument(
        "--vehicle-modes",
        type=_positive_int,
        default=None,
        help="vehicle modes (default: all, which represents the lumped vehicle exactly; the report used 12)",
    )
    p.add_argument(
        "--stress-constraint",
        action="store_true",
        help="also impose the report's stress-continuity multiplier (not independent: pins the vehicle at "
        "the attachment; for comparison only)",
    )
    p.add_argument(
        "--count", type=_positive_int, default=12, help="number of system modes shown (default 12)"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lvtorsion",
        description="Launch-vehicle torsion with a solid-propellant upper stage flexible in shear.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "propellant",
        help="shear modes of a case's propellant cylinder",
        description="Pure circumferential shear modes of the propellant (report ch. II, App. A-C).",
    )
    p.add_argument("case", metavar="CASE", help="built-in case name (e.g. atlas-fire) or path to a TOML file")
    p.add_argument(
        "--boundary", choices=BOUNDARIES, default="free-free", help="inner-outer faces (default free-free)"
    )
    p.add_argument(
        "--modes", type=_positive_int, default=9, help="number of modes, rigid rotation included (default 9)"
    )
    p.add_argument(
        "--model",
        choices=("elastic", "viscoelastic"),
        default="elastic",
        help="frequencies at G0, or from the storage modulus via eq 2-39 (default elastic)",
    )
    p.add_argument(
        "--method",
        choices=("exact", "asymptotic"),
        default="exact",
        help="Bessel solution, or the Appendix C approximation (free-free only) (default exact)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=_cmd_propellant)

    p = sub.add_parser(
        "system",
        help="system frequencies of propellant and vehicle coupled",
        description="Coupled propellant-vehicle system modes (report ch. III-V), one propellant assumption.",
    )
    _add_system_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=_cmd_system)

    p = sub.add_parser(
        "modes",
        help="plot system mode shapes (propellant and vehicle)",
        description="System mode shapes like the report's figures 19-24, written to a PNG file.",
    )
    _add_system_options(p)
    p.set_defaults(count=6)
    p.add_argument("-o", "--output", required=True, metavar="FILE.png", help="output image")
    p.set_defaults(run=_cmd_modes)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lvtorsion`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except InputError as exc:
        print(f"lvtorsion: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
