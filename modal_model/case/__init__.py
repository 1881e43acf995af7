"""Case files: TOML with every dimensional value a string with units, parsed with pint at this edge.

A case is a built-in name (package data in ``modal_model/case/builtin``) or a path. Each section has one
reader (a module here, its keys in a table: :mod:`.keys`), checked for missing and unknown keys (typos are
caught with a suggestion); all values come out in SI. A :class:`Case` holds the parsed values only: its
TOML document is derived from them (:meth:`Case.to_document`), and the models are built elsewhere
(:mod:`modal_model.models`). A new section is one module and one entry of :data:`SECTIONS`.
"""

from __future__ import annotations

import dataclasses
import functools
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ..coupled.damping import Damping
from ..coupled.system import PropellantVehicle, check_coupling_model
from ..errors import InputError
from ..propellant.laws import Materials, PropellantLaw
from ..propellant.shear_modes import HollowCylinder
from ..statespace.ports import Signals, parse_input_port, parse_output_port
from ..statespace.reduction import Reduction
from ..units import temperature_in
from ..vehicle import TorsionVehicle
from . import chug, coupling, damping, dispersion, ports, propellant, reduction, vehicle
from .keys import Key, Table, check_keys

#: The sections in reading order: name -> (module with read/write and its TABLES).
SECTIONS = {
    "propellant": propellant,
    "vehicle": vehicle,
    "coupling": coupling,
    "damping": damping,
    "ports": ports,
    "chug": chug,
    "dispersion": dispersion,
    "reduction": reduction,
}
TOP = Table(
    "",
    "The top level of a case file.",
    (
        Key("title", "free text for reports", kind="string", default="the case's name"),
        Key("description", "free text", kind="string", default='""'),
        *(
            Key(name, module.TABLES[0].meaning, kind="table", required=name == "propellant")
            for name, module in SECTIONS.items()
        ),
    ),
)


def tables() -> tuple[Table, ...]:
    """Every table of the case-file format, top level first (docs/CASE_FILE.md is made from these)."""
    return (TOP, *(t for module in SECTIONS.values() for t in module.TABLES))


def builtin_cases() -> list[str]:
    """Names of the cases that ship with the package."""
    folder = resources.files(__package__) / "builtin"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


