"""The ``lvtorsion`` command line.

Exit codes: 0 success, 2 bad input (one line on stderr naming the field), 1 internal failure.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from collections.abc import Sequence

from modal_model import BOUNDARIES, InputError, load_case, shear_modes
from modal_model.asymptotic import asymptotic_shear_modes
from modal_model.coupling import (
    ASSUMPTIONS,
    BASES,
    DEFAULT_PROPELLANT_MODES,
    METHODS,
    StressConstraintWarning,
    couple,
)
from modal_model.statespace import RIGID_ROLL
from modal_model.system import COUPLING_MODELS
from modal_model.viscoelastic import viscoelastic_frequency

from . import propellant_report, statespace_report, system_report
from .files import atomic_path
from .propellant_report import PropellantModes


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {value}")
    return value


def _load_case(args: argparse.Namespace):
    """The case, at ``--temperature`` where given (the Prony terms shifted by its WLF constants), with the
    ``--input-port`` and ``--output-port`` ports added to its own."""
    case = (
        load_case(args.case)
        .with_coupling_model(getattr(args, "coupling_model", None))
        .with_ports(getattr(args, "input_port", None) or (), getattr(args, "output_port", None) or ())
    )
    temperature = getattr(args, "temperature", None)
    if temperature is not None:
        from modal_model.units import parse_temperature

        try:
            case = case.with_temperature(parse_temperature(temperature, "--temperature"))
        except InputError as exc:
            raise InputError("--temperature", exc.message) from None
    return case


def _cmd_propellant(args: argparse.Namespace) -> int:
    case = _load_case(args)
    if case.system is not None and case.system.coupling_model == "continuum" and args.model != "prony":
        print(_grain_modes(case, args))
        return 0
    if args.model == "prony":
        report = propellant_report.prony_report(case)
        if args.output:
            from .plots import plot_prony

            with atomic_path(args.output, "-o") as tmp:
                plot_prony(report, tmp)
        text = propellant_report.prony_table(report)
        print(json.dumps(propellant_report.prony_records(report), indent=2) if args.json else text)
        if args.output and not args.json:
            print(f"wrote {args.output}")
        return 0
    solve = asymptotic_shear_modes if args.method == "asymptotic" else shear_modes
    modes = solve(case.propellant, args.modes, args.boundary)
    if args.model == "viscoelastic":
        if case.viscoelastic is None:
            raise InputError("model", f"case {case.name!r} has no [propellant.viscoelastic] section")
        omega = viscoelastic_frequency(modes.omega, case.propellant.shear_modulus, case.viscoelastic)
    else:
        omega = modes.omega
    result = PropellantModes(case, args.model, modes, omega)
    print(propellant_report.to_json(result) if args.json else propellant_report.to_table(result))
    return 0


def _grain_modes(case, args: argparse.Namespace) -> str:
    from modal_model.grain import fixed_face_modes, grain_mesh, mode_labels

    fe = grain_mesh(case.system.grain(), breaks=case.system.grain_station_x())  # the coupled model's mesh
    omega, _ = fixed_face_modes(fe, args.modes)
    shown = omega
    if args.model == "viscoelastic":
        if case.viscoelastic is None:
            raise InputError("model", f"case {case.name!r} has no [propellant.viscoelastic] section")
        shown = viscoelastic_frequency(omega, case.propellant.shear_modulus, case.viscoelastic)
    labels = mode_labels(case.system.grain(), omega)
    result = propellant_report.GrainModes(case, args.model, omega, shown, labels, fe.n_dofs)
    return propellant_report.grain_to_json(result) if args.json else propellant_report.grain_to_table(result)


def _system_modes(args: argparse.Namespace):
    case = _load_case(args)
    system = case.require_system()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StressConstraintWarning)
        modes = couple(
            system,
            args.assumption,
            basis=args.basis or case.basis,
            method=args.method,
            propellant_modes=args.propellant_modes,
            vehicle_modes_count=args.vehicle_modes,
            stress_constraint=args.stress_constraint,
        )
    for w in caught:
        print(f"lvtorsion: warning: {w.message}", file=sys.stderr)
    return case, modes


def _cmd_system(args: argparse.Namespace) -> int:
    if args.assumption == "prony":  # a lossy material: complex poles, not real undamped modes
        case = _load_case(args)
        model = case.statespace("prony", undamped=True, **_model_options(args))
        render = system_report.poles_json if args.json else system_report.poles_table
        print(render(case, model, args.count))
        return 0
    case, modes = _system_modes(args)
    render = system_report.to_json if args.json else system_report.to_table
    print(render(case, modes, args.count))
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from .plots import plot_system_modes  # matplotlib only for the commands that draw

    case, modes = _system_modes(args)
    with atomic_path(args.output, "-o") as tmp:
        plot_system_modes(modes, tmp, count=args.count, title=f"{case.title}: {modes.assumption} propellant")
    print(f"wrote {args.output}")
    return 0


def _cmd_statespace(args: argparse.Namespace) -> int:
    import numpy as np

    case = _load_case(args)
    model = case.statespace(
        args.assumption,
        undamped=args.undamped,
        max_modes=args.modes,
        cutoff_hz=args.cutoff_hz,
        **_model_options(args),
    )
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


def _cmd_bode(args: argparse.Namespace) -> int:
    from .frequency import default_band, frequency_response
    from .plots import plot_bode

    case = _load_case(args)
    models = {
        a: case.statespace(a, undamped=args.undamped, **_model_options(args)) for a in case.assumptions()
    }
    fr = frequency_response(models, args.signal, default_band(models, points=args.points), args.input)
    if args.csv:
        with atomic_path(args.csv, "--csv") as tmp:
            statespace_report.write_response_csv(fr, tmp)
        print(f"wrote {args.csv}")
    if args.output:
        with atomic_path(args.output, "-o") as tmp:
            plot_bode(fr, tmp, title=f"{case.title}: {fr.output} per unit {fr.input}")
        print(f"wrote {args.output}")
    if not (args.csv or args.output):
        print(statespace_report.response_peaks(fr))
    return 0


def _cmd_fmu(args: argparse.Namespace) -> int:
    from fmu_build.builder import build_fmu
    from fmu_build.model_description import model_identifier

    from .compare import Settings
    from .signals import chug_settings

    case = _load_case(args)
    assumption = case.require_system().check_assumption(args.assumption)
    target = args.output or f"{model_identifier(case.name, assumption)}.fmu"
    model = case.statespace(
        assumption,
        undamped=args.undamped,
        max_modes=args.modes,
        cutoff_hz=args.cutoff_hz,
        **_model_options(args),
    )
    run = chug_settings(case.document)  # the case's chug run is the FMU's default experiment
    path = build_fmu(
        model,
        target,
        case_name=case.name,
        attach_station=case.system.attachments[0].station,
        backend=args.backend,
        experiment=(run.get("duration", Settings.duration), run.get("step", Settings.step)),
        fmi_version=args.fmi_version,
    )
    interfaces = "Model Exchange and Co-Simulation" if args.backend == "native" else "Co-Simulation"
    states = model.ss.nstates
    print(f"wrote {path} (FMI {args.fmi_version}.0 {interfaces}, {args.backend} backend, {states} states)")
    return 0


def _option_quantity(text: str | None, unit: str, field: str) -> float | None:
    """A command-line value with units ("40 Hz", "10 kN*m") or a bare number in `unit`."""
    from modal_model.units import parse_quantity

    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return parse_quantity(text, unit, field, positive=False)


def _chug_options(args: argparse.Namespace) -> dict:
    """The chug and run parameters given on the command line (SI)."""
    from .signals import CHUG_FIELDS

    values = {}
    for key, (unit, _) in CHUG_FIELDS.items():
        option = "chug_frequency" if key == "frequency" else key
        given = _option_quantity(
            getattr(args, option), unit or "dimensionless", f"--{option.replace('_', '-')}"
        )
        if given is not None:
            values[key] = given
    return values


def _chug_settings(case, args: argparse.Namespace) -> dict:
    """Chug and run parameters: command line, else the case file's [chug], else the built-in defaults."""
    from .signals import chug_settings

    return chug_settings(case.document) | _chug_options(args)


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import Settings, run_comparison
    from .report import check_output_dir, write_outputs
    from .signals import Chirp, Chug, SineDwell, read_trace

    case = _load_case(args)
    case.require_signals()
    out = check_output_dir(args.out or f"out/{case.name}", args.force)
    values = _chug_settings(case, args)
    run = {k: values.pop(k) for k in ("duration", "step") if k in values}
    chug = Chug(**values)
    if args.input_csv:
        signal = read_trace(args.input_csv)
    elif args.sine:
        signal = SineDwell(chug.frequency, chug.amplitude, chug.onset)
    elif args.chirp:
        f0 = _option_quantity(args.chirp[0], "Hz", "--chirp")
        f1 = _option_quantity(args.chirp[1], "Hz", "--chirp")
        signal = Chirp(
            f0,
            f1,
            run.get("duration", Settings.duration),
            chug.amplitude,
            "log" if args.chirp_log else "linear",
        )
    else:
        signal = chug
    band = None
    if args.sweep_band:
        band = tuple(_option_quantity(v, "Hz", "--sweep-band") for v in args.sweep_band)
    temperatures = None
    if args.temperature_sweep:
        from modal_model.units import parse_temperature

        low, high, count = args.temperature_sweep
        try:
            count = int(count)
        except ValueError:
            raise InputError("--temperature-sweep", f"N must be an integer; got {count!r}") from None
        temperatures = (
            parse_temperature(low, "--temperature-sweep"),
            parse_temperature(high, "--temperature-sweep"),
            count,
        )
    settings = Settings(
        sweep=args.sweep,
        verify=args.verify,
        sweep_points=args.sweep_points,
        sweep_band=band,
        temperature_sweep=temperatures,
        **run,
    )
    comparison = run_comparison(
        case, signal, settings, sweep_chug=chug, backend=args.backend, model_options=_model_options(args)
    )
    write_outputs(comparison, out, force=args.force)
    print(_compare_text(comparison, out))
    return 0


