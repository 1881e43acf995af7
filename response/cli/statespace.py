"""``lvtorsion statespace``: the continuous-time state-space model (A, B, C, D), its size and poles."""

from __future__ import annotations

import numpy as np

from modal_model.models import torsion_model

from ..files import atomic_path
from ..report import statespace_report
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "State-space model of the coupled system for one propellant law, SI units, with the "
        "case's damping unless --undamped, reduced by balanced truncation (the rigid roll exact) to the "
        "case's tolerance unless --reduce none."
    )
    options.add_case(p)
    options.add_assumption(p, required=True)
    p.add_argument(
        "--npz", metavar="FILE", help="write A, B, C, D, names and units (numpy.load(allow_pickle=False))"
    )
    p.add_argument("--mat", metavar="FILE", help="write the same arrays as a MATLAB .mat file")
    p.add_argument(
        "--json", action="store_true", help="print a JSON summary (sizes, poles, what produced it)"
    )
    options.add_tunable(p, "--npz writes A0 and A_p")
    modeling.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


def run(args) -> int:
    if args.tunable is not None:
        return run_tunable(args)
    case = modeling.load(args, [args.assumption])
    model = torsion_model(case, args.assumption, modeling.model_options(args))
    arrays = model.arrays()
    if args.npz:
        with atomic_path(args.npz, "--npz") as tmp:
            with open(tmp, "wb") as handle:
                np.savez(handle, **arrays)
    if args.mat:
        from scipy import io

        with atomic_path(args.mat, "--mat") as tmp:
            io.savemat(tmp, {k: (v.tolist() if v.dtype.kind == "U" else v) for k, v in arrays.items()})
    summary = statespace_report.summary(case, model)
    print(statespace_report.to_json(summary) if args.json else statespace_report.to_text(summary))
    return 0


def run_tunable(args) -> int:
    """The parametric model (:mod:`modal_model.statespace.parametric`): its size, its measured error, and
    with --npz its matrices (:meth:`~modal_model.statespace.parametric.TunableStateSpace.arrays`)."""
    import json

    from modal_model.statespace.parametric import CHECK_BAND_HZ
    from modal_model.tunable import parametric_model

    options.refuse_with_tunable(args, ("--mat",))
    ranges = options.tunable_ranges(args.tunable)
    case = modeling.load(args, [args.assumption])
    model = parametric_model(case, args.assumption, ranges, options=modeling.model_options(args))
    if args.npz:
        with atomic_path(args.npz, "--npz") as tmp:
            with open(tmp, "wb") as handle:
                np.savez(handle, **model.tunable.arrays())
    data = {"case": case.name, "assumption": args.assumption} | model.record()
    low_hz, high_hz = CHECK_BAND_HZ
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        box = ", ".join(f"{p.name} {p.shown(p.low)}..{p.shown(p.high)}" for p in model.parameters)
        print(
            f"{case.name}, {args.assumption}: one model of {model.states} states over {box} (A and C affine "
            f"in each); largest error at {len(model.held_out)} held-out points {model.errors.max():.2e} of "
            f"each output's peak ({low_hz:g}-{high_hz:g} Hz, against the full model built at each)"
        )
    return 0