@dataclass(frozen=True, eq=False, kw_only=True)
class Case:
    """A parsed case file: its sections' values (SI) and what follows from them.

    Attributes
    ----------
    name : str
        The built-in name, or the file stem for a path.
    title, description : str
    source : str
        Where the case came from (path or ``builtin:NAME``).
    sections : dict
        Section name -> its parsed value (the modules of :data:`SECTIONS`); absent sections are absent.
    """

    name: str
    title: str
    source: str
    description: str = ""
    sections: dict[str, Any] = field(default_factory=dict)

    # ---- what the sections give ----

    @property
    def propellant(self) -> HollowCylinder:
        return self.sections["propellant"].cylinder

    @property
    def materials(self) -> Materials:
        return self.sections["propellant"].materials

    @property
    def temperature(self) -> float | None:
        return self.sections["propellant"].temperature

    @functools.cached_property
    def vehicle(self) -> TorsionVehicle | None:
        """The vehicle *without* the propellant's inertia (None without [vehicle])."""
        section = self.sections.get("vehicle")
        return None if section is None else section.build()

    @functools.cached_property
    def system(self) -> PropellantVehicle | None:
        """Propellant, vehicle and [coupling] together, or None without [vehicle] and [coupling]."""
        c = self.sections.get("coupling")
        if c is None or self.vehicle is None:
            return None
        return PropellantVehicle(
            propellant=self.propellant,
            vehicle=self.vehicle,
            attachments=c.attachments(self.vehicle, self.sections["vehicle"], self.propellant.polar_inertia),
            attachment_radius=c.attachment_radius,
            materials=self.materials,
            coupling_model=c.model,
            bore=c.bore,
            grain_start=c.grain_start,
            solid=c.solid,
        )

    @functools.cached_property
    def signals(self) -> Signals | None:
        """The input and the ports, or None without ``[vehicle] input_station``."""
        section = self.sections.get("vehicle")
        if section is None or self.vehicle is None:
            return None
        signals = section.signals(self.vehicle)
        if signals is None:
            return None
        p = self.sections.get("ports")
        return signals if p is None else signals.with_ports(p.inputs, p.outputs)

    @property
    def damping(self) -> Damping:
        return self.sections.get("damping", Damping())

    @property
    def basis(self) -> str:
        c = self.sections.get("coupling")
        return coupling.DEFAULT_BASIS if c is None else c.basis

    @property
    def reduction(self) -> Reduction:
        """The case's reduction (the default tolerance without [reduction])."""
        return self.sections.get("reduction", Reduction())

    @property
    def chug(self) -> dict[str, float]:
        """The [chug] values the file gives (SI)."""
        section = self.sections.get("chug")
        return {} if section is None else dict(section.values)

    @property
    def dispersion(self) -> dispersion.DispersionSection:
        return self.sections.get("dispersion", dispersion.DispersionSection())

    def require_system(self) -> PropellantVehicle:
        """The coupled system, or :class:`InputError` if the case has no [vehicle] and [coupling]."""
        if self.system is None:
            raise InputError("case", f"case {self.name!r} has no [vehicle] and [coupling] sections")
        return self.system

    def require_signals(self) -> Signals:
        """The input definition, or :class:`InputError` if ``[vehicle] input_station`` is missing."""
        self.require_system()
        if self.signals is None:
            raise InputError(
                "vehicle.input_station", f"case {self.name!r} does not say where the input torque acts"
            )
        return self.signals

    def laws(self) -> dict[str, PropellantLaw]:
        """The propellant laws this case has data for, in report order (those its system takes, where it
        has one: :meth:`PropellantVehicle.laws`)."""
        from ..propellant.laws import available_laws

        system = self.system
        return system.laws() if system is not None else available_laws(self.materials)

    def assumptions(self) -> list[str]:
        """The names of :meth:`laws`."""
        return list(self.laws())

    # ---- changed copies ----

    def with_section(self, name: str, value) -> Case:
        """The case with one section's value replaced (everything that follows from it follows)."""
        return dataclasses.replace(self, sections=self.sections | {name: value})

    def with_temperature(self, temperature: float | str) -> Case:
        """The same case at another temperature: the Prony terms shifted by the case's WLF constants.

        `temperature` with units as in a case file (``"-20 degC"``, ``"253.15 K"``), a pint quantity, or a
        number in K.
        """
        temperature = temperature_in(temperature, "temperature")
        material = self.materials.prony
        if material is None:
            raise InputError("temperature", f"case {self.name!r} has no [propellant.prony] to shift")
        if material.wlf is None:
            raise InputError("temperature", f"case {self.name!r} has no [propellant.prony.wlf] constants")
        material.wlf.shift(temperature)  # refuses a temperature outside the data now
        section = dataclasses.replace(self.sections["propellant"], temperature=temperature)
        return self.with_section("propellant", section)

    def with_coupling_model(self, model: str | None) -> Case:
        """The case with its grain as `model` (None: as the case file says)."""
        if model is None:
            return self
        c = self.sections.get("coupling")
        if c is None:
            raise InputError("coupling.model", f"case {self.name!r} has no [coupling] section")
        return self.with_section("coupling", dataclasses.replace(c, model=check_coupling_model(model)))

    def with_grain_accuracy(self, accuracy: float) -> Case:
        """The case with its solid grain's mesh chosen for `accuracy` (the first ten torsional frequencies'
        relative error, :mod:`modal_model.grain.solid_accuracy`). Refused where the grain is not a solid or
        the case gives its mesh outright."""
        system = self.require_system()
        field = "coupling.solid.accuracy"
        if system.coupling_model != "solid":
            raise InputError(field, f"acts on a solid grain; this case's grain is {system.coupling_model!r}")
        settings = system.solid_settings()
        if settings.mesh_given:
            raise InputError(field, "the case gives the solid's mesh outright ([coupling.solid] *_elements)")
        c = self.sections["coupling"]
        solid = dataclasses.replace(settings, accuracy=accuracy)
        return self.with_section("coupling", dataclasses.replace(c, solid=solid))

    def with_ports(self, inputs: Sequence[str] = (), outputs: Sequence[str] = ()) -> Case:
        """The case with more ports, given as on the command line (``NAME=STATION``,
        ``NAME=QUANTITY:STATION[,STATION]``)."""
        inputs, outputs = ([x] if isinstance(x, str) else x for x in (inputs, outputs))  # one port alone
        if not inputs and not outputs:
            return self
        self.require_signals()
        stations = list(self.vehicle.index)
        old = self.sections.get("ports", ports.PortsSection())
        section = ports.PortsSection(
            old.inputs + tuple(parse_input_port(text, stations) for text in inputs),
            old.outputs + tuple(parse_output_port(text, stations) for text in outputs),
        )
        case = self.with_section("ports", section)
        case.check_signals()
        return case

    def with_reduction(self, value: Reduction | None) -> Case:
        return self if value is None else self.with_section("reduction", value)

    def check_signals(self) -> None:
        """Every signal name once, ports included (InputError otherwise)."""
        if self.system is not None and self.signals is not None:
            from ..statespace.outputs import output_units

            output_units(self.signals, [a.station for a in self.system.attachments])

    # ---- the file ----

    def to_document(self) -> dict[str, Any]:
        """The case as a TOML document (SI values with units): reading it back gives this case."""
        document: dict[str, Any] = {"title": self.title}
        if self.description:
            document["description"] = self.description
        for name, module in SECTIONS.items():
            if name in self.sections:
                document[name] = module.write(self.sections[name])
        return document