def _cmd_dispersion(args: argparse.Namespace) -> int:
    import copy
    import dataclasses

    from .dispersion import make_study, output_units, run_study, statistics
    from .dispersion_report import write_dispersion
    from .progress import Progress
    from .report import check_output_dir

    case = _load_case(args)
    if args.temperature is not None:  # each sample's case is built from the document: put it there
        document = copy.deepcopy(case.document)
        document["propellant"]["temperature"] = args.temperature
        case = dataclasses.replace(case, document=document)
    out = check_output_dir(args.out or f"out/{case.name}-dispersion", args.force)
    study = make_study(
        case,
        args.vary,
        samples=args.samples,
        seed=args.seed,
        assumptions=args.assumption,
        model_options=_model_options(args),
        overrides=_chug_options(args),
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


def _compare_text(comparison, out) -> str:
    from .compare import SUMMARY_QUANTITIES
    from .report import summary

    data = summary(comparison)
    names = list(data["assumptions"])
    lines = [
        f"lvtorsion compare {comparison.case.name}: input {data['input']['kind']}, "
        f"{data['input'].get('amplitude_n_m', 0):g} N*m, "
        + (
            f"{data['input']['frequency_hz']:g} Hz" if data["input"].get("frequency_hz") else "measured/swept"
        ),
        f"{'':42s}" + "".join(f"{n:>14s}" for n in names),
    ]
    for key in SUMMARY_QUANTITIES:
        lines.append(f"{key:42s}" + "".join(f"{data['assumptions'][n][key]:>14.4g}" for n in names))
    if comparison.verification is not None:
        lines.append(
            f"verification: max relative difference FMU vs state space {comparison.verification:.2e}"
        )
    lines.append(
        f"wrote {out}/report.md, summary.json, time_histories.csv and figures "
        f"({comparison.timings['total_compute_s']:.1f} s compute)"
    )
    return "\n".join(lines)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0; got {text!r}") from None
    if not value > 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0; got {text!r}")
    return value


def _model_options(args: argparse.Namespace) -> dict:
    """The model-building options shared by every command that builds a model (and --rigid-roll where the
    command builds a state-space model)."""
    options = {
        "basis": args.basis,
        "propellant_modes": args.propellant_modes,
        "vehicle_modes": args.vehicle_modes,
    }
    if getattr(args, "rigid_roll", None) is not None:
        options["rigid_roll"] = args.rigid_roll
    return options


def _add_rigid_roll_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rigid-roll",
        choices=RIGID_ROLL,
        default="keep",
        help="keep (default): the rigid-body roll in the model; exclude: the elastic part only, for a host "
        "that integrates the rigid roll itself (motions relative to the rigid roll, loads unchanged)",
    )


