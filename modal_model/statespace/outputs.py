"""The one table of the torsion model's outputs: every consumer (state space, exact reference, FMI
descriptions, plots, summaries, studies) reads it, so a new output is one row of :data:`OUTPUTS`.

An output is a quantity (an :class:`OutputSpec`) at the model level (``attach_accel``), per propellant
slice, named by its station (``propellant_twist_36``), per vehicle section, named by its two stations
(``section_torque_28_29``: :mod:`modal_model.statespace.sections`, when the signals ask for them), or a port
(:mod:`modal_model.statespace.ports`) the user adds.
Each spec says how its state-space row is built from the coupled model in component coordinates z (an
angle-type row · z, a rate row · ż, an acceleration-type row · z̈, or a sum of such terms plus gains on the
inputs) and how its value follows from the exact, mode-free solution
(:mod:`modal_model.statespace.dynamic_stiffness`).

Units are written one way everywhere a person reads them: rad, rad/s, rad/s², N·m, Pa
(:data:`UNITS` gives each one's FMI name and SI exponents for the modelDescription).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .ports import QUANTITIES, OutputPort, Signals, check_unique
from .sections import Section

#: Unit -> (FMI unit name, SI base-unit exponents). FMI names follow the Modelica unit syntax that
#: importers parse (N.m, rad/s2); everywhere else the unit is written as the key.
UNITS = {
    "N·m": ("N.m", {"kg": 1, "m": 2, "s": -2}),
    "rad": ("rad", {"rad": 1}),
    "rad/s": ("rad/s", {"rad": 1, "s": -1}),
    "rad/s²": ("rad/s2", {"rad": 1, "s": -2}),
    "Pa": ("Pa", {"kg": 1, "m": -1, "s": -2}),
    "s": ("s", {"s": 1}),
    "K": ("K", {"K": 1}),
}
#: Display units of a unit: name -> (factor, offset), display = factor · value + offset (FMI's DisplayUnit).
DISPLAY_UNITS = {"K": {"degC": (1.0, -273.15)}}

#: A state-space output row over z: (kind, row), or ("sum", ((kind, row), ...), gains per input).
OutputRow = tuple


@dataclass(frozen=True)
class Rows:
    """What output rows are built from: the coupled model (component coordinates z, its rows ``vehicle``
    of the station rotations and ``slices`` of the bonds), the signals and the vehicle's station index."""

    model: object  # modal_model.coupled.assembly.CoupledModel
    signals: Signals
    index: dict[str, int]

    def station(self, name: str) -> np.ndarray:
        """The rotation row of a vehicle station."""
        return self.model.vehicle[self.index[name]]

    @property
    def attach(self) -> np.ndarray:
        return self.station(self.signals.attachment or self.model.slices[0].station)

    @property
    def at_input(self) -> np.ndarray:
        return self.station(self.signals.input_station)

    def bond(self, station: str):
        return next(s for s in self.model.slices if s.station == station)


@dataclass(frozen=True)
class Values:
    """What exact values are built from: ω [rad/s], the station rotations θ (frequency × station) per unit
    input, and per bonded station its bond torque, twist and bond area moment 2π a² l."""

    omega: np.ndarray
    theta: np.ndarray
    index: dict[str, int]
    signals: Signals
    attach_station: str
    bonds: dict[str, tuple[np.ndarray, np.ndarray, float]]

    def station(self, name: str) -> np.ndarray:
        return self.theta[:, self.index[name]]


