"""``[chug]``: the booster-chug input of ``lvtorsion compare`` and ``dispersion`` and the run's duration
and step (values the file gives; the response layer's built-in chug supplies the rest)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..units import parse_quantity, require_finite
from .keys import Key, Table, si

#: The chug's frequency [Hz] where the file gives none (the response layer's built-in chug's too).
CHUG_FREQUENCY_HZ = 40.0
#: [chug] key -> (SI unit, "" for a plain number).
CHUG_UNITS = {
    "frequency": "Hz",
    "amplitude": "N*m",
    "onset": "s",
    "ramp_cycles": "",
    "hold": "s",
    "decay": "s",
    "duration": "s",
    "step": "s",
}
CHUG = Table(
    "chug",
    "The booster-engine chug at shutdown: a sine that starts at onset, ramps up over ramp_cycles, holds, "
    "then decays; and the run.",
    (
        Key("frequency", "chug frequency", "Hz", default=f"{CHUG_FREQUENCY_HZ:g} Hz"),
        Key("amplitude", "torque amplitude", "N*m", default="10 kN*m"),
        Key("onset", "start", "s", default="0.1 s"),
        Key("ramp_cycles", "cycles of linear build-up", kind="number", default="3"),
        Key("hold", "time at full amplitude", "s", default="0.5 s"),
        Key("decay", "time constant of the exponential decay after the hold", "s", default="0.2 s"),
        Key("duration", "length of the run", "s", default="2 s"),
        Key("step", "communication step", "s", default="0.5 ms"),
    ),
)
TABLES = (CHUG,)


@dataclass(frozen=True)
class ChugSection:
    """The values the file gives, SI."""

    values: dict[str, float] = field(default_factory=dict)


def read(table: object) -> ChugSection:
    table = CHUG.check(table)
    values = {}
    for key, value in table.items():
        unit = CHUG_UNITS[key]
        if unit:
            values[key] = parse_quantity(value, unit, f"chug.{key}", positive=False)
        else:
            values[key] = require_finite(value, f"chug.{key}", positive=False)
    return ChugSection(values)


def write(section: ChugSection) -> dict:
    return {k: si(v, CHUG_UNITS[k]) if CHUG_UNITS[k] else v for k, v in section.values.items()}
