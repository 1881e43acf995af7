"""Ports: extra inputs and outputs of the torsion model at any vehicle station.

A port input is a roll torque [N·m] at a station (a roll-control actuator); a port output is the roll
angle, rate or acceleration at a station (a gyro) or the twist between two stations, angle(first) −
angle(second). They come after the default signals, which stay
(:class:`modal_model.statespace.model.Signals`). Written in a case file as ``[[ports.input]]`` and
``[[ports.output]]`` (:mod:`modal_model.case.ports`), or on the command line as ``--input-port NAME=STATION``
and ``--output-port NAME=QUANTITY:STATION[,STATION]`` (read here).
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import InputError, did_you_mean

#: Port output quantity -> unit.
QUANTITIES = {"angle": "rad", "rate": "rad/s", "accel": "rad/s²", "twist": "rad"}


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


@dataclass(frozen=True)
class Signals:
    """The model's signals: ``<name>_torque`` in at `input_station`, ``<name>_angle`` out there, and the
    ports: more torque inputs and more outputs, after the default ones.

    `attachment` is the station the ``attach_*`` outputs and the twist are taken at (None: the first
    propellant slice's); `section_torques` adds the torque of every vehicle section
    (:mod:`modal_model.statespace.sections`) to the outputs.
    """

    input_station: str
    name: str = "booster"
    input_ports: tuple[InputPort, ...] = ()
    output_ports: tuple[OutputPort, ...] = ()
    attachment: str | None = None
    section_torques: bool = False

    @property
    def input(self) -> str:
        return f"{self.name}_torque"

    @property
    def input_angle(self) -> str:
        return f"{self.name}_angle"

    @property
    def inputs(self) -> dict[str, str]:
        """Input name -> station, the default input first."""
        return {self.input: self.input_station} | {p.name: p.station for p in self.input_ports}

    def with_ports(self, inputs: tuple[InputPort, ...] = (), outputs: tuple[OutputPort, ...] = ()) -> Signals:
        """These signals with more ports (after the ones they have)."""
        return dataclasses.replace(
            self,
            input_ports=self.input_ports + tuple(inputs),
            output_ports=self.output_ports + tuple(outputs),
        )

    @staticmethod
    def slice_label(station: str) -> str:
        """The suffix of a slice's outputs: its station name with non-identifier characters as ``_``."""
        return re.sub(r"\W", "_", station)


def _field(where: str, key: str) -> str:
    """The field an error names: a case-file key below `where`, or the command-line option itself."""
    return where if where.startswith("--") else f"{where}.{key}"


def port_name(value: object, where: str) -> str:
    if not (isinstance(value, str) and value.isidentifier() and value.isascii()):
        raise InputError(where, f"must be an identifier such as 'gyro_rate'; got {value!r}")
    return value


def port_station(value: object, stations: Sequence[str], where: str) -> str:
    if not isinstance(value, str) or value not in stations:
        raise InputError(
            where,
            f"unknown station {value!r}{did_you_mean(value, stations)} "
            f"(the vehicle has {', '.join(stations)})",
        )
    return value


def output_port(
    name: object, quantity: object, stations: list, stations_known: Sequence[str], where: str
) -> OutputPort:
    """One output port, checked: an identifier, a known quantity, one station (two for a twist)."""
    name = port_name(name, _field(where, "name"))
    if quantity not in QUANTITIES:
        raise InputError(
            _field(where, "quantity"), f"must be one of {', '.join(QUANTITIES)}; got {quantity!r}"
        )
    wanted = 2 if quantity == "twist" else 1
    if len(stations) != wanted:
        what = "two stations (angle of the first minus the second)" if wanted == 2 else "one station"
        raise InputError(_field(where, "stations"), f"a {quantity} output needs {what}; got {stations!r}")
    checked = tuple(port_station(s, stations_known, _field(where, "stations")) for s in stations)
    if wanted == 2 and checked[0] == checked[1]:
        raise InputError(
            _field(where, "stations"), f"a twist needs two different stations; got {list(checked)}"
        )
    return OutputPort(name, str(quantity), checked)


def parse_input_port(text: str, stations: Sequence[str]) -> InputPort:
    """``NAME=STATION`` (``--input-port``)."""
    name, sep, station = text.partition("=") if isinstance(text, str) else ("", "", "")
    if not sep:
        raise InputError("--input-port", f"expected NAME=STATION, e.g. roll_control_torque=19; got {text!r}")
    return InputPort(
        port_name(name.strip(), "--input-port"), port_station(station.strip(), stations, "--input-port")
    )


def parse_output_port(text: str, stations: Sequence[str]) -> OutputPort:
    """``NAME=QUANTITY:STATION[,STATION]`` (``--output-port``)."""
    name, sep, rest = text.partition("=") if isinstance(text, str) else ("", "", "")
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
