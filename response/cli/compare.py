"""``lvtorsion compare``: the main job, the chug response compared across propellant laws."""

from __future__ import annotations

import argparse

from modal_model import InputError

from ..compare import Settings, run_comparison
from ..report.comparison import check_output_dir, summary, write_comparison
from ..signals import Chirp, Chug, SineDwell, read_trace
from . import modeling, options


def register(p) -> None:
    """The command's description and options on its parser `p` (its one-line help: ``COMMANDS``)."""
    p.description = (
        "Runs one FMU per propellant law on the booster-chug torque (or a sine dwell, a chirp, a "
        "measured CSV trace), sweeps the chug frequency and writes report.md, summary.json, a CSV of every "
        "time history and figures into --out, each saying what produced it. Values may carry units ('40 Hz', "
        "'10 kN*m'); bare numbers are in the unit shown. Defaults come from the case file's [chug] section."
    )
    options.add_case(p, default="atlas-fire")
    options.add_out(p, "out/CASE")
    options.add_chug(p)
    kind = p.add_mutually_exclusive_group()
    kind.add_argument(
        "--input-csv",
        metavar="FILE",
        help="measured torque: CSV with header 'time [s], torque [N*m]' (any units of those dimensions), "
        "linearly interpolated between its samples, zero before the first and after the last (a trace "
        "that does not end at zero steps to zero there), held over each --step",
    )
    kind.add_argument("--sine", action="store_true", help="a sine dwell at the chug frequency and amplitude")
    kind.add_argument(
        "--chirp",
        nargs=2,
        metavar=("F0", "F1"),
        help="a chirp from F0 to F1 over the run (Hz, rad/s or rpm with units; bare numbers Hz)",
    )
    p.add_argument("--chirp-log", action="store_true", help="logarithmic instead of linear chirp")
    p.add_argument(
        "--sweep",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="each output's worst case over the chug frequency: an even grid plus the transient refined "
        "around every resonance (default on)",
    )
    p.add_argument(
        "--sweep-points",
        type=options.positive_int,
        default=60,
        help="the sweep's even grid (default 60; the refinement adds its own)",
    )
    p.add_argument(
        "--sweep-band",
        nargs=2,
        metavar=("F0", "F1"),
        help="sweep band (Hz, rad/s or rpm with units; bare numbers Hz; default: half the lowest to 1.15 "
        "times the sixth lightly damped system mode, ζ < 0.3)",
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help="also run control.forced_response of each FMU's model and the full (unreduced) model, and "
        "report "
        "both differences",
    )
    p.add_argument(
        "--temperature-sweep",
        nargs=3,
        metavar=("LOW", "HIGH", "N"),
        help="peak propellant twist and bond stress of the temperature-dependent law at N temperatures from "
        "LOW to HIGH, e.g. -40degC 60degC 11 (the case's WLF shift)",
    )
    options.add_backend(p, "which FMUs run")
    modeling.add_model_options(p, statespace=True)
    p.set_defaults(run=run)


def _signal(args, chug: Chug, run: dict):
    if args.chirp_log and not args.chirp:
        options.refuse("--chirp-log", "applies to --chirp only")
    if args.input_csv:
        return read_trace(args.input_csv)
    if args.sine:
        return SineDwell(chug.frequency, chug.amplitude, chug.onset)
    if args.chirp:
        f0, f1 = (options.quantity(v, "Hz", "--chirp", positive=True) for v in args.chirp)
        duration = run.get("duration", Settings().duration)
        return Chirp(f0, f1, duration, chug.amplitude, "log" if args.chirp_log else "linear")
    return chug


def run(args) -> int:
    if args.section_torques:
        options.refuse("--section-torques", "compare always has every section's torque (the torque diagram)")
    case = modeling.load(args)
    case.require_signals()
    out = check_output_dir(args.out or f"out/{case.name}", args.force)
    values = case.chug | options.chug_options(args)
    run = {k: values.pop(k) for k in ("duration", "step") if k in values}
    chug = Chug(**values)
    signal = _signal(args, chug, run)
    temperatures = None
    if args.temperature_sweep:
        low, high, count = args.temperature_sweep
        try:
            temperatures = (low, high, int(count))
        except ValueError:
            raise InputError("--temperature-sweep", f"N must be an integer; got {count!r}") from None
    if not args.sweep and (args.sweep_band or args.sweep_points != 60):
        options.refuse(
            "--sweep-band" if args.sweep_band else "--sweep-points",
            "applies with the sweep on (not --no-sweep)",
        )
    settings = Settings(
        sweep=args.sweep,
        verify=args.verify,
        sweep_points=args.sweep_points,
        sweep_band=args.sweep_band,
        temperature_sweep=temperatures,
        **run,
    )
    comparison = run_comparison(
        case, signal, settings, sweep_chug=chug, backend=args.backend, options=modeling.model_options(args)
    )
    write_comparison(comparison, out, force=args.force)
    print(_text(comparison, out))
    return 0


def _text(comparison, out) -> str:
    from modal_model.statespace.outputs import SUMMARY

    data = summary(comparison)
    names = list(data["assumptions"])
    described = data["input"]
    frequency = f"{described['frequency_hz']:g} Hz" if described.get("frequency_hz") else "measured/swept"
    lines = [
        f"lvtorsion compare {comparison.case.name}: input {described['kind']}, "
        f"{described.get('amplitude_n_m', 0):g} N·m, {frequency}",
        f"{'':52s}" + "".join(f"{n:>14s}" for n in names),
    ]
    for summary_key, label, unit in SUMMARY.values():
        lines.append(
            f"{('peak ' + label + ' [' + unit + ']')[:52]:52s}"
            + "".join(f"{data['assumptions'][n][summary_key]:>14.4g}" for n in names)
        )
    states = ", ".join(f"{n} {data['assumptions'][n]['model']['states']}" for n in names)
    lines.append(f"states per model: {states}")
    if comparison.verification is not None:
        v = comparison.verification
        lines.append(
            f"verification: FMU vs its state space {v['fmu_vs_statespace']:.2e}; reduced vs full model "
            f"{v['reduced_vs_full']:.2e} (largest relative difference)"
        )
    lines.append(
        f"wrote {out}/report.md, summary.json, time_histories.csv and figures "
        f"({comparison.timings['total_compute_s']:.1f} s compute)"
    )
    return "\n".join(lines)
