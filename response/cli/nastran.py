"""``lvtorsion nastran``: the coupled model written as a NASTRAN deck (SOL 103, 111 or 112)."""

from __future__ import annotations

import sys

from modal_model.coupled.system import COUPLING_MODELS

from ..files import atomic_path
from ..nastran_export import SOLUTIONS, nastran_deck
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Writes the coupled propellant-vehicle model as a NASTRAN bulk data deck a NASTRAN-family solver "
        "runs: the vehicle as grids, CONM2 and CELAS2, the propellant slices as their equivalent mechanical "
        "model (one roll-only grid per mode), a continuum or solid grain as its DMIG superelement. SI units."
    )
    options.add_case(p)
    options.add_assumption(p, required=True)
    p.add_argument("-o", "--output", metavar="DECK", required=True, help="the deck to write (.bdf)")
    p.add_argument(
        "--sol",
        type=int,
        choices=SOLUTIONS,
        default=103,
        help="103: modes (default); 111: modal frequency response to a unit torque at the input station; "
        "112: the chug transient",
    )
    p.add_argument(
        "--coupling-model", choices=COUPLING_MODELS, default=None, help="as in the case, else this"
    )
    p.add_argument(
        "--propellant-modes", type=options.positive_int, default=None, help="modes per slice or of the grain"
    )
    options.add_frequency_band(p, "SOL 111's band")
    options.add_chug(p)
    modeling.add_case_options(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from ..signals import Chug

    case = modeling.load(args, [args.assumption])
    given = options.chug_options(args)
    if args.sol != 112 and given:
        key = next(iter(given))
        options.refuse(
            "--chug-frequency" if key == "frequency" else f"--{key.replace('_', '-')}",
            "sets the chug of SOL 112 only",
        )
    for flag, given_here in (
        ("--frequency-range", args.frequency_range is not None),
        ("--points", args.points != 400),
    ):
        if args.sol != 111 and given_here:
            options.refuse(flag, "sets the band of SOL 111 only")
    values = case.chug | given
    run_keys = {k: values.pop(k) for k in ("duration", "step") if k in values}
    deck = nastran_deck(
        case,
        args.assumption,
        sol=args.sol,
        propellant_modes=args.propellant_modes,
        frequency_hz=args.frequency_range,
        points=args.points,
        chug=Chug(**values),
        **run_keys,
    )
    with atomic_path(args.output, "--output") as tmp:
        tmp.write_text(deck.text)
    print(
        f"wrote {args.output}: SOL {deck.sol}, {args.assumption}, {len(deck.grids)} station grids and "
        f"{len(deck.propellant_grids)} propellant grids (SI units)",
        file=sys.stderr,
    )
    return 0
