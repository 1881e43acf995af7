"""``lvtorsion fmu``: an FMU of one propellant law's model (FMI 2.0 or 3.0, pythonfmu or native)."""

from __future__ import annotations

from fmu_build.builder import build_fmu, check_request, fmu_file_name
from modal_model.models import statespace

from ..compare import Settings
from . import options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "FMU of the case's state-space model for one propellant law (reduced unless --reduce "
        "none): exact steps for any communication step, units in the modelDescription, the case's ports, "
        "and a description saying what produced it. pythonfmu (co-simulation; the importing side needs a "
        "Python with numpy) or native C (Model Exchange and co-simulation, first-order-hold inputs, "
        "directional derivatives, FMI 2.0 or 3.0); see docs/FMU.md."
    )
    options.add_case(p)
    options.add_assumption(p, required=True)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE.fmu",
        help="default: lvtorsion_<case>_<assumption>[_<settings>].fmu here, a tag per setting that changes "
        "the answer",
    )
    options.add_backend(p, "the FMU's run time")
    options.add_fmi_version(p)
    options.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


def run(args) -> int:
    check_request(args.backend, args.fmi_version)  # before any work
    case = options.load(args, [args.assumption])
    model = statespace(case, args.assumption, options.model_options(args))
    target = args.output or fmu_file_name(model)
    run = case.chug
    default = Settings()
    path = build_fmu(
        model,
        target,
        backend=args.backend,
        experiment=(run.get("duration", default.duration), run.get("step", default.step)),
        fmi_version=args.fmi_version,
    )
    interfaces = "Model Exchange and Co-Simulation" if args.backend == "native" else "Co-Simulation"
    print(
        f"wrote {path} (FMI {args.fmi_version}.0 {interfaces}, {args.backend} backend, {model.nstates} "
        "states)"
    )
    return 0
