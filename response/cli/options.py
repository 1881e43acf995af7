"""The option groups the commands share, and turning them into the library's values.

Every option either acts or is refused (:func:`refuse`); choices come from the registries that own them
(propellant laws, coupling models, bases, backends, FMI versions); values may carry units ("40 Hz",
"-20 degC"), bare numbers being in the unit the help shows.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fmu_build.builder import BACKENDS
from fmu_build.native import FMI_VERSIONS
from modal_model import InputError, load_case
from modal_model.case import Case
from modal_model.coupled.system import BASES, COUPLING_MODELS, DEFAULT_PROPELLANT_MODES
from modal_model.models import ModelOptions
from modal_model.propellant.laws import law_names
from modal_model.statespace.model import RIGID_ROLL
from modal_model.statespace.reduction import DEFAULT_TOLERANCE, METHODS, NONE, Reduction
from modal_model.units import parse_quantity, parse_temperature

from ..report.plots import FIGURE_FORMATS


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {value}")
    return value


def quantity(text: str | None, unit: str, flag: str, *, positive: bool = False) -> float | None:
    """A command-line value with units ("40 Hz", "10 kN*m") or a bare number in `unit`."""
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        return parse_quantity(text, unit, flag, positive=positive)
    if positive and not value > 0:
        raise InputError(flag, f"must be > 0; got {text!r}")
    return value


def refuse(flag: str, why: str) -> None:
    """An option that would not act here: one line naming it and why (exit 2)."""
    raise InputError(flag, why)


def add_case(p: argparse.ArgumentParser, default: str | None = None) -> None:
    if default is None:
        p.add_argument(
            "case", metavar="CASE", help="built-in case name (e.g. atlas-fire) or path to a TOML file"
        )
    else:
        p.add_argument(
            "case",
            metavar="CASE",
            nargs="?",
            default=default,
            help=f"built-in name or TOML file (default {default})",
        )


def add_assumption(p: argparse.ArgumentParser, *, required: bool, repeat: bool = False, default=None) -> None:
    laws = law_names()
    p.add_argument(
        "--assumption",
        choices=laws,
        required=required,
        action="append" if repeat else "store",
        default=default,
        help="propellant law: "
        + ", ".join(laws)
        + (" (repeatable; default: every one the case has data for)" if repeat else ""),
    )


def add_figure(p: argparse.ArgumentParser, *, required: bool = False, what: str = "the figure") -> None:
    p.add_argument(
        "-o",
        "--output",
        required=required,
        metavar="FILE.png",
        help=f"write {what} ({', '.join(FIGURE_FORMATS)})",
    )


def check_figure(path: str | None, flag: str = "-o") -> None:
    """A figure name must end in an extension matplotlib writes (checked before any work)."""
    if path is None:
        return
    ending = Path(path).suffix.lstrip(".").lower()
    if ending not in FIGURE_FORMATS:
        raise InputError(
            flag, f"a figure must end in {', '.join('.' + f for f in FIGURE_FORMATS)}; got {path!r}"
        )


def add_model_options(p: argparse.ArgumentParser, *, statespace: bool) -> None:
    """The options of every model-building command (with the state-space ones where a command builds one)."""
    p.add_argument(
        "--coupling-model",
        choices=COUPLING_MODELS,
        default=None,
        help="the grain as the report's independent slices, one per station, or as one body bonded along the "
        "case (default: the case's [coupling] model, else slices)",
    )
    p.add_argument(
        "--basis",
        choices=BASES,
        default=None,
        help="propellant component modes: fixed-interface (Craig-Bampton with a residual vector, converged "
        "with few modes) or the report's free-free synthesis (default: the case's [coupling] basis)",
    )
    p.add_argument(
        "--propellant-modes",
        type=positive_int,
        default=None,
        help="shear modes per propellant slice, or the grain's fixed-interface modes (default "
        + ", ".join(f"{n} {b}" for b, n in DEFAULT_PROPELLANT_MODES.items())
        + ", 24 continuum)",
    )
    p.add_argument(
        "--vehicle-modes",
        type=positive_int,
        default=None,
        help="vehicle modes (default: all, which represents the lumped vehicle exactly; the report used 12)",
    )
    add_temperature(p)
    if not statespace:
        return
    p.add_argument("--undamped", action="store_true", help="every damping zero: the report's undamped system")
    p.add_argument(
        "--rigid-roll",
        choices=RIGID_ROLL,
        default="keep",
        help="keep (default): the rigid-body roll in the model; exclude: the elastic part only, for a host "
        "that integrates the rigid roll itself (motions relative to the rigid roll, loads unchanged)",
    )
    p.add_argument(
        "--reduce",
        metavar="TOL|none",
        default=None,
        help="balanced reduction to the fewest states whose measured error is at most TOL relative to every "
        f"output's peak gain (default: the case's [reduction], else {DEFAULT_TOLERANCE:g}); none: the "
        "full model",
    )
    p.add_argument(
        "--states",
        type=positive_int,
        default=None,
        help="balanced reduction to N states (the rigid roll's two included)",
    )
    p.add_argument(
        "--reduce-method",
        choices=tuple(METHODS),
        default=None,
        help="truncate: balanced truncation, the full model's feedthrough kept (default); matchdc: singular "
        "perturbation, the DC gain exact but a small feedthrough on every output",
    )
    p.add_argument(
        "--attachment",
        metavar="STATION",
        default=None,
        help="the station of the attach_* outputs and the twist (default: the first propellant slice's)",
    )
    p.add_argument(
        "--section-torques",
        action="store_true",
        help="add the internal torque of every vehicle section, section_torque_<A>_<B> [N·m] (what A's side "
        "applies to B's), to the outputs; dispersion: their percentiles and torque diagram (about 20 %% "
        "slower); compare always has them",
    )
    p.add_argument(
        "--input-port",
        action="append",
        metavar="NAME=STATION",
        help="one more torque input [N·m] at a station, e.g. roll_control_torque=19 (repeatable; added to "
        "the "
        "case file's [[ports.input]])",
    )
    p.add_argument(
        "--output-port",
        action="append",
        metavar="NAME=QUANTITY:STATION[,STATION]",
        help="one more output: angle, rate or accel at a station (gyro_rate=rate:19), or the twist "
        "between two "
        "(adapter_twist=twist:29,19 = angle(29) - angle(19)); repeatable, added to [[ports.output]]",
    )


def add_temperature(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--temperature",
        metavar="T",
        help="propellant temperature, e.g. -20degC or '250 K' (shifts a temperature-dependent law, prony, by "
        "the case's WLF constants; default: the case's [propellant] temperature)",
    )


def add_backend(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--backend",
        choices=tuple(BACKENDS),
        default="pythonfmu",
        help=f"{what}: pythonfmu (default; needs Python with numpy where it runs; co-simulation) or "
        "native (C "
        "compiled here with the machine's C compiler, no Python at run time, Model Exchange and "
        "co-simulation)",
    )


def add_fmi_version(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--fmi-version",
        type=int,
        choices=FMI_VERSIONS,
        default=2,
        help="FMI version: 2 (default) or 3 (native backend)",
    )


def reduction(args: argparse.Namespace) -> Reduction | None:
    """--reduce / --states / --reduce-method as a Reduction (None: the case's)."""
    tol, states = getattr(args, "reduce", None), getattr(args, "states", None)
    method = getattr(args, "reduce_method", None)
    if tol is not None and states is not None:
        refuse("--states", "give --reduce TOL or --states N, not both")
    if states is not None:
        return Reduction(tolerance=None, states=states, method=method or "truncate")
    if tol is None:
        return None if method is None else Reduction(method=method)
    if tol.strip().lower() == "none":
        if method is not None:
            refuse("--reduce-method", "does not apply with --reduce none")
        return NONE
    try:
        value = float(tol)
    except ValueError:
        raise InputError(
            "--reduce", f"must be a tolerance in (0, 1) such as 1e-6, or none; got {tol!r}"
        ) from None
    return Reduction(tolerance=value, method=method or "truncate")


def model_options(args: argparse.Namespace) -> ModelOptions:
    """The ModelOptions of a command's arguments."""
    return ModelOptions(
        basis=getattr(args, "basis", None),
        propellant_modes=getattr(args, "propellant_modes", None),
        vehicle_modes=getattr(args, "vehicle_modes", None),
        rigid_roll=getattr(args, "rigid_roll", "keep"),
        undamped=getattr(args, "undamped", False),
        reduction=reduction(args),
        section_torques=getattr(args, "section_torques", False),
        attachment=getattr(args, "attachment", None),
    )


def load(args: argparse.Namespace, assumptions: list[str] | None = None) -> Case:
    """The case as the options change it: the coupling model, the ports, the temperature (refused where no
    law of `assumptions` (None: the case's) depends on it)."""
    case = load_case(args.case).with_coupling_model(getattr(args, "coupling_model", None))
    case = case.with_ports(getattr(args, "input_port", None) or (), getattr(args, "output_port", None) or ())
    temperature = getattr(args, "temperature", None)
    if temperature is not None:
        laws = case.laws()
        chosen = laws if assumptions is None else {a: laws[a] for a in assumptions if a in laws}
        if not any(law.temperature_dependent for law in chosen.values()):
            names = ", ".join(chosen) or "none"
            refuse(
                "--temperature",
                f"acts on a temperature-dependent propellant law (prony); the laws here: {names}",
            )
        case = case.with_temperature(parse_temperature(temperature, "--temperature"))
    return case


def add_chug(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--chug-frequency",
        metavar="F",
        help="chug frequency: '40 Hz', '251.3 rad/s' or '2400 rpm' (read by kind, ω = 2π f; '1/s' is refused "
        "as ambiguous); a bare number is Hz",
    )
    p.add_argument("--amplitude", metavar="A", help="torque amplitude [N·m]")
    p.add_argument("--onset", metavar="T", help="chug start [s]")
    p.add_argument("--ramp-cycles", metavar="N", help="cycles of linear build-up")
    p.add_argument("--hold", metavar="T", help="time at full amplitude [s]")
    p.add_argument("--decay", metavar="T", help="exponential decay time constant [s]")
    p.add_argument("--duration", metavar="T", help="length of the run [s]")
    p.add_argument("--step", metavar="H", help="communication step [s]")


def chug_options(args: argparse.Namespace) -> dict[str, float]:
    """The chug and run values given on the command line (SI)."""
    from modal_model.case.chug import CHUG_UNITS

    values = {}
    for key, unit in CHUG_UNITS.items():
        option = "chug_frequency" if key == "frequency" else key
        given = quantity(getattr(args, option), unit or "dimensionless", f"--{option.replace('_', '-')}")
        if given is not None:
            values[key] = given
    return values


def add_out(p: argparse.ArgumentParser, default: str) -> None:
    p.add_argument("-o", "--out", metavar="DIR", help=f"output folder (default {default})")
    p.add_argument("--force", action="store_true", help="replace a non-empty folder not created by lvtorsion")


#: Library field -> the option that sets it, for the errors of values given on the command line.
FLAGS = {
    "assumption": "--assumption",
    "basis": "--basis",
    "coupling.model": "--coupling-model",
    "temperature": "--temperature",
    "rigid_roll": "--rigid-roll",
    "reduction": "--reduce",
    "reduction.tolerance": "--reduce",
    "reduction.states": "--states",
    "reduction.method": "--reduce-method",
    "backend": "--backend",
    "fmi_version": "--fmi-version",
    "output": "-o",
    "out": "--out",
    "input_csv": "--input-csv",
    "duration": "--duration",
    "step": "--step",
    "sweep_points": "--sweep-points",
    "sweep_band": "--sweep-band",
    "temperature_sweep": "--temperature-sweep",
    "samples": "--samples",
    "seed": "--seed",
    "vehicle-modes": "--vehicle-modes",
    "propellant_modes": "--propellant-modes",
    "method": "--method",
    "stress-constraint": "--stress-constraint",
    "frequency": "--frequency-range",
    "output_signal": "--signal",
    "input_signal": "--input",
    "attachment": "--attachment",
    "fmu": "--info",
}
