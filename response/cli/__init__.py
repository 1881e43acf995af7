"""The ``lvtorsion`` command line: one module per command, the shared options in :mod:`.options`.

Exit codes: 0 success, 2 bad input (one line on stderr naming the option or case-file field), 3 a tool
the command needs is missing or failed (a C compiler), 1 an internal failure.

Only the command asked for is imported (its module registers its options and runs it): ``--help`` and
``--version`` load none of the physics, plotting or FMU libraries.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Sequence

from modal_model import tool_version

from .parser import Parser

#: The commands, in the order ``--help`` lists them, with their one-line help; the module of each name
#: has register(parser) and run(args).
COMMANDS = {
    "case": "the parsed case: every value in SI with units, the roll inertia J with and without propellant",
    "propellant": "shear modes of a case's propellant (or its Prony material)",
    "system": "system frequencies of propellant and vehicle coupled",
    "modes": "plot system mode shapes (propellant and vehicle)",
    "statespace": "continuous-time state-space torsion model (A, B, C, D)",
    "bode": "frequency response per unit input torque, the propellant laws overlaid",
    "fmu": "export the state-space model as an FMU (FMI 2.0 or 3.0)",
    "compare": "the main job: booster-chug response compared across propellant laws",
    "dispersion": "Monte Carlo study of the chug response (Dask): percentiles, worst case, sensitivities",
    "analog": "the propellant's equivalent mechanical model: residual inertia and one oscillator per mode",
    "nastran": "write the coupled model as a NASTRAN deck (SOL 103 modes, 111 frequency response, 112 chug)",
    "correlate": "measured FRFs against the model: modes identified and paired by MAC, their errors",
    "update": "fit case fields to measured FRFs: estimates, standard deviations, the updated case, report",
}


def build_parser(argv: Sequence[str] = ()) -> Parser:
    """The parser, with the options of the command `argv` names (the others listed by name only)."""
    parser = Parser(
        prog="lvtorsion",
        description="Launch-vehicle torsion with a solid-propellant upper stage flexible in shear.",
    )
    parser.add_argument("--version", action="version", version=f"lvtorsion {tool_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=Parser)
    chosen = next((a for a in argv if a in COMMANDS), None)
    for name, help in COMMANDS.items():
        p = sub.add_parser(name, help=help)
        if name == chosen:
            importlib.import_module(f".{name}", __name__).register(p)
    return parser


def _flag(field: str, argv: Sequence[str]) -> str:
    """The option a library field was set by, where the user gave that option; else the field itself (a
    case-file key, which the case file set)."""
    from .options import FLAGS

    flag = FLAGS.get(field)
    if flag is not None and (
        flag in argv or any(a.startswith(flag + "=") for a in argv) or field == "output"
    ):
        return flag
    return field


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lvtorsion`` console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(argv).parse_args(argv)
    from modal_model.errors import InputError, ToolchainError

    from ..run import FmuRunError
    from ..threads import limit_native_threads

    limit_native_threads()
    try:
        return args.run(args)
    except InputError as exc:
        print(f"lvtorsion: error: {_flag(exc.field, argv)}: {exc.message}", file=sys.stderr)
        return 2
    except ToolchainError as exc:
        print(f"lvtorsion: missing tool: {exc}", file=sys.stderr)
        return 3
    except FmuRunError as exc:  # an FMU stopped early: an internal failure, said in one line
        print(f"lvtorsion: FMU run failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("lvtorsion: interrupted (nothing half-written was left)", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `lvtorsion ... --json | head`: the reader left; end quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
