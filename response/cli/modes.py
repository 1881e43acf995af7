"""``lvtorsion modes``: a figure of the system's mode shapes."""

from __future__ import annotations

from ..files import atomic_path
from ..report import system_report
from . import options
from .system import add_system_options, answer_of


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "System mode shapes like the report's figures 19-24; for a law that damps itself (prony) "
        "the damped modes at the phase of their largest vehicle rotation, with natural frequency and "
        "damping."
    )
    add_system_options(p)
    p.set_defaults(count=6)
    options.add_figure(p, required=True, what="the figure")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..report.plots import plot_system_modes  # matplotlib only for the commands that draw

    options.check_figure(args.output)
    answer = answer_of(args)
    modes = system_report.mode_shapes(answer)
    with atomic_path(args.output, "-o") as tmp:
        plot_system_modes(modes, tmp, count=args.count, title=system_report.title(answer))
    print(f"wrote {args.output}")
    return 0
