"""The options of every model-building command (coupling model, basis, modes, temperature, damping,
reduction, rigid roll, attachment, section torques, ports), and turning them into a case and its
:class:`~modal_model.models.ModelOptions`."""

from __future__ import annotations

import argparse

from modal_model import InputError, load_case
from modal_model.case import Case
from modal_model.coupled.system import BASES, COUPLING_MODELS, DEFAULT_PROPELLANT_MODES
from modal_model.models import ModelOptions
from modal_model.statespace.model import RIGID_ROLL
from modal_model.statespace.reduction import DEFAULT_TOLERANCE, METHODS, NONE, Reduction, read_bandwidth
from modal_model.units import parse_temperature

from .options import positive_int, refuse


def add_model_options(p: argparse.ArgumentParser, *, statespace: bool) -> None:
    """The options of every model-building command (with the state-space ones where a command builds one).

    Long because it declares every model option (argparse only)."""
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
        help="vehicle modes (default: all, which represents the lumped vehicle exactly; the report used 12); "
        "a state space of a vehicle above 300 stations takes by default its modes below ten times its eighth "
        "elastic frequency plus static shapes where forces enter (within 1e-6 over the band)",
    )
    add_case_options(p)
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
        "--reduce-bandwidth",
        metavar="F|auto|none",
        default=None,
        help="modes above F (e.g. '500 Hz', '3000 rad/s') that cost the band at most half the tolerance are "
        "replaced by their DC contribution and the error is measured up to F; auto (default): ten times "
        "the larger of the chug and the sweep's top; none: the whole response",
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


def add_case_options(p: argparse.ArgumentParser) -> None:
    """The options that change the case itself: the propellant's temperature, the solid grain's accuracy."""
    p.add_argument(
        "--temperature",
        metavar="T",
        help="propellant temperature, e.g. -20degC or '250 K' (shifts a temperature-dependent law, prony, by "
        "the case's WLF constants; default: the case's [propellant] temperature)",
    )
    p.add_argument(
        "--grain-accuracy",
        metavar="E",
        type=float,
        default=None,
        help="the solid grain (--coupling-model solid): the relative error asked of its first ten torsional "
        "frequencies, e.g. 1e-4; picks the mesh (a bore with points tighter than 1e-3: cubic elements), "
        "estimates the error from two meshes and refines until reached (default: the case's "
        "[coupling.solid] accuracy, else 1e-3)",
    )


def reduction(args: argparse.Namespace) -> Reduction | None:
    """--reduce / --states / --reduce-method as a Reduction (None: the case's)."""
    tol, states = getattr(args, "reduce", None), getattr(args, "states", None)
    method = getattr(args, "reduce_method", None)
    text = getattr(args, "reduce_bandwidth", None)
    band = "auto" if text is None else read_bandwidth(text, "--reduce-bandwidth")
    if tol is not None and states is not None:
        refuse("--states", "give --reduce TOL or --states N, not both")
    if states is not None:
        return Reduction(tolerance=None, states=states, method=method or "truncate", bandwidth=band)
    if tol is None:
        if method is None and text is None:
            return None
        return Reduction(method=method or "truncate", bandwidth=band)
    if tol.strip().lower() == "none":
        for flag, value in (("--reduce-method", method), ("--reduce-bandwidth", text)):
            if value is not None:
                refuse(flag, "does not apply with --reduce none")
        return NONE
    try:
        value = float(tol)
    except ValueError:
        raise InputError(
            "--reduce", f"must be a tolerance in (0, 1) such as 1e-6, or none; got {tol!r}"
        ) from None
    return Reduction(tolerance=value, method=method or "truncate", bandwidth=band)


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
    law of `assumptions` (None: the case's) depends on it), the solid grain's accuracy."""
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
    accuracy = getattr(args, "grain_accuracy", None)
    if accuracy is not None:
        case = case.with_grain_accuracy(accuracy)
    return case