@dataclass(frozen=True, kw_only=True)
class OutputSpec:
    """One output quantity.

    Attributes
    ----------
    key : str
        Its name, or for a per-slice quantity the prefix of its names (``propellant_twist``).
    unit : str
        One of :data:`UNITS`.
    per_slice : bool
        One output per bonded station, named ``<key>_<station>``.
    per_section : bool
        One output per vehicle section (:class:`modal_model.statespace.sections.Section`), named by it.
    load : bool
        A load (torque, stress): physical whoever integrates the rigid roll, so a model without the rigid
        roll keeps its rigid-body part.
    motion : bool
        An absolute motion (angle, rate, acceleration of a station): relative to the rigid roll in a model
        without it (twists are relative anyway).
    description : str
        The FMI description, with ``{station}`` (the slice's, or the input's) and ``{attach}``.
    label : str
        What figures and tables call it.
    summary : str or None
        The summary key of its peak (a per-slice quantity: the worst slice's).
    row, exact : callable
        ``row(rows, station)`` -> :data:`OutputRow`; ``exact(values, station)`` -> complex response.
    """

    key: str
    unit: str
    per_slice: bool = False
    per_section: bool = False
    load: bool = False
    motion: bool = False
    description: str
    label: str
    summary: str | None = None
    row: Callable[[Rows, str | None], OutputRow]
    exact: Callable[[Values, str | None], np.ndarray]

    @property
    def per_part(self) -> bool:
        """One output per slice or per section: a quantity whose worst part the reports show."""
        return self.per_slice or self.per_section

    def name(self, signals: Signals, station: str | None = None) -> str:
        if self.per_slice:
            return f"{self.key}_{Signals.slice_label(station)}"
        return signals.input_angle if self.key == "input_angle" else self.key


def _bond_torque(rows: Rows, station: str) -> OutputRow:
    """The torque through one bond: a slice's momentum rate, or, on a grain, the vehicle equilibrium at its
    station: the torques applied there minus the station's inertia, damping and spring forces (a ``sum``
    output: terms of each kind and a gain per input)."""
    bond = rows.bond(station)
    if bond.reaction is None:
        return ("accel", bond.momentum)
    a, c, k = bond.reaction
    gains = np.array([1.0 if at == station else 0.0 for at in rows.signals.inputs.values()])
    return ("sum", (("accel", -a), ("rate", -c), ("angle", -k)), gains)


def scaled(output: OutputRow, factor: float) -> OutputRow:
    """An output row times a constant."""
    if output[0] != "sum":
        return (output[0], output[1] * factor)
    return ("sum", tuple((kind, row * factor) for kind, row in output[1]), output[2] * factor)


def _stress_row(rows: Rows, station: str) -> OutputRow:
    return scaled(_bond_torque(rows, station), 1.0 / rows.bond(station).bond_area_moment)


def _attach(values: Values, power: int) -> np.ndarray:
    return (1j * values.omega) ** power * values.station(values.attach_station)


#: Every built-in output quantity, in contract order (the FMU's value references follow it).
OUTPUTS: tuple[OutputSpec, ...] = (
    OutputSpec(
        key="attach_angle",
        motion=True,
        unit="rad",
        description="vehicle roll angle at the propellant attachment station {attach}",
        label="roll angle at the attachment",
        row=lambda r, s: ("angle", r.attach),
        exact=lambda v, s: _attach(v, 0),
    ),
    OutputSpec(
        key="attach_rate",
        motion=True,
        unit="rad/s",
        description="vehicle roll rate at the propellant attachment station {attach}",
        label="roll rate at the attachment",
        row=lambda r, s: ("rate", r.attach),
        exact=lambda v, s: _attach(v, 1),
    ),
    OutputSpec(
        key="attach_accel",
        motion=True,
        unit="rad/s²",
        description="vehicle roll acceleration at the propellant attachment station {attach}",
        label="roll acceleration at the attachment",
        summary="peak_attach_accel_rad_s2",
        row=lambda r, s: ("accel", r.attach),
        exact=lambda v, s: _attach(v, 2),
    ),
    OutputSpec(
        key="input_angle",
        motion=True,
        unit="rad",
        description="vehicle roll angle at the input station {station}",
        label="roll angle at the input station",
        row=lambda r, s: ("angle", r.at_input),
        exact=lambda v, s: v.station(v.signals.input_station),
    ),
    OutputSpec(
        key="twist",
        unit="rad",
        description="attach_angle minus the roll angle at the input station {station}",
        label="vehicle twist (attachment minus input station)",
        summary="peak_twist_rad",
        row=lambda r, s: ("angle", r.attach - r.at_input),
        exact=lambda v, s: v.station(v.attach_station) - v.station(v.signals.input_station),
    ),
    OutputSpec(
        key="propellant_interface_torque",
        unit="N·m",
        load=True,
        description="torque carried by the propellant bonds, all slices",
        label="torque through all propellant bonds",
        summary="peak_propellant_interface_torque_n_m",
        row=lambda r, s: ("accel", r.model.propellant_momentum),
        exact=lambda v, s: sum(torque for torque, _, _ in v.bonds.values()),
    ),
    OutputSpec(
        key="propellant_twist",
        unit="rad",
        per_slice=True,
        description="rotation of the free face of the propellant slice at station {station} relative to "
        "its bonded face",
        label="propellant twist (free face vs bond)",
        summary="peak_propellant_twist_rad",
        row=lambda r, s: ("angle", r.bond(s).twist),
        exact=lambda v, s: v.bonds[s][1],
    ),
    OutputSpec(
        key="propellant_interface_torque",
        unit="N·m",
        per_slice=True,
        load=True,
        description="torque carried by the bond of the propellant slice at station {station}",
        label="bond torque",
        row=_bond_torque,
        exact=lambda v, s: v.bonds[s][0],
    ),
    OutputSpec(
        key="propellant_interface_shear_stress",
        unit="Pa",
        per_slice=True,
        load=True,
        description="bond shear stress of the propellant slice at station {station}: its bond torque / "
        "(2 pi a^2 l_s)",
        label="bond shear stress",
        summary="peak_propellant_interface_shear_stress_pa",
        row=_stress_row,
        exact=lambda v, s: v.bonds[s][0] / v.bonds[s][2],
    ),
    OutputSpec(
        key="section_torque",
        unit="N·m",
        per_section=True,
        load=True,
        description="internal torque of the vehicle section {station}: the torque the first station's side "
        "applies to the second's (spring and parallel damper)",
        label="section torque",
        row=lambda r, s: (
            "sum",
            (("angle", s.angle @ r.model.vehicle), ("rate", s.rate @ r.model.vehicle)),
            np.zeros(len(r.signals.inputs)),
        ),
        exact=lambda v, s: v.theta @ s.angle + 1j * v.omega * (v.theta @ s.rate),
    ),
)

