"""``[ports]``: more torque inputs (``[[ports.input]]``) and sensor outputs (``[[ports.output]]``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import InputError
from ..statespace.ports import QUANTITIES, InputPort, OutputPort, output_port, port_name, port_station
from .keys import Key, Table, check_keys

PORTS = Table(
    "ports",
    "Torque inputs and sensor outputs at any station, after the default signals.",
    (
        Key("input", "[[ports.input]] tables", kind="array of tables", default="none"),
        Key("output", "[[ports.output]] tables", kind="array of tables", default="none"),
    ),
)
INPUT = Table(
    "ports.input[]",
    "A roll torque input [N·m] (a roll-control actuator).",
    (
        Key("name", "the input's name", kind="string", required=True, allowed="an identifier"),
        Key("station", "where it acts", kind="string", required=True),
    ),
)
OUTPUT = Table(
    "ports.output[]",
    "A sensor output: angle, rate or acceleration at a station, or the twist between two.",
    (
        Key("name", "the output's name", kind="string", required=True, allowed="an identifier"),
        Key(
            "quantity",
            "what it measures",
            kind="string",
            required=True,
            allowed=", ".join(f'"{q}"' for q in QUANTITIES),
        ),
        Key("station", "where (angle, rate, accel)", kind="string"),
        Key("stations", "twist: [a, b] = angle(a) − angle(b)", kind="array"),
    ),
)
TABLES = (PORTS, INPUT, OUTPUT)


@dataclass(frozen=True)
class PortsSection:
    inputs: tuple[InputPort, ...] = ()
    outputs: tuple[OutputPort, ...] = ()


def read(table: object, stations: Sequence[str]) -> PortsSection:
    table = PORTS.check(table)
    for key in ("input", "output"):
        if not isinstance(table.get(key, []), list):
            raise InputError(f"ports.{key}", f"must be an array of tables ([[ports.{key}]])")
    inputs = []
    for k, entry in enumerate(table.get("input", [])):
        where = f"ports.input[{k}]"
        entry = INPUT.check(entry, where)
        inputs.append(
            InputPort(
                port_name(entry["name"], f"{where}.name"),
                port_station(entry["station"], stations, f"{where}.station"),
            )
        )
    outputs = []
    for k, entry in enumerate(table.get("output", [])):
        where = f"ports.output[{k}]"
        entry = check_keys(entry, where, {"name", "quantity"}, {"station", "stations"})
        if ("station" in entry) == ("stations" in entry):
            raise InputError(where, "needs name, quantity and either station or stations")
        listed = [entry["station"]] if "station" in entry else entry["stations"]
        if not isinstance(listed, list):
            raise InputError(f"{where}.stations", f"must be a list of station names; got {listed!r}")
        outputs.append(output_port(entry["name"], entry["quantity"], listed, stations, where))
    return PortsSection(tuple(inputs), tuple(outputs))


def write(section: PortsSection) -> dict:
    return {
        "input": [{"name": p.name, "station": p.station} for p in section.inputs],
        "output": [
            {"name": p.name, "quantity": p.quantity, "stations": list(p.stations)} for p in section.outputs
        ],
    }
