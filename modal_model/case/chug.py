"""``[chug]``: the booster-chug input of ``lvtorsion compare`` and ``dispersion`` and the run's duration
and step (values the file gives; the response layer's built-in chug supplies the rest)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import InputError
from ..units import parse_quantity, quantity_in, require_finite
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


def chug_values(values: object, field: str) -> dict[str, float]:
    """Chug and run values a script gives (keys of :data:`CHUG_UNITS`), each a number in SI or with units
    (``{"frequency": "38 Hz", "duration": "1 s"}``), in SI; signs and sizes are the signal's to check."""
    if not isinstance(values, dict):
        raise InputError(field, f"must be a dict of chug values ({', '.join(CHUG_UNITS)}); got {values!r}")
    out = {}
    for key, value in values.items():
        if key not in CHUG_UNITS:
            raise InputError(field, f"unknown key {key!r}; allowed: {', '.join(CHUG_UNITS)}")
        out[key] = quantity_in(value, CHUG_UNITS[key] or "dimensionless", f"{field}.{key}", positive=False)
    return out


def write(section: ChugSection) -> dict:
    return {k: si(v, CHUG_UNITS[k]) if CHUG_UNITS[k] else v for k, v in section.values.items()}
