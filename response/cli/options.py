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
from modal_model import InputError
from modal_model.propellant.laws import law_names
from modal_model.units import quantity_in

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
    """A command-line value with units ("40 Hz", "10 kN*m") or a bare number in `unit` (None stays None)."""
    return None if text is None else quantity_in(text, unit, flag, positive=positive)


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


def add_frequency_band(p: argparse.ArgumentParser, what: str = "frequency band") -> None:
    """``--frequency-range LOW HIGH`` (read by kind) and ``--points`` (Bode plots and SOL 111 decks)."""
    p.add_argument(
        "--frequency-range",
        nargs=2,
        metavar=("LOW", "HIGH"),
        default=None,
        help=f"{what}, e.g. 1 300 (Hz) or '0.5 Hz' '2 kHz' or '10 rad/s' '1000 rad/s' (read by kind; "
        "default: half the lowest to 1.5 times the eighth system frequency)",
    )
    p.add_argument("--points", type=positive_int, default=400, help="number of frequencies (default 400)")


def add_measured(p: argparse.ArgumentParser, band: str) -> None:
    """--measured FILE and --band LOW HIGH (what the band does: `band`), for the commands on test data."""
    p.add_argument("--measured", metavar="FILE", required=True, help="the FRFs: .csv or .uff/.unv")
    p.add_argument(
        "--band", nargs=2, metavar=("LOW", "HIGH"), default=None,
        help=f"{band}, e.g. 5 100 (Hz) or '30 rad/s' '600 rad/s' (default: the data's)",
    )  # fmt: skip


def add_out(p: argparse.ArgumentParser, default: str) -> None:
    p.add_argument("-o", "--out", metavar="DIR", help=f"output folder (default {default})")
    p.add_argument("--force", action="store_true", help="replace a non-empty folder not created by lvtorsion")


#: Library field -> the option that sets it, for the errors of values given on the command line.
FLAGS = {
    "assumption": "--assumption",
    "basis": "--basis",
    "coupling.model": "--coupling-model",
    "temperature": "--temperature",
    "coupling.solid.accuracy": "--grain-accuracy",
    "rigid_roll": "--rigid-roll",
    "reduction": "--reduce",
    "reduction.tolerance": "--reduce",
    "reduction.states": "--states",
    "reduction.method": "--reduce-method",
    "reduction.bandwidth": "--reduce-bandwidth",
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
    "points": "--points",
    "band": "--band",
    "output_signal": "--signal",
    "input_signal": "--input",
    "attachment": "--attachment",
    "fmu": "--info",
}


def add_tunable(p: argparse.ArgumentParser, what: str) -> None:
    """``--tunable NAME=LOW..HIGH`` (repeatable): one reduced model right over the parameters' box."""
    p.add_argument(
        "--tunable",
        action="append",
        metavar="NAME=LOW..HIGH",
        help="one reduced model right over a range of a parameter: 'temperature=-40 degC..60 degC' (prony), "
        "'vehicle_damping_ratio=0.005..0.05', 'propellant_damping_ratio=0.01..0.1' (a law damped by a "
        "ratio); repeat for several; the error measured against the full model at held-out points; "
        f"{what}",
    )


def tunable_ranges(texts: list[str]) -> dict[str, tuple[float, float]]:
    """``NAME=LOW..HIGH`` each -> {name: (low, high)} in the parameter's unit (a temperature in K, with
    units; a ratio a number or a percentage: :func:`modal_model.tunable.read_range`)."""
    from modal_model.tunable import read_range

    out = {}
    for text in texts:
        name, _, span = (part.strip() for part in text.partition("="))
        if name in out:
            refuse("--tunable", f"{name} given twice")
        low, sep, high = (part.strip() for part in span.partition(".."))
        if not sep or not low or not high:
            refuse("--tunable", f"give the range as {name}=LOW..HIGH; got {text!r}")
        out[name] = read_range(name, (low, high))
    return out


def refuse_with_tunable(args: argparse.Namespace, flags: tuple[str, ...] = ()) -> None:
    """Refuse the reduction's options (and `flags`) given with --tunable: the model covers the range."""
    for flag in ("--reduce", "--states", "--reduce-method", *flags):
        if getattr(args, flag.removeprefix("--").replace("-", "_"), None) is not None:
            refuse(flag, "does not apply with --tunable (one reduced model covers the range)")
