"""The ``lvtorsion`` command line: one module per command, the shared options in :mod:`.options`.

Exit codes: 0 success, 2 bad input (one line on stderr naming the option or case-file field), 3 a tool
the command needs is missing or failed (a C compiler), 1 an internal failure.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

from modal_model import InputError, tool_version
from modal_model.errors import ToolchainError

from . import bode, case, compare, dispersion, fmu, modes, options, propellant, statespace, system

#: The commands, in the order ``--help`` lists them; each module has register() and run().
COMMANDS = (case, propellant, system, modes, statespace, bode, fmu, compare, dispersion)


def build_parser() -> options.Parser:
    parser = options.Parser(
        prog="lvtorsion",
        description="Launch-vehicle torsion with a solid-propellant upper stage flexible in shear.",
    )
    parser.add_argument("--version", action="version", version=f"lvtorsion {tool_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=options.Parser)
    for command in COMMANDS:
        command.register(sub)
    return parser


def _flag(field: str, argv: Sequence[str]) -> str:
    """The option a library field was set by, where the user gave that option; else the field itself (a
    case-file key, which the case file set)."""
    flag = options.FLAGS.get(field)
    if flag is not None and (
        flag in argv or any(a.startswith(flag + "=") for a in argv) or field == "output"
    ):
        return flag
    return field


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lvtorsion`` console script."""
    from ..run import FmuRunError
    from ..threads import limit_native_threads

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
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
