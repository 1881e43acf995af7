"""``lvtorsion fmu``: an FMU of one propellant law's model (FMI 2.0 or 3.0, pythonfmu or native)."""

from __future__ import annotations

import json
import math

from fmu_build.builder import build_fmu, check_request, fmu_file_name, read_provenance
from modal_model.models import torsion_model
from modal_model.statespace.parametric import TunableParameter
from modal_model.tunable import KNOBS, parametric_model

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
    options.add_tunable(
        p,
        "each becomes an FMU parameter (fixed: set before initialization ends; a temperature in K, shown "
        "in degC) starting at the case's value (the temperature: or --temperature)",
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
    if args.tunable is not None:
        options.refuse_with_tunable(args)
        ranges = options.tunable_ranges(args.tunable)
    case = modeling.load(args, [args.assumption])
    if args.tunable is None:
        model = built = torsion_model(case, args.assumption, modeling.model_options(args))
        target = args.output or fmu_file_name(model)
    else:
        for name, (low, high) in ranges.items():  # before the work; what else is wrong, the model says
            start = KNOBS[name].start(case)
            probe = TunableParameter(name, "", KNOBS[name].unit, None, start, low, high, "linear")
            if low < high and not math.isnan(start) and not probe.admits(start):
                options.refuse(
                    "--temperature" if name == "temperature" else "--tunable",
                    f"the start value of {name}, the case's {probe.shown(start)}, lies outside its range "
                    f"{probe.shown(low)}..{probe.shown(high)}",
                )
        tuned = parametric_model(case, args.assumption, ranges, options=modeling.model_options(args))
        model = tuned.tunable
        built = model.model
        target = args.output or fmu_file_name(built).replace(".fmu", "_tunable.fmu")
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
        f"wrote {path} (FMI {args.fmi_version}.0 {interfaces}, {args.backend} backend, {built.nstates} "
        "states)"
    )
    if args.tunable is not None:
        for p in model.parameters:
            print(f"parameter {p.name}: start {p.shown(p.start)}, {p.shown(p.low)} to {p.shown(p.high)}")
        print(
            f"largest error at {len(tuned.held_out)} held-out points {tuned.errors.max():.2e} of each "
            "output's peak (2-300 Hz, against the full model built at each)"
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