#: Port outputs (:mod:`modal_model.statespace.ports`): quantity -> (kind, description at {station}; a twist:
#: minus {other}).
PORT_DESCRIPTIONS = {
    "angle": "vehicle roll angle at station {station}",
    "rate": "vehicle roll rate at station {station}",
    "accel": "vehicle roll acceleration at station {station}",
    "twist": "roll angle at station {station} minus the roll angle at station {other}",
}


def spec(key: str, per_slice: bool | None = None) -> OutputSpec:
    """The spec of a quantity (a per-slice prefix, or a model-level name; `per_slice` picks between the
    two of the same key)."""
    found = [o for o in OUTPUTS if o.key == key and (per_slice is None or o.per_slice == per_slice)]
    if not found:
        raise KeyError(key)
    return found[-1] if per_slice is None else found[0]


def slice_output(prefix: str, station: str) -> str:
    """The name of one slice's output, e.g. ``propellant_twist_36``."""
    return f"{prefix}_{Signals.slice_label(station)}"


@dataclass(frozen=True)
class Output:
    """One output of a model: its name, spec (None for a port), bonded station or port."""

    name: str
    unit: str
    spec: OutputSpec | None = None
    station: str | None = None
    port: OutputPort | None = None
    section: Section | None = None

    @property
    def load(self) -> bool:
        return self.spec is not None and self.spec.load

    @property
    def motion(self) -> bool:
        return self.port.quantity != "twist" if self.port is not None else self.spec.motion

    def description(self, signals: Signals, attach: str) -> str:
        if self.port is not None:
            first, other = self.port.stations[0], self.port.stations[-1]
            return PORT_DESCRIPTIONS[self.port.quantity].format(station=first, other=other) + " (port)"
        station = self.station if self.spec.per_part else signals.input_station
        return self.spec.description.format(station=station, attach=attach)

    @property
    def part(self) -> str | Section | None:
        """What a per-part spec is evaluated for: the slice's station or the section."""
        return self.section if self.section is not None else self.station

    def row(self, rows: Rows) -> OutputRow:
        if self.port is not None:
            first = rows.station(self.port.stations[0])
            if self.port.quantity == "twist":
                return ("angle", first - rows.station(self.port.stations[1]))
            return (self.port.quantity, first)
        return self.spec.row(rows, self.part)

    def exact(self, values: Values) -> np.ndarray:
        if self.port is not None:
            first = values.station(self.port.stations[0])
            if self.port.quantity == "twist":
                return first - values.station(self.port.stations[1])
            power = {"angle": 0, "rate": 1, "accel": 2}[self.port.quantity]
            return (1j * values.omega) ** power * first
        return self.spec.exact(values, self.part)


