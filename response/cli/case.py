"""``lvtorsion case``: the parsed case with units and derived quantities."""

from __future__ import annotations

from modal_model import load_case

from ..report import case_report
from . import options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Prints what lvtorsion reads from a case file (docs/CASE_FILE.md), in SI, and what "
        "follows "
        "from it: the propellant's mass and polar inertia, the vehicle's roll inertia J without and with the "
        "propellant, the stations, the slices' shares, the damping, the reduction."
    )
    options.add_case(p)
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the text")
    p.set_defaults(run=run)


def run(args) -> int:
    data = case_report.case_summary(load_case(args.case))
    print(case_report.to_json(data) if args.json else case_report.to_text(data))
    return 0
