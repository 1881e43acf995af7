"""Ports: extra inputs and outputs of the torsion model at any vehicle station.

A port input is a roll torque [N·m] at a station (a roll-control actuator); a port output is the roll
angle, rate or acceleration at a station (a gyro) or the twist between two stations, angle(first) −
angle(second). They come after the default signals, which stay (:class:`modal_model.statespace.Signals`).
Written in a case file as ``[[ports.input]]`` (``name``, ``station``) and ``[[ports.output]]`` (``name``,
``quantity``, ``station`` or, for a twist, ``stations = [a, b]``), or on the command line as
``--input-port NAME=STATION`` and ``--output-port NAME=QUANTITY:STATION[,STATION]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .errors import InputError

#: Port output quantity -> unit.
QUANTITIES = {"angle": "rad", "rate": "rad/s", "accel": "rad/s^2", "twist": "rad"}


@dataclass(frozen=True)
class InputPort:
    """A roll torque input ``name`` [N·m] acting at `station`."""

    name: str
    station: str


@dataclass(frozen=True)
class OutputPort:
    """Output ``name``: `quantity` at ``stations[0]``; a twist is angle(stations[0]) − angle(stations[1])."""

    name: str
    quantity: str
    stations: tuple[str, ...]

    @property
    def unit(self) -> str:
        return QUANTITIES[self.quantity]


def _field(where: str, key: str) -> str:
    """The field an error names: a case-file key below `where`, or the command-line option itself."""
    return where if where.startswith("--") else f"{where}.{key}"


def _name(value: object, where: str) -> str:
    if not (isinstance(value, str) and value.isidentifier() and value.isascii()):
        raise InputError(where, f"must be an identifier such as 'gyro_rate'; got {value!r}")
    return value


def _station(value: object, stations: Sequence[str], where: str) -> str:
    if not isinstance(value, str) or value not in stations:
        raise InputError(where, f"unknown station {value!r}; the vehicle has {', '.join(stations)}")
    return value


def output_port(
    name: object, quantity: object, stations: list, stations_known: Sequence[str], where: str
) -> OutputPort:
    """One output port, checked: an identifier, a known quantity, one station (two for a twist)."""
    name = _name(name, _field(where, "name"))
    if quantity not in QUANTITIES:
        raise InputError(
            _field(where, "quantity"), f"must be one of {', '.join(QUANTITIES)}; got {quantity!r}"
        )
    wanted = 2 if quantity == "twist" else 1
    if len(stations) != wanted:
        what = "two stations (angle of the first minus the second)" if wanted == 2 else "one station"
        raise InputError(_field(where, "stations"), f"a {quantity} output needs {what}; got {stations!r}")
    checked = tuple(_station(s, stations_known, _field(where, "stations")) for s in stations)
    if wanted == 2 and checked[0] == checked[1]:
        raise InputError(
            _field(where, "stations"), f"a twist needs two different stations; got {list(checked)}"
        )
    return OutputPort(name, str(quantity), checked)


def ports_from_table(
    table: object, stations: Sequence[str]
) -> tuple[tuple[InputPort, ...], tuple[OutputPort, ...]]:
    """The ``[ports]`` table of a case file: ``input`` and ``output`` arrays of tables."""
    if not isinstance(table, dict) or set(table) - {"input", "output"}:
        raise InputError("ports", "must hold [[ports.input]] and [[ports.output]] tables only")
    inputs, outputs = [], []
    for key in ("input", "output"):
        if not isinstance(table.get(key, []), list):
            raise InputError(f"ports.{key}", f"must be an array of tables ([[ports.{key}]])")
    for k, entry in enumerate(table.get("input", [])):
        where = f"ports.input[{k}]"
        if not isinstance(entry, dict) or set(entry) != {"name", "station"}:
            raise InputError(where, "needs exactly the keys name and station")
        inputs.append(
            InputPort(
                _name(entry["name"], f"{where}.name"),
                _station(entry["station"], stations, f"{where}.station"),
            )
        )
    for k, entry in enumerate(table.get("output", [])):
        where = f"ports.output[{k}]"
        if not isinstance(entry, dict) or "name" not in entry or "quantity" not in entry:
            raise InputError(where, "needs name, quantity and station (stations for a twist)")
        if set(entry) - {"name", "quantity", "station", "stations"} or ("station" in entry) == (
            "stations" in entry
        ):
            raise InputError(where, "needs name, quantity and either station or stations")
        listed = [entry["station"]] if "station" in entry else entry["stations"]
        if not isinstance(listed, list):
            raise InputError(f"{where}.stations", f"must be a list of station names; got {listed!r}")
        outputs.append(output_port(entry["name"], entry["quantity"], listed, stations, where))
    return tuple(inputs), tuple(outputs)


def parse_input_port(text: str, stations: Sequence[str]) -> InputPort:
    """``NAME=STATION`` (``--input-port``)."""
    name, sep, station = text.partition("=")
    if not sep:
        raise InputError("--input-port", f"expected NAME=STATION, e.g. roll_control_torque=19; got {text!r}")
    return InputPort(_name(name.strip(), "--input-port"), _station(station.strip(), stations, "--input-port"))


def parse_output_port(text: str, stations: Sequence[str]) -> OutputPort:
    """``NAME=QUANTITY:STATION[,STATION]`` (``--output-port``)."""
    name, sep, rest = text.partition("=")
    quantity, colon, where = rest.partition(":")
    if not (sep and colon):
        raise InputError(
            "--output-port", f"expected NAME=QUANTITY:STATION[,STATION], e.g. gyro_rate=rate:19; got {text!r}"
        )
    listed = [s.strip() for s in where.split(",")]
    return output_port(name.strip(), quantity.strip(), listed, stations, "--output-port")


def check_unique(names: list[str], where: str) -> None:
    """Every signal name once: a port may not reuse a default signal's or another port's name."""
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise InputError(where, f"signal name {name!r} is used twice")
        seen.add(name)