def model_outputs(signals: Signals, stations: list[str], sections: tuple[Section, ...] = ()) -> list[Output]:
    """Every output of a model whose propellant is bonded at `stations`, in contract order: the
    model-level quantities, each per-slice quantity for every station, the section torques where the
    signals ask for them (`sections`: the vehicle's,
    :func:`modal_model.statespace.sections.vehicle_sections`), then the output ports."""
    labels = [Signals.slice_label(s) for s in stations]
    if len(set(labels)) != len(labels):
        raise InputError("coupling.stations", f"slice output names collide: {', '.join(stations)}")
    out = []
    for o in OUTPUTS:
        if o.per_section:
            if signals.section_torques:
                out += [Output(s.name, o.unit, o, s.label, section=s) for s in sections]
            continue
        for station in stations if o.per_slice else [None]:
            out.append(Output(o.name(signals, station), o.unit, o, station))
    out += [Output(p.name, QUANTITIES[p.quantity], port=p) for p in signals.output_ports]
    inputs = [signals.input, *(p.name for p in signals.input_ports)]
    check_unique([*inputs, *(o.name for o in out)], "ports")
    return out


def output_units(signals: Signals, stations: list[str], sections: tuple[Section, ...] = ()) -> dict[str, str]:
    """Output name -> unit, in contract order."""
    return {o.name: o.unit for o in model_outputs(signals, stations, sections)}


def per_slice_names(prefix: str, stations: list[str]) -> dict[str, str]:
    """Station -> output name of one per-slice quantity."""
    spec(prefix, per_slice=True)  # a per-slice quantity
    return {s: slice_output(prefix, s) for s in stations}


#: The quantities the reports, sweeps and studies show, in that order (model-level or per-slice keys; a
#: per-slice one means its worst slice).
KEY_OUTPUTS = ("propellant_interface_shear_stress", "propellant_twist", "attach_accel")


def names_of(outputs: list[Output] | tuple[Output, ...], key: str) -> dict[str | None, str]:
    """The output names of one quantity: {None: name} for a model-level one, {station: name} for a
    per-slice one (a model-level name wins over a per-slice prefix of the same key)."""
    model_level = [o for o in outputs if o.spec is not None and not o.spec.per_part and o.spec.key == key]
    if model_level or any(o.port is not None and o.name == key for o in outputs):
        return {None: model_level[0].name if model_level else key}
    found = {
        o.station: o.name for o in outputs if o.spec is not None and o.spec.per_part and o.spec.key == key
    }
    if not found:
        raise KeyError(key)
    return found


def worst(outputs, key: str, values: dict[str, np.ndarray]) -> tuple[np.ndarray, list | None]:
    """The largest of one quantity's `values` (output name -> array, all of one shape) elementwise: over
    the slices for a per-slice quantity, with the station it comes from per element (None for a
    model-level quantity)."""
    names = names_of(outputs, key)
    if None in names:
        return np.asarray(values[names[None]]), None
    stations = list(names)
    stack = np.array([np.asarray(values[names[s]]) for s in stations])
    index = stack.argmax(axis=0)
    chosen = np.take_along_axis(stack, index[None, ...], axis=0)[0]
    where = np.vectorize(lambda k: stations[k], otypes=[object])(index)
    return chosen, where.tolist()


def unit_of(outputs, key: str) -> str:
    """The unit of an output or of a per-slice quantity."""
    for o in outputs:
        if o.name == key or (o.spec is not None and o.spec.key == key):
            return o.unit
    raise KeyError(key)


def label_of(key: str) -> str:
    """What figures call a quantity (its key where the table has no label: a port); the model-level one
    where a key is both (as :func:`names_of` reads it)."""
    found = [o for o in OUTPUTS if o.key == key]
    return found[0].label if found else key


#: The summary's quantities in report order: key -> (summary key, label, unit); a per-slice one is the
#: worst slice's.
SUMMARY = {o.key: (o.summary, o.label, o.unit) for o in OUTPUTS if o.summary}