def read_document(case: str | Path) -> tuple[str, str, dict[str, Any]]:
    """Locate and parse a case: returns (name, source, TOML document)."""
    text = str(case)
    if text in builtin_cases():
        resource = resources.files(__package__) / "builtin" / f"{text}.toml"
        name, source, raw = text, f"builtin:{text}", resource.read_bytes()
    else:
        path = Path(text)
        if not path.is_file():
            raise InputError(
                "case", f"no built-in case or file named {text!r} (built-in: {', '.join(builtin_cases())})"
            )
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise InputError("case", f"cannot read {text!r}: {exc.strerror}") from None
        name, source = path.stem, str(path)
    try:
        document = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError("case", f"{source} is not valid TOML: {exc}") from None
    return name, source, document


def load_case(case: str | Path) -> Case:
    """Load a built-in case by name, or a case file by path.

    Parameters
    ----------
    case : str or Path
        A built-in name (:func:`builtin_cases`) or a TOML file (docs/CASE_FILE.md).

    Returns
    -------
    Case

    Raises
    ------
    InputError
        For a missing file, invalid TOML, missing or unknown keys, values without units, wrong
        dimensions, NaN or non-positive values, Ri >= R0, ... (one line naming the field).
    """
    return case_from_document(*read_document(case))


def case_from_document(name: str, source: str, document: dict[str, Any]) -> Case:
    """The :class:`Case` of a parsed TOML document (what :func:`load_case` reads), with every check.

    Dispersion studies build one per sample from a copy of a case's document with one field changed, so that
    a sampled value passes the same validation as a value in a case file.
    """
    TOP.check(document)
    title = document.get("title", name)
    if not isinstance(title, str):
        raise InputError("title", f"must be a string; got {title!r}")
    description = document.get("description", "")
    if not isinstance(description, str):
        raise InputError("description", f"must be a string; got {description!r}")
    folder = None if source.startswith("builtin:") else Path(source).parent
    sections: dict[str, Any] = {}
    if "vehicle" in document:
        sections["vehicle"] = vehicle.read(document["vehicle"], folder)
    span = None
    if "coupling" in document:  # first: its bore, where it gives one, is the grain's geometry
        if "vehicle" not in sections:
            raise InputError("coupling", "needs a [vehicle] section")
        outer, length, inner = propellant.envelope(document["propellant"])
        sections["coupling"] = coupling.read(document["coupling"], outer, length, inner)
        span = sections["coupling"].bore_span(length)
    sections["propellant"] = propellant.read(document["propellant"], folder, span)
    if "damping" in document:
        sections["damping"] = damping.read(document["damping"])
    if "ports" in document:
        v = sections.get("vehicle")
        if v is None or v.input_station is None:
            raise InputError("ports", "needs [vehicle] input_station (the default input comes first)")
        sections["ports"] = ports.read(document["ports"], list(v.build().index))
    for section in ("chug", "dispersion", "reduction"):
        if section in document:
            sections[section] = SECTIONS[section].read(document[section])
    case = Case(name=name, title=title, source=source, description=description, sections=sections)
    _ = case.system  # attachments, shares and the grain's span checked now
    case.laws()  # every law's data checked now (e.g. a temperature outside the WLF data)
    case.check_signals()
    return case


__all__ = [
    "SECTIONS",
    "Case",
    "builtin_cases",
    "case_from_document",
    "check_keys",
    "load_case",
    "read_document",
    "tables",
]
