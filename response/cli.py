"""The ``lvtorsion`` command line.

Exit codes: 0 success, 2 bad input (one line on stderr naming the field), 1 internal failure.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from modal_model import BOUNDARIES, InputError, load_case, shear_modes
from modal_model.asymptotic import asymptotic_shear_modes
from modal_model.viscoelastic import viscoelastic_frequency

from .propellant_report import PropellantModes, to_json, to_table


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
    print(to_json(result) if args.json else to_table(result))
    return 0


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
