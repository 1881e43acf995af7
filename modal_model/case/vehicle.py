"""``[vehicle]``: the lumped torsion vehicle, given as a station table (``stations``, ``springs``,
``dampers``) or as a uniform shaft (``[vehicle.shaft]``), or both, or read from a NASTRAN deck (``bdf``:
:mod:`modal_model.nastran.stick`), plus ``lumped`` inertias and where the input torque acts. Each format
has its own reader."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, did_you_mean
from ..statespace.ports import Signals
from ..units import parse_quantity, registry
from ..vehicle import Damper, Spring, Station, TorsionVehicle, uniform_shaft
from .keys import Key, Table, check_keys, quantity, si

VEHICLE = Table(
    "vehicle",
    "The vehicle without the propellant's inertia: a lumped torsion model, free-free.",
    (
        Key("stations", "the station table", kind="array of tables"),
        Key("springs", "torsion springs between stations", kind="array of tables"),
        Key("dampers", "discrete dampers between stations", kind="array of tables"),
        Key("shaft", "a uniform shaft lumped on a mesh (instead of or besides the table)", kind="table"),
        Key("lumped", "inertias added at stations", kind="array of tables"),
        Key(
            "bdf",
            "a NASTRAN bulk data deck with the vehicle's torsion stick (instead of stations, springs, "
            "dampers and shaft), relative to the case file; its stations are named by grid or SPOINT id",
            kind="string",
            default="none",
        ),
        Key("axis", "the deck's roll axis (basic system)", kind="string", default="x", allowed="x, y, z"),
        Key(
            "length_unit",
            "the deck's length unit (with bdf; force follows, time is seconds)",
            kind="string",
            default="required with bdf",
            allowed='a pint length: "m", "mm", "in"',
        ),
        Key(
            "mass_unit",
            "the deck's mass unit (with bdf)",
            kind="string",
            default="required with bdf",
            allowed='a pint mass: "kg", "Mg", "lbf*s**2/in"',
        ),
        Key(
            "input_station",
            "where the input torque acts",
            kind="string",
            default="no input (no state space, FMU or comparison)",
        ),
        Key(
            "input_name",
            "the input's name: <name>_torque in, <name>_angle out",
            kind="string",
            default="booster",
            allowed="an identifier",
        ),
    ),
)
STATION = Table(
    "vehicle.stations[]",
    "One station.",
    (
        Key("name", "unique name", kind="string", required=True),
        Key("x", "axial position", "m", required=True),
        Key("inertia", "roll inertia without propellant", "kg*m**2", required=True),
        Key(
            "inertia_with_propellant",
            "with propellant: the difference is the station's share of the propellant (several slices)",
            "kg*m**2",
        ),
    ),
)
SPRING = Table(
    "vehicle.springs[]",
    "A torsion spring.",
    (
        Key("between", "two station names", kind="array", required=True),
        Key("stiffness", "torsional stiffness", "N*m/rad", required=True),
    ),
)
DAMPER = Table(
    "vehicle.dampers[]",
    "A discrete torsion damper.",
    (
        Key("between", "two station names", kind="array", required=True),
        Key("coefficient", "damping coefficient", "N*m*s/rad", required=True),
    ),
)
SHAFT = Table(
    "vehicle.shaft",
    "A uniform solid shaft, x from 0 to its length, lumped on equal elements (every named station a node).",
    (
        Key("length", "shaft length", "m", required=True),
        Key("diameter", "shaft diameter", "m", required=True),
        Key("density", "mass density", "kg/m**3", required=True),
        Key("shear_modulus", "shear modulus", "Pa", required=True),
        Key("element_length", "longest element", "m", required=True),
        Key("stations", "named stations: { name = x, ... }", kind="table of names", default="none"),
    ),
)
LUMPED = Table(
    "vehicle.lumped[]",
    "An inertia added at a station.",
    (
        Key("station", "station name", kind="string", required=True),
        Key("inertia", "added roll inertia", "kg*m**2", required=True),
    ),
)
TABLES = (VEHICLE, STATION, SPRING, DAMPER, SHAFT, LUMPED)


@dataclass(frozen=True, kw_only=True)
class ShaftSpec:
    length: float
    diameter: float
    density: float
    shear_modulus: float
    element_length: float
    stations: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True, kw_only=True)
class DeckSpec:
    """``bdf``, ``axis``, ``length_unit``, ``mass_unit``: where the stick comes from and in what units."""

    path: str
    axis: str
    length_unit: str
    mass_unit: str

    def read(self):
        """The :class:`~modal_model.nastran.stick.StickModel` (read once per file version)."""
        return _read_stick(self, Path(self.path).stat().st_mtime_ns)


@functools.lru_cache(maxsize=8)
def _read_stick(spec: DeckSpec, _version: int):
    from ..nastran.stick import DeckUnits, read_stick

    length = registry().Quantity(1.0, spec.length_unit).to("m").magnitude
    mass = registry().Quantity(1.0, spec.mass_unit).to("kg").magnitude
    return read_stick(spec.path, spec.axis, DeckUnits(length, mass * length**2))


@dataclass(frozen=True, kw_only=True)
class VehicleSection:
    """The parsed ``[vehicle]`` (SI); :meth:`build` gives the model."""

    stations: tuple[Station, ...] = ()
    with_propellant: tuple[tuple[str, float], ...] = ()
    springs: tuple[Spring, ...] = ()
    dampers: tuple[Damper, ...] = ()
    shaft: ShaftSpec | None = None
    lumped: tuple[tuple[str, float], ...] = ()
    input_station: str | None = None
    input_name: str = "booster"
    deck: DeckSpec | None = None

    def build(self) -> TorsionVehicle:
        """The vehicle model (without the propellant's inertia)."""
        if self.deck is not None:
            return self._with_lumped(self.deck.read().vehicle)
        stations, springs = list(self.stations), list(self.springs)
        if self.shaft is not None:
            s = self.shaft
            more, links = uniform_shaft(
                s.length, s.diameter, s.density, s.shear_modulus, s.element_length, dict(s.stations)
            )
            stations += more
            springs += links
        return self._with_lumped(TorsionVehicle(tuple(stations), tuple(springs), self.dampers))

    def _with_lumped(self, vehicle: TorsionVehicle) -> TorsionVehicle:
        added: dict[str, float] = {}
        for station, inertia in self.lumped:
            added[station] = added.get(station, 0.0) + inertia
        return vehicle.with_added_inertia(added) if added else vehicle

    def signals(self, vehicle: TorsionVehicle) -> Signals | None:
        if self.input_station is None:
            return None
        if self.input_station not in vehicle.index:
            if self.deck is not None and self.input_station in self.deck.read().condensed:
                raise InputError(
                    "vehicle.input_station",
                    f"grid {self.input_station} has no roll inertia and was condensed out of the stick: "
                    "give it an inertia (CONM2) or name a grid with one",
                )
            raise InputError(
                "vehicle.input_station",
                f"unknown station {self.input_station!r}{did_you_mean(self.input_station, vehicle.index)}",
            )
        return Signals(self.input_station, self.input_name)


def _entries(table: dict, key: str) -> list:
    value = table.get(key, [])
    if not isinstance(value, list):
        raise InputError(f"vehicle.{key}", "must be an array of tables")
    return value


def _pair(entry: dict, where: str) -> tuple[str, str]:
    pair = entry["between"]
    if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(x, str) for x in pair)):
        raise InputError(f"{where}.between", f"must be two station names; got {pair!r}")
    return pair[0], pair[1]


