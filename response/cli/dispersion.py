"""``lvtorsion dispersion``: a Monte Carlo study of the chug response on Dask."""

from __future__ import annotations

from modal_model import InputError

from ..dispersion import make_study, output_units, run_study, statistics
from ..dispersion_report import write_dispersion
from ..progress import Progress
from ..report import check_output_dir
from . import options


def register(sub) -> None:
    p = sub.add_parser(
        "dispersion",
        help="Monte Carlo study of the chug response (Dask): percentiles, worst case, sensitivities",
        description="Samples the fields given by --vary (and the case file's [dispersion] table), runs the "
        "chug transient of every sample and propellant law, and writes samples.csv, summary.json (mean, sd, "
        "P50, P95, P99, P99.87, max and the worst sample of every output), exceedance.png, sensitivity.png "
        "and report.md into --out. Fields are dotted case-file paths (propellant.shear_modulus, "
        "propellant.viscoelastic.storage_coefficient, propellant.temperature, damping.vehicle_ratio, "
        "chug.frequency, chug.amplitude, ...) or vehicle.stiffness_scale, a factor on every vehicle spring; "
        "distributions normal(MEAN, SD), uniform(LOW, HIGH), lognormal(MEDIAN, FACTOR), with units as in "
        "case files. The same seed gives the same samples on any engine.",
    )
    options.add_case(p)
    p.add_argument(
        "--samples",
        type=options.positive_int,
        default=None,
        help="N (default: [dispersion] samples, else 100)",
    )
    p.add_argument("--seed", type=int, default=None, help="S (default: [dispersion] seed, else 0)")
    options.add_out(p, "out/CASE-dispersion")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="FIELD=DIST(A, B)",
        help="e.g. 'propellant.shear_modulus=uniform(150 psi, 250 psi)'; repeatable; wins over [dispersion]",
    )
    options.add_assumption(p, required=False, repeat=True)
    p.add_argument(
        "--scheduler",
        default="local",
        metavar="ADDRESS|local|synchronous",
        help="local: an embedded Dask LocalCluster (default); synchronous: in this process; "
        "tcp://HOST:PORT: an "
        "existing Dask scheduler",
    )
    p.add_argument(
        "--workers",
        type=options.positive_int,
        default=None,
        help="worker processes of the local cluster (default: cores)",
    )
    options.add_chug(p)
    options.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


def run(args) -> int:
    case = options.load(args, args.assumption)
    if args.workers is not None and args.scheduler != "local":
        options.refuse(
            "--workers", "sets the embedded local cluster's size; the scheduler given has its own workers"
        )
    out = check_output_dir(args.out or f"out/{case.name}-dispersion", args.force)
    study = make_study(
        case,
        args.vary,
        samples=args.samples,
        seed=args.seed,
        assumptions=args.assumption,
        options=options.model_options(args),
        overrides=options.chug_options(args),
    )
    progress = Progress(study.samples, f"dispersion {case.name}")
    try:
        result = run_study(study, args.scheduler, args.workers, on_done=progress.advance)
    finally:
        progress.close()
    if len(result.failed) == study.samples:
        raise InputError("--vary", f"every sample failed; the first: {result.failed[0].error}")
    write_dispersion(result, output_units(case), out, force=args.force)
    rate = study.samples / result.seconds if result.seconds > 0 else float("nan")
    lines = [
        f"{study.samples} samples of {case.name} on {result.engine}: {result.seconds:.1f} s ({rate:.2f}/s)"
        + (f", {len(result.failed)} failed (see report.md)" if result.failed else ""),
        "P99.87 / max of the worst slice's bond shear stress [Pa]:",
    ]
    for assumption in study.assumptions:
        stats = statistics(result.values(assumption, "propellant_interface_shear_stress"))
        if stats:
            lines.append(f"  {assumption:12s} {stats['p99_87']:10.4g} / {stats['max']:.4g}")
    lines.append(f"wrote {out}/ (report.md, summary.json, samples.csv, exceedance.png, sensitivity.png)")
    print("\n".join(lines))
    return 0