def _add_truncation_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--modes", type=_positive_int, default=None, help="keep only the lowest N system modes")
    p.add_argument(
        "--cutoff-hz",
        type=_positive_float,
        default=None,
        help="keep only modes up to this frequency (a Model Exchange host's ODE is then far less stiff)",
    )


def _add_port_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--input-port",
        action="append",
        metavar="NAME=STATION",
        help="one more torque input [N*m] at a station, e.g. roll_control_torque=19 (repeatable; added to "
        "the case file's [[ports.input]])",
    )
    p.add_argument(
        "--output-port",
        action="append",
        metavar="NAME=QUANTITY:STATION[,STATION]",
        help="one more output: angle, rate or accel at a station (gyro_rate=rate:19), or the twist between "
        "two (adapter_twist=twist:29,19 = angle(29) - angle(19)); repeatable, added to [[ports.output]]",
    )


def _add_model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--coupling-model",
        choices=COUPLING_MODELS,
        default=None,
        help="the grain as the report's independent slices, one per station, or as a continuum along its "
        "length bonded to the case between the stations (default: the case's [coupling] model, else slices)",
    )
    p.add_argument(
        "--basis",
        choices=BASES,
        default=None,
        help="propellant component modes: fixed-interface (Craig-Bampton with a residual vector, converged "
        "with few modes) or the report's free-free synthesis (default: the case's [coupling] basis, else "
        "fixed-interface)",
    )
    p.add_argument(
        "--propellant-modes",
        type=_positive_int,
        default=None,
        help="shear modes per propellant slice (default "
        + ", ".join(f"{n} {b}" for b, n in DEFAULT_PROPELLANT_MODES.items())
        + "; first 8 Atlas frequencies within 1e-5 and 0.5 %% of the FE reference; the report used 9 "
        "free-free)",
    )
    p.add_argument(
        "--vehicle-modes",
        type=_positive_int,
        default=None,
        help="vehicle modes (default: all, which represents the lumped vehicle exactly; the report used 12)",
    )
    _add_temperature_option(p)