def _station_table(table: dict) -> tuple[tuple[Station, ...], tuple[tuple[str, float], ...]]:
    stations, with_propellant = [], []
    for k, entry in enumerate(_entries(table, "stations")):
        w = f"vehicle.stations[{k}]"
        entry = STATION.check(entry, w)
        name = entry["name"]
        if not isinstance(name, str) or not name:
            raise InputError(f"{w}.name", f"must be a non-empty string; got {name!r}")
        x = quantity(entry, "x", "m", w, positive=False)
        stations.append(Station(name, x, quantity(entry, "inertia", "kg*m**2", w)))
        if "inertia_with_propellant" in entry:
            with_propellant.append((name, quantity(entry, "inertia_with_propellant", "kg*m**2", w)))
    return tuple(stations), tuple(with_propellant)


def _shaft(table: object) -> ShaftSpec:
    w = SHAFT.path
    shaft = SHAFT.check(table)
    named = shaft.get("stations", {})
    named = check_keys(named, f"{w}.stations", set(), set(named) if isinstance(named, dict) else set())
    units = {
        "length": "m",
        "diameter": "m",
        "density": "kg/m**3",
        "shear_modulus": "Pa",
        "element_length": "m",
    }
    positions = tuple(
        (n, parse_quantity(v, "m", f"{w}.stations.{n}", positive=False)) for n, v in named.items()
    )
    return ShaftSpec(**{k: quantity(shaft, k, u, w) for k, u in units.items()}, stations=positions)


def _unit(table: dict, key: str, dimension: str) -> str:
    text = table.get(key)
    if text is None:
        raise InputError(f"vehicle.{key}", "is required with bdf: the deck's units (NASTRAN has none)")
    try:
        unit = registry().Unit(text) if isinstance(text, str) else None
    except Exception:  # pint's parse errors have no common base
        unit = None
    if unit is None or unit.dimensionality != registry().get_dimensionality(dimension):
        raise InputError(
            f"vehicle.{key}", f"must be a unit of {dimension[1:-1]} such as {_EXAMPLE[key]}; got {text!r}"
        )
    return text


_EXAMPLE = {"length_unit": '"m" or "in"', "mass_unit": '"kg" or "lbf*s**2/in"'}


