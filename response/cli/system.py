"""``lvtorsion system``: the coupled system's frequencies (undamped modes, or damped poles of a lossy law)."""

from __future__ import annotations

import sys

from modal_model.coupled.coupling import METHODS

from ..report import system_report
from . import modeling, options


def add_system_options(p) -> None:
    """Shared by ``system`` and ``modes``."""
    options.add_case(p)
    options.add_assumption(p, required=True)
    p.add_argument(
        "--method",
        choices=METHODS,
        default=None,
        help="primal: the direct solve (free-free basis: constraint eliminated by a null-space basis; "
        "default); lagrange: the report's multipliers with frequency shift (eqs 3-48..3-54, free-free "
        "basis); fe: radial FE propellant in the lumped vehicle, no modal truncation (elastic only)",
    )
    modeling.add_model_options(p, statespace=False)
    p.add_argument(
        "--stress-constraint",
        action="store_true",
        help="also impose the report's stress-continuity multiplier (not independent: pins the vehicle at "
        "the "
        "attachment; for comparison only)",
    )
    p.add_argument("--count", type=options.positive_int, default=12, help="system modes shown (default 12)")


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Coupled propellant-vehicle system modes (report ch. III-V) for one propellant law; a "
        "law "
        "that damps itself (prony) has damped poles: natural frequency and damping ratio."
    )
    add_system_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=run)


def answer_of(args):
    """The system answer a `system` or `modes` command's arguments ask for."""
    case = modeling.load(args, [args.assumption])
    return system_report.system_answer(
        case,
        args.assumption,
        modeling.model_options(args),
        method=args.method,
        stress_constraint=args.stress_constraint,
    )


def run(args) -> int:
    answer = answer_of(args)
    for warning in answer.warnings:
        print(f"lvtorsion: warning: {warning}", file=sys.stderr)
    print(system_report.render(answer, args.count, json_output=args.json))
    return 0
