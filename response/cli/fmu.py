"""``lvtorsion fmu``: an FMU of one propellant law's model (FMI 2.0 or 3.0, pythonfmu or native)."""

from __future__ import annotations

import json

from fmu_build.builder import build_fmu, check_request, fmu_file_name, read_provenance
from modal_model.models import statespace

from ..compare import Settings
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "FMU of the case's state-space model for one propellant law (reduced unless --reduce "
        "none): exact steps for any communication step, units in the modelDescription, the case's ports, "
        "and a description saying what produced it. pythonfmu (co-simulation; the importing side needs a "
        "Python with numpy) or native C (Model Exchange and co-simulation, first-order-hold inputs, "
        "directional derivatives, FMI 2.0 or 3.0); see docs/FMU.md."
    )
    p.add_argument(
        "case", metavar="CASE", nargs="?", help="built-in case name (e.g. atlas-fire) or path to a TOML file"
    )
    options.add_assumption(p, required=False)
    p.add_argument(
        "--info",
        metavar="FILE.fmu",
        help="print what produced an lvtorsion FMU (its resources' provenance) instead of building one",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE.fmu",
        help="default: lvtorsion_<case>_<assumption>[_<settings>].fmu here, a tag per setting that changes "
        "the answer",
    )
    options.add_backend(p, "the FMU's run time")
    options.add_fmi_version(p)
    modeling.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


def run(args) -> int:
    if args.info is not None:
        return _info(args)
    if args.case is None or args.assumption is None:
        options.refuse("--assumption" if args.case else "case", "building an FMU needs CASE and --assumption")
    check_request(args.backend, args.fmi_version)  # before any work
    case = modeling.load(args, [args.assumption])
    model = statespace(case, args.assumption, modeling.model_options(args))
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


def _info(args) -> int:
    """``--info FILE.fmu``: the FMU's one-sentence description and its full provenance, as JSON."""
    if args.case is not None or args.assumption is not None:
        options.refuse("--info", "reads an FMU: give no CASE or --assumption with it")
    from fmpy import read_model_description

    record = read_provenance(args.info)
    description = read_model_description(args.info)
    print(description.description)
    print(json.dumps(record, indent=2, sort_keys=True))
    return 0