def _deck(table: dict, folder: Path | None) -> DeckSpec | None:
    if "bdf" not in table:
        for key in ("axis", "length_unit", "mass_unit"):
            if key in table:
                raise InputError(f"vehicle.{key}", "only with bdf (the deck's axis and units)")
        return None
    mixed = [k for k in ("stations", "springs", "dampers", "shaft") if k in table]
    if mixed:
        raise InputError(
            f"vehicle.{mixed[0]}",
            "the deck (bdf) gives the vehicle: leave out stations, springs, "
            "dampers and shaft (lumped inertias may be added)",
        )
    name = table["bdf"]
    if not isinstance(name, str) or not name:
        raise InputError("vehicle.bdf", f"must be a file name; got {name!r}")
    if folder is None:
        raise InputError("vehicle.bdf", "a built-in case cannot name a deck")
    path = (folder / name).resolve()
    if not path.is_file():
        raise InputError("vehicle.bdf", f"no file {name!r} next to the case file ({folder})")
    axis = table.get("axis", "x")
    if axis not in ("x", "y", "z"):
        raise InputError("vehicle.axis", f"must be one of x, y, z; got {axis!r}")
    return DeckSpec(
        path=str(path),
        axis=axis,
        length_unit=_unit(table, "length_unit", "[length]"),
        mass_unit=_unit(table, "mass_unit", "[mass]"),
    )


def read(table: object, folder: Path | None = None) -> VehicleSection:
    """``[vehicle]``: the station table, the shaft or the deck each by their own reader, then what joins
    them; `folder` is the case file's (a deck is named relative to it)."""
    table = VEHICLE.check(table)
    deck = _deck(table, folder)
    stations, with_propellant = _station_table(table)
    springs = []
    for k, entry in enumerate(_entries(table, "springs")):
        w = f"vehicle.springs[{k}]"
        entry = SPRING.check(entry, w)
        springs.append(Spring(*_pair(entry, w), quantity(entry, "stiffness", "N*m/rad", w)))
    dampers = []
    for k, entry in enumerate(_entries(table, "dampers")):
        w = f"vehicle.dampers[{k}]"
        entry = DAMPER.check(entry, w)
        dampers.append(
            Damper(*_pair(entry, w), quantity(entry, "coefficient", "N*m*s/rad", w, positive=False))
        )
    lumped = []
    for k, entry in enumerate(_entries(table, "lumped")):
        w = f"vehicle.lumped[{k}]"
        entry = LUMPED.check(entry, w)
        lumped.append((entry["station"], quantity(entry, "inertia", "kg*m**2", w)))
    name = table.get("input_name", "booster")
    if not (isinstance(name, str) and name.isidentifier()):
        raise InputError("vehicle.input_name", f"must be an identifier such as 'booster'; got {name!r}")
    station = table.get("input_station")
    if station is not None and not isinstance(station, str):
        raise InputError("vehicle.input_station", f"must be a station name; got {station!r}")
    section = VehicleSection(
        stations=stations,
        with_propellant=with_propellant,
        springs=tuple(springs),
        dampers=tuple(dampers),
        shaft=_shaft(table["shaft"]) if "shaft" in table else None,
        lumped=tuple(lumped),
        input_station=station,
        input_name=name,
        deck=deck,
    )
    section.signals(section.build())  # every station named exists, the network is connected
    return section


def write(section: VehicleSection) -> dict:
    with_propellant = dict(section.with_propellant)
    out: dict = {}
    if section.input_station is not None:
        out["input_station"] = section.input_station
    out["input_name"] = section.input_name
    if section.deck is not None:
        d = section.deck
        out |= {"bdf": d.path, "axis": d.axis, "length_unit": d.length_unit, "mass_unit": d.mass_unit}
    if section.stations:
        out["stations"] = [
            {"name": s.name, "x": si(s.position, "m"), "inertia": si(s.inertia, "kg*m^2")}
            | (
                {"inertia_with_propellant": si(with_propellant[s.name], "kg*m^2")}
                if s.name in with_propellant
                else {}
            )
            for s in section.stations
        ]
    if section.springs:
        out["springs"] = [
            {"between": [s.a, s.b], "stiffness": si(s.stiffness, "N*m/rad")} for s in section.springs
        ]
    if section.dampers:
        out["dampers"] = [
            {"between": [d.a, d.b], "coefficient": si(d.coefficient, "N*m*s/rad")} for d in section.dampers
        ]
    if section.shaft is not None:
        s = section.shaft
        out["shaft"] = {
            "length": si(s.length, "m"),
            "diameter": si(s.diameter, "m"),
            "density": si(s.density, "kg/m^3"),
            "shear_modulus": si(s.shear_modulus, "Pa"),
            "element_length": si(s.element_length, "m"),
            "stations": {n: si(x, "m") for n, x in s.stations},
        }
    if section.lumped:
        out["lumped"] = [{"station": n, "inertia": si(i, "kg*m^2")} for n, i in section.lumped]
    return out
