"""``lvtorsion dispersion``: a Monte Carlo study of the chug response on Dask."""

from __future__ import annotations

import sys

from modal_model import InputError

from ..progress import Progress
from ..study.dispersion import (
    DEFAULT_CHECK,
    DEFAULT_TOLERANCE,
    batches,
    check_engine,
    make_study,
    run_study,
    statistics,
)
from ..study.dispersion_report import write_dispersion
from ..study.study_parts import open_store
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Samples the fields given by --vary (and the case file's [dispersion] table), runs the "
        "chug transient of every sample and propellant law, and writes samples.csv, summary.json (mean, sd, "
        "P50, P95, P99, P99.87, max and the worst sample of every output), exceedance.png, sensitivity.png "
        "and report.md into --out. Fields are dotted case-file paths (propellant.shear_modulus, "
        "propellant.viscoelastic.storage_coefficient, propellant.temperature, damping.vehicle_ratio, "
        "chug.frequency, chug.amplitude, ...) or vehicle.stiffness_scale, a factor on every vehicle spring; "
        "distributions normal(MEAN, SD), uniform(LOW, HIGH), lognormal(MEDIAN, FACTOR), with units as in "
        "case files. The same seed gives the same samples on any engine."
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
    p.add_argument(
        "--exact",
        action="store_true",
        help="every sample on the exact route (its full model); default: the reduced route, every law's "
        "model reduced per sample by rational Krylov, its error measured by --check",
    )
    p.add_argument(
        "--check",
        type=int,
        default=None,
        metavar="K",
        help=f"samples also run on the exact route, spread over the study (default {DEFAULT_CHECK}); their "
        "largest relative peak difference per output goes into summary.json and report.md",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=None,
        metavar="TOL",
        help=f"the largest relative peak difference --check allows (default {DEFAULT_TOLERANCE:g}); above "
        "it the study says so and exits with status 1",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the study saved in --out (killed or interrupted): the same case, seed, fields, "
        "samples and options, checked; its saved batches are not run again",
    )
    options.add_chug(p)
    modeling.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


#: Options of the state-space commands a study does not take: its route decides the reduction.
_ROUTED = ("reduce", "states", "reduce_method", "reduce_bandwidth")


def run(args) -> int:
    """Refuse every option that would not act, before any work; then the study, saved batch by batch, and its
    files. Long because of the refusals, each a line of its own."""
    case = modeling.load(args, args.assumption)
    check_engine(args.scheduler, args.workers)  # before any work
    for name in _ROUTED:
        if getattr(args, name) is not None:
            options.refuse(
                "--" + name.replace("_", "-"),
                "a study reduces each sample by its own route (the default, measured by --check) or not at "
                "all (--exact)",
            )
    if args.exact and args.check:
        options.refuse(
            "--check", "compares the reduced route with the exact one; --exact runs only the latter"
        )
    if args.tolerance is not None and (args.exact or args.check == 0):
        options.refuse(
            "--tolerance", "bounds the --check samples' difference; with none checked it does nothing"
        )
    out = args.out or f"out/{case.name}-dispersion"
    study = make_study(
        case,
        args.vary,
        samples=args.samples,
        seed=args.seed,
        assumptions=args.assumption,
        options=modeling.model_options(args),
        overrides=options.chug_options(args),
        route="exact" if args.exact else "reduced",
        check=args.check,
        tolerance=DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance,
    )
    count = len(batches(study.samples))
    store = open_store(out, study.fingerprint(), count, resume=args.resume, force=args.force)
    progress = Progress(study.samples, f"dispersion {case.name}", unit="samples")
    try:
        result = run_study(
            study,
            args.scheduler,
            args.workers,
            on_done=lambda n, saved: progress.skip(n) if saved else progress.advance(n),
            store=store,
        )
    except KeyboardInterrupt:
        progress.close()
        saved = len(store.saved())
        print(
            f"lvtorsion: interrupted: {saved} of {count} batches saved in {out}; continue with --resume",
            file=sys.stderr,
        )
        return 130
    progress.close()
    if len(result.failed) == study.samples:
        raise InputError("--vary", f"every sample failed; the first: {result.failed[0].error}")
    write_dispersion(result, out)
    ran = result.ran and result.seconds > 0
    rate = f"{result.ran / result.seconds:.2f}/s" if ran else "nothing left to run"
    resumed = f" ({result.resumed} samples read back)" if result.resumed else ""
    lines = [
        f"{study.samples} samples of {case.name} on {result.engine}{resumed}: {result.seconds:.1f} s "
        f"({rate})" + (f", {len(result.failed)} failed (see report.md)" if result.failed else ""),
        "P99.87 / max of the worst slice's bond shear stress [Pa]:",
    ]
    for assumption in study.assumptions:
        stats = statistics(result.values(assumption, "propellant_interface_shear_stress"))
        if stats:
            lines.append(f"  {assumption:12s} {stats['p99_87']:10.4g} / {stats['max']:.4g}")
    check = result.check()
    if check is not None and check.worst is not None:
        lines.append(
            f"reduced route vs exact on {len(check.samples)} samples: largest relative peak difference "
            f"{check.worst[0]:.2g} ({check.worst[2]} {check.worst[3]}, sample {check.worst[1]}; tolerance "
            f"{check.tolerance:g})"
        )
    lines.append(f"wrote {out}/ (report.md, summary.json, samples.csv, exceedance.png, sensitivity.png)")
    print("\n".join(lines))
    if check is not None and not check.within:
        print(
            f"lvtorsion: the reduced route's error {check.worst[0]:.2g} is above --tolerance "
            f"{check.tolerance:g}: rerun with --exact, or a larger --tolerance if that is good enough",
            file=sys.stderr,
        )
        return 1
    return 0