def _add_temperature_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--temperature",
        metavar="T",
        help="propellant temperature, e.g. '-20 degC' (shifts the prony terms by the case's WLF constants; "
        "default: the case's [propellant] temperature)",
    )


def _add_system_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", metavar="CASE", help="built-in case name (e.g. atlas-fire) or path to a TOML file")
    p.add_argument(
        "--assumption",
        choices=ASSUMPTIONS,
        required=True,
        help="propellant assumption: elastic, viscoelastic (the report's quasi-elastic eq 2-39), prony "
        "(causal material; prints complex poles), rigid",
    )
    p.add_argument(
        "--method",
        choices=METHODS,
        default="primal",
        help="primal: the direct solve (free-free basis: constraint eliminated by a null-space basis; "
        "default); lagrange: the report's multipliers with frequency shift (eqs 3-48..3-54, free-free "
        "basis); fe: radial FE propellant in the lumped vehicle, no modal truncation (elastic only)",
    )
    _add_model_options(p)
    p.add_argument(
        "--stress-constraint",
        action="store_true",
        help="also impose the report's stress-continuity multiplier (not independent: pins the vehicle at "
        "the attachment; for comparison only)",
    )
    p.add_argument(
        "--count", type=_positive_int, default=12, help="number of system modes shown (default 12)"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lvtorsion",
        description="Launch-vehicle torsion with a solid-propellant upper stage flexible in shear.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "propellant",
        help="shear modes of a case's propellant cylinder",
        description="Pure circumferential shear modes of the propellant (report ch. II, App. A-C).",
    )
    p.add_argument("case", metavar="CASE", help="built-in case name (e.g. atlas-fire) or path to a TOML file")
    p.add_argument(
        "--boundary", choices=BOUNDARIES, default="free-free", help="inner-outer faces (default free-free)"
    )
    p.add_argument(
        "--modes", type=_positive_int, default=9, help="number of modes, rigid rotation included (default 9)"
    )
    p.add_argument(
        "--model",
        choices=("elastic", "viscoelastic", "prony"),
        default="elastic",
        help="frequencies at G0, or from the storage modulus via eq 2-39 (default elastic); prony: the "
        "causal material's terms, fit and loss factor",
    )
    p.add_argument(
        "-o", "--output", metavar="FILE.png", help="prony: write a figure of G', G'' and tan(delta)"
    )
    _add_temperature_option(p)
    p.add_argument(
        "--method",
        choices=("exact", "asymptotic"),
        default="exact",
        help="Bessel solution, or the Appendix C approximation (free-free only) (default exact)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument(
        "--coupling-model",
        choices=COUPLING_MODELS,
        default=None,
        help="continuum: the grain's modes with its bonded face held, from its axisymmetric FE model, with "
        "(n, m) labels for a uniform bore (--boundary and --method do not apply)",
    )
    p.set_defaults(run=_cmd_propellant)

    p = sub.add_parser(
        "system",
        help="system frequencies of propellant and vehicle coupled",
        description="Coupled propellant-vehicle system modes (report ch. III-V), one propellant assumption.",
    )
    _add_system_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=_cmd_system)

    p = sub.add_parser(
        "modes",
        help="plot system mode shapes (propellant and vehicle)",
        description="System mode shapes like the report's figures 19-24, written to a PNG file.",
    )
    _add_system_options(p)
    p.set_defaults(count=6)
    p.add_argument("-o", "--output", required=True, metavar="FILE.png", help="output image")
    p.set_defaults(run=_cmd_modes)

    p = sub.add_parser(
        "statespace",
        help="continuous-time state-space torsion model (A, B, C, D)",
        description="State-space model of the coupled system for one assumption, SI units, with the case's "
        "damping unless --undamped.",
    )
    p.add_argument("case", metavar="CASE", help="built-in case name or path to a TOML file")
    p.add_argument("--assumption", choices=ASSUMPTIONS, required=True, help="propellant assumption")
    p.add_argument("--undamped", action="store_true", help="all damping zero: the report's undamped system")
    _add_truncation_options(p)
    p.add_argument(
        "--npz", metavar="FILE", help="write A, B, C, D, names and units (numpy.load(allow_pickle=False))"
    )
    p.add_argument("--mat", metavar="FILE", help="write the same arrays as a MATLAB .mat file")
    p.add_argument("--json", action="store_true", help="print a JSON summary (sizes, poles)")
    _add_model_options(p)
    _add_rigid_roll_option(p)
    _add_port_options(p)
    p.set_defaults(run=_cmd_statespace)

    p = sub.add_parser(
        "bode",
        help="frequency response per unit input torque, assumptions overlaid",
        description="Magnitude and phase of one output per unit input torque for every assumption the case "
        "has data for (python-control).",
    )
    p.add_argument("case", metavar="CASE", help="built-in case name or path to a TOML file")
    p.add_argument(
        "--signal",
        default="attach_accel",
        help="output signal, e.g. propellant_twist_36 (default attach_accel; `lvtorsion statespace CASE "
        "--assumption rigid` lists them)",
    )
    p.add_argument("-o", "--output", metavar="FILE.png", help="write the Bode figure")
    p.add_argument("--csv", metavar="FILE", help="write frequency, magnitude and phase per assumption")
    p.add_argument(
        "--input",
        default=None,
        help="input signal: the case's default torque (default) or a port input, e.g. roll_control_torque",
    )
    p.add_argument("--points", type=_positive_int, default=400, help="number of frequencies (default 400)")
    p.add_argument("--undamped", action="store_true", help="all damping zero")
    _add_model_options(p)
    _add_rigid_roll_option(p)
    _add_port_options(p)
    p.set_defaults(run=_cmd_bode)

    p = sub.add_parser(
        "fmu",
        help="export the state-space model as an FMU (FMI 2.0 or 3.0)",
        description="FMU of the case's state-space model for one assumption: exact steps for any "
        "communication step, units in the modelDescription, the case's ports. pythonfmu (co-simulation; the "
        "importing side needs a Python with numpy) or native C (Model Exchange and co-simulation, "
        "first-order-hold inputs, directional derivatives, FMI 2.0 or 3.0); see docs/FMU.md.",
    )
    p.add_argument("case", metavar="CASE", help="built-in case name or path to a TOML file")
    p.add_argument("--assumption", required=True, help="elastic, viscoelastic, prony or rigid")
    p.add_argument(
        "-o", "--output", metavar="FILE.fmu", help="default: lvtorsion_<case>_<assumption>.fmu here"
    )
    p.add_argument("--undamped", action="store_true", help="all damping zero")
    p.add_argument(
        "--backend",
        choices=("pythonfmu", "native"),
        default="pythonfmu",
        help="pythonfmu (default; needs Python with numpy where it runs; co-simulation) or native (C "
        "compiled here, no Python at run time, Model Exchange and co-simulation; needs cmake and a C "
        "compiler)",
    )
    _add_truncation_options(p)
    p.add_argument(
        "--fmi-version",
        type=int,
        choices=(2, 3),
        default=2,
        help="FMI version: 2 (default) or 3 (native backend only)",
    )
    _add_model_options(p)
    _add_rigid_roll_option(p)
    _add_port_options(p)
    p.set_defaults(run=_cmd_fmu)

    p = sub.add_parser(
        "compare",
        help="the main job: booster-chug response compared across propellant assumptions",
        description="Runs one FMU per propellant assumption on the booster-chug torque (or a sine dwell, "
        "a chirp, a measured CSV trace), sweeps the chug frequency and writes report.md, summary.json, a CSV "
        "of every time history and figures into --out. Values may carry units ('40 Hz', '10 kN*m'); bare "
        "numbers are in the unit shown. Defaults come from the case file's [chug] section.",
    )
    p.add_argument(
        "case",
        metavar="CASE",
        nargs="?",
        default="atlas-fire",
        help="built-in name or TOML file (default atlas-fire)",
    )
    p.add_argument("--out", metavar="DIR", help="output folder (default out/CASE)")
    p.add_argument("--force", action="store_true", help="replace a non-empty folder not created by lvtorsion")
    _add_chug_options(p)
    kind = p.add_mutually_exclusive_group()
    kind.add_argument(
        "--input-csv", metavar="FILE", help="measured torque: CSV with header 'time [s], torque [N*m]'"
    )
    kind.add_argument("--sine", action="store_true", help="a sine dwell at the chug frequency and amplitude")
    kind.add_argument(
        "--chirp", nargs=2, metavar=("F0", "F1"), help="a chirp from F0 to F1 [Hz] over the run"
    )
    p.add_argument("--chirp-log", action="store_true", help="logarithmic instead of linear chirp")
    p.add_argument(
        "--sweep",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="chug-frequency sweep over the first system modes (default on)",
    )
    p.add_argument(
        "--sweep-points", type=_positive_int, default=60, help="frequencies in the sweep (default 60)"
    )
    p.add_argument(
        "--sweep-band",
        nargs=2,
        metavar=("F0", "F1"),
        help="sweep band [Hz] (default: the first six system modes)",
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help="also run control.forced_response and report the largest relative difference",
    )
    p.add_argument(
        "--temperature-sweep",
        nargs=3,
        metavar=("LOW", "HIGH", "N"),
        help="peak propellant twist and bond stress of the prony model at N temperatures from LOW to HIGH, "
        "e.g. '-40 degC' '60 degC' 11 (the case's WLF shift)",
    )
    p.add_argument(
        "--backend",
        choices=("pythonfmu", "native"),
        default="pythonfmu",
        help="which FMUs to run (default pythonfmu)",
    )
    _add_model_options(p)
    _add_rigid_roll_option(p)
    _add_port_options(p)
    p.set_defaults(run=_cmd_compare)

    p = sub.add_parser(
        "dispersion",
        help="Monte Carlo study of the chug response (Dask): percentiles, worst case, sensitivities",
        description="Samples the fields given by --vary (and the case file's [dispersion] table), runs the "
        "chug transient of every sample and assumption with the exact modal stepper, and writes samples.csv, "
        "summary.json (mean, sd, P50, P95, P99, P99.87, max and the worst sample of every output), "
        "exceedance.png, sensitivity.png and report.md into --out. Fields are dotted case-file paths "
        "(propellant.shear_modulus, propellant.viscoelastic.storage_coefficient, propellant.temperature, "
        "damping.vehicle_ratio, chug.frequency, chug.amplitude, ...) or vehicle.stiffness_scale, a factor on "
        "every vehicle spring; distributions normal(MEAN, SD), uniform(LOW, HIGH), lognormal(MEDIAN, "
        "FACTOR), with units as in case files. The same seed gives the same samples on any engine.",
    )
    p.add_argument("case", metavar="CASE", help="built-in name or TOML file")
    p.add_argument(
        "--samples", type=_positive_int, default=None, help="N (default: [dispersion] samples, else 100)"
    )
    p.add_argument("--seed", type=int, default=None, help="S (default: [dispersion] seed, else 0)")
    p.add_argument("--out", metavar="DIR", help="output folder (default out/CASE-dispersion)")
    p.add_argument("--force", action="store_true", help="replace a non-empty folder not created by lvtorsion")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="FIELD=DIST(A, B)",
        help="e.g. 'propellant.shear_modulus=uniform(150 psi, 250 psi)'; repeatable; wins over [dispersion]",
    )
    p.add_argument(
        "--assumption",
        action="append",
        choices=ASSUMPTIONS,
        default=None,
        help="propellant assumption to run; repeatable (default: every one the case has data for)",
    )
    p.add_argument(
        "--scheduler",
        default="local",
        metavar="ADDRESS|local|synchronous",
        help="local: an embedded Dask LocalCluster (default); synchronous: in this process; tcp://HOST:PORT: "
        "an existing Dask scheduler",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="worker processes of the local cluster (default: cores)",
    )
    _add_chug_options(p)
    _add_model_options(p)
    _add_rigid_roll_option(p)
    _add_port_options(p)
    p.set_defaults(run=_cmd_dispersion)
    return parser


def _add_chug_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--chug-frequency", metavar="F", help="chug frequency [Hz]")
    p.add_argument("--amplitude", metavar="A", help="torque amplitude [N*m]")
    p.add_argument("--onset", metavar="T", help="chug start [s]")
    p.add_argument("--ramp-cycles", metavar="N", help="cycles of linear build-up")
    p.add_argument("--hold", metavar="T", help="time at full amplitude [s]")
    p.add_argument("--decay", metavar="T", help="exponential decay time constant [s]")
    p.add_argument("--duration", metavar="T", help="length of the run [s]")
    p.add_argument("--step", metavar="H", help="communication step [s]")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``lvtorsion`` console script."""
    from .run import FmuRunError
    from .threads import limit_native_threads

    args = build_parser().parse_args(argv)
    limit_native_threads()
    try:
        return args.run(args)
    except InputError as exc:
        print(f"lvtorsion: error: {exc}", file=sys.stderr)
        return 2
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


if __name__ == "__main__":
    sys.exit(main())
