"""Case files: TOML with every dimensional value a string with units, parsed with pint at this edge.

A case is a built-in name (package data in ``modal_model/cases``) or a path. Each section is checked for
missing and unknown keys (typos are caught with a suggestion); all values come out in SI.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from .damping import UNDAMPED, Damping
from .errors import InputError
from .grain import BoreProfile
from .ports import parse_input_port, parse_output_port, ports_from_table
from .prony import (
    WLF,
    PronyMaterial,
    PronySeries,
    check_band,
    fit_prony,
    read_master_curve,
    storage_law_data,
)
from .propellant import HollowCylinder
from .statespace import Signals, TorsionStateSpace, output_units, to_statespace
from .system import DEFAULT_BASIS, Attachment, Basis, PropellantVehicle, check_basis
from .units import parse_quantity, parse_temperature, require_finite
from .vehicle import Damper, Spring, Station, TorsionVehicle, uniform_shaft
from .viscoelastic import ViscoelasticModulus

#: Top-level keys a case file may hold. ``chug`` (the input signal) is read by the response layer from
#: ``Case.document``; it is listed here so that one check covers the whole file.
TOP_LEVEL_KEYS = frozenset(
    {"title", "description", "propellant", "vehicle", "coupling", "damping", "chug", "dispersion", "ports"}
)


def builtin_cases() -> list[str]:
    """Names of the cases that ship with the package."""
    folder = resources.files(__package__) / "cases"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


@dataclass(frozen=True, eq=False)
class Case:
    """A parsed case file.

    Attributes
    ----------
    name : str
        The built-in name, or the file stem for a path.
    title : str
        Free text from the file (``title``), or the name.
    source : str
        Where the case came from (path or ``builtin:NAME``).
    propellant : HollowCylinder
        The ``[propellant]`` section.
    viscoelastic : ViscoelasticModulus or None
        The ``[propellant.viscoelastic]`` section, if present.
    vehicle : TorsionVehicle or None
        The ``[vehicle]`` section: the vehicle *without* the propellant's inertia.
    tabulated_with_propellant : dict
        Station -> inertia [kg·m²] of the table's with-propellant column, where it differs.
    system : PropellantVehicle or None
        Propellant, vehicle and ``[coupling]`` together, when all three are present.
    signals : Signals or None
        The input station and signal name (``[vehicle] input_station``, ``input_name``).
    damping : Damping
        The ``[damping]`` section (all zero when absent).
    basis : {"fixed-interface", "free-free"}
        ``[coupling] basis``: the propellant's component basis (default fixed-interface).
    prony : PronyMaterial or None
        The ``[propellant.prony]`` section (terms at the reference temperature, fit, WLF, temperature).
    document : dict
        The raw TOML document, for sections read by other layers.
    """

    name: str
    title: str
    source: str
    propellant: HollowCylinder
    viscoelastic: ViscoelasticModulus | None
    vehicle: TorsionVehicle | None = None
    tabulated_with_propellant: dict[str, float] = field(default_factory=dict)
    system: PropellantVehicle | None = None
    signals: Signals | None = None
    damping: Damping = field(default_factory=Damping)
    basis: Basis = DEFAULT_BASIS
    prony: PronyMaterial | None = None
    document: dict[str, Any] = field(default_factory=dict, repr=False)

    def require_system(self) -> PropellantVehicle:
        """The coupled system, or :class:`InputError` if the case has no [vehicle] and [coupling]."""
        if self.system is None:
            raise InputError("case", f"case {self.name!r} has no [vehicle] and [coupling] sections")
        return self.system

    def assumptions(self) -> list[str]:
        """The propellant assumptions this case has data for, in report order."""
        have = {"viscoelastic": self.viscoelastic is not None, "prony": self.prony is not None}
        return [a for a in ("elastic", "viscoelastic", "prony", "rigid") if have.get(a, True)]

    def with_temperature(self, temperature: float) -> Case:
        """The same case at another temperature [K]: the Prony terms shifted by the case's WLF constants."""
        if self.prony is None:
            raise InputError("--temperature", f"case {self.name!r} has no [propellant.prony] to shift")
        if self.prony.wlf is None:
            raise InputError("--temperature", f"case {self.name!r} has no [propellant.prony.wlf] constants")
        material = dataclasses.replace(self.prony, temperature=temperature)
        system = None if self.system is None else dataclasses.replace(self.system, prony=material.at())
        return dataclasses.replace(self, prony=material, system=system)

    def statespace(
        self,
        assumption: str,
        *,
        undamped: bool = False,
        basis: Basis | None = None,
        propellant_modes: int | None = None,
        vehicle_modes: int | None = None,
        max_modes: int | None = None,
        cutoff_hz: float | None = None,
        rigid_roll: str = "keep",
    ) -> TorsionStateSpace:
        """The case's state-space model for one assumption, with its ``[damping]`` unless `undamped`.

        `basis` overrides the case's ``[coupling] basis``; the other arguments are those of
        :func:`modal_model.statespace.to_statespace`.
        """
        return to_statespace(
            self.require_system(),
            assumption,
            self.require_signals(),
            UNDAMPED if undamped else self.damping,
            basis=self.basis if basis is None else basis,
            propellant_modes=propellant_modes,
            vehicle_modes_count=vehicle_modes,
            max_modes=max_modes,
            cutoff_hz=cutoff_hz,
            rigid_roll=rigid_roll,
        )

    def with_coupling_model(self, model: str | None) -> Case:
        """The case with its grain as `model` ("slices" or "continuum", ``--coupling-model``); None: as
        the case file says. Written into the document too, for anything rebuilt from it."""
        if model is None or self.system is None or model == self.system.coupling_model:
            return self
        from .system import check_coupling_model

        try:
            check_coupling_model(model)
        except InputError as exc:
            raise InputError("--coupling-model", exc.message) from None
        document = copy.deepcopy(self.document)
        document["coupling"]["model"] = model
        return dataclasses.replace(
            self, system=dataclasses.replace(self.system, coupling_model=model), document=document
        )

    def with_ports(self, inputs: Sequence[str] = (), outputs: Sequence[str] = ()) -> Case:
        """The case with more ports, given as on the command line (``--input-port NAME=STATION``,
        ``--output-port NAME=QUANTITY:STATION[,STATION]``); they are written into the document too, so that
        anything rebuilt from it (dispersion samples) has them."""
        if not inputs and not outputs:
            return self
        signals = self.require_signals()
        stations = list(self.require_system().vehicle.index)
        added_in = tuple(parse_input_port(text, stations) for text in inputs)
        added_out = tuple(parse_output_port(text, stations) for text in outputs)
        signals = signals.with_ports(added_in, added_out)
        output_units(signals, self.require_system())  # names unique among all signals
        document = copy.deepcopy(self.document)
        table = document.setdefault("ports", {})
        table.setdefault("input", []).extend({"name": q.name, "station": q.station} for q in added_in)
        table.setdefault("output", []).extend(
            {"name": q.name, "quantity": q.quantity, "stations": list(q.stations)} for q in added_out
        )
        return dataclasses.replace(self, signals=signals, document=document)

    def require_signals(self) -> Signals:
        """The input definition, or :class:`InputError` if ``[vehicle] input_station`` is missing."""
        self.require_system()
        if self.signals is None:
            raise InputError(
                "vehicle.input_station", f"case {self.name!r} does not say where the input torque acts"
            )
        return self.signals


def check_keys(table: object, where: str, required: set[str], optional: set[str] = frozenset()) -> dict:
    """Check a TOML table for missing and unknown keys; return it.

    Raises
    ------
    InputError
        Naming the first missing or unknown key, with a suggestion for likely typos.
    """
    if not isinstance(table, dict):
        raise InputError(where, f"must be a table ([{where}]); got {type(table).__name__}")
    allowed = required | optional
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise InputError(
                f"{where}.{key}" if where else key,
                f"unknown key{hint} (allowed: {', '.join(sorted(allowed))})",
            )
    for key in sorted(required):
        if key not in table:
            raise InputError(f"{where}.{key}" if where else key, "missing (required)")
    return table


def read_document(case: str | Path) -> tuple[str, str, dict[str, Any]]:
    """Locate and parse a case: returns (name, source, TOML document)."""
    text = str(case)
    if text in builtin_cases():
        resource = resources.files(__package__) / "cases" / f"{text}.toml"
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


def _propellant(table: object) -> tuple[HollowCylinder, ViscoelasticModulus | None]:
    keys = {"outer_radius", "inner_radius", "length", "density", "shear_modulus"}
    table = check_keys(table, "propellant", keys, {"viscoelastic", "prony", "temperature"})
    units = {
        "outer_radius": "m",
        "inner_radius": "m",
        "length": "m",
        "density": "kg/m**3",
        "shear_modulus": "Pa",
    }
    values = {k: parse_quantity(table[k], units[k], f"propellant.{k}") for k in keys}
    if values["inner_radius"] >= values["outer_radius"]:
        raise InputError(
            "propellant.inner_radius",
            f"must be smaller than outer_radius ({table['inner_radius']} >= {table['outer_radius']})",
        )
    cylinder = HollowCylinder(**values)
    if "viscoelastic" not in table:
        return cylinder, None
    where = "propellant.viscoelastic"
    visco = check_keys(
        table["viscoelastic"],
        where,
        {"storage_coefficient", "storage_exponent"},
        {"loss_coefficient", "loss_exponent"},
    )
    kappa = require_finite(
        visco["storage_exponent"], f"{where}.storage_exponent", positive=False, minimum=0.0
    )
    epsilon = require_finite(
        visco.get("loss_exponent", 0.0), f"{where}.loss_exponent", positive=False, minimum=0.0
    )
    k1 = parse_quantity(visco["storage_coefficient"], f"Pa*s**{kappa}", f"{where}.storage_coefficient")
    k2 = (
        parse_quantity(
            visco["loss_coefficient"], f"Pa*s**{epsilon}", f"{where}.loss_coefficient", positive=False
        )
        if "loss_coefficient" in visco
        else 0.0
    )
    if k2 < 0.0:
        raise InputError(f"{where}.loss_coefficient", f"must be >= 0; got {visco['loss_coefficient']!r}")
    return cylinder, ViscoelasticModulus(k1, kappa, k2, epsilon)


PRONY_SOURCES = ("terms", "fit", "master_curve")


def _wlf(table: object, where: str) -> WLF:
    table = check_keys(table, where, {"c1", "c2", "reference_temperature", "valid_range"})
    span = table["valid_range"]
    if not (isinstance(span, list) and len(span) == 2):
        raise InputError(
            f"{where}.valid_range", f'must be two temperatures, e.g. ["-40 degC", "60 degC"]; got {span!r}'
        )
    return WLF(
        require_finite(table["c1"], f"{where}.c1"),
        parse_quantity(table["c2"], "K", f"{where}.c2"),
        parse_temperature(table["reference_temperature"], f"{where}.reference_temperature"),
        tuple(parse_temperature(t, f"{where}.valid_range") for t in span),
    )


def _prony(
    table: dict, cylinder: HollowCylinder, visco: ViscoelasticModulus | None, folder: Path | None
) -> PronyMaterial | None:
    """``[propellant.prony]``: explicit terms, a fit to the storage law, or to a measured master curve."""
    temperature = (
        parse_temperature(table["temperature"], "propellant.temperature") if "temperature" in table else None
    )
    if "prony" not in table:
        return None
    where = "propellant.prony"
    prony = check_keys(
        table["prony"],
        where,
        set(),
        {"long_term_modulus", "terms", "fit", "band", "terms_per_decade", "master_curve", "wlf"},
    )
    given = [k for k in PRONY_SOURCES if k in prony]
    if len(given) != 1:
        raise InputError(
            where, "give exactly one of terms (with long_term_modulus), fit = 'storage-law', master_curve"
        )
    band = None
    if "band" in prony:
        span = prony["band"]
        if not (isinstance(span, list) and len(span) == 2):
            raise InputError(
                f"{where}.band", f'must be two frequencies, e.g. ["1 Hz", "3000 Hz"]; got {span!r}'
            )
        band = check_band(tuple(parse_quantity(v, "Hz", f"{where}.band") for v in span), f"{where}.band")
    per_decade = require_finite(prony.get("terms_per_decade", 2.0), f"{where}.terms_per_decade")
    fit = None
    if given == ["terms"]:
        if "long_term_modulus" not in prony:
            raise InputError(f"{where}.long_term_modulus", "missing (required with terms)")
        terms = prony["terms"]
        if not isinstance(terms, list) or not terms:
            raise InputError(f"{where}.terms", "must be a non-empty array of { modulus = ..., time = ... }")
        moduli, times = [], []
        for k, term in enumerate(terms):
            w = f"{where}.terms[{k}]"
            term = check_keys(term, w, {"modulus", "time"})
            modulus = parse_quantity(term["modulus"], "Pa", f"{w}.modulus", positive=False)
            if modulus < 0.0:
                raise InputError(f"{w}.modulus", f"must be >= 0; got {term['modulus']!r}")
            moduli.append(modulus)
            times.append(parse_quantity(term["time"], "s", f"{w}.time"))
        series = PronySeries(
            parse_quantity(prony["long_term_modulus"], "Pa", f"{where}.long_term_modulus", positive=False),
            tuple(moduli),
            tuple(times),
        )
    elif given == ["fit"]:
        if prony["fit"] != "storage-law":
            raise InputError(f"{where}.fit", f"only 'storage-law' can be fitted; got {prony['fit']!r}")
        if visco is None:
            raise InputError(f"{where}.fit", "fitting the storage law needs [propellant.viscoelastic]")
        if band is None:
            raise InputError(f"{where}.band", "missing (required with fit = 'storage-law')")
        loss = visco.loss if visco.loss_coefficient > 0.0 else None
        f, storage, loss_data = storage_law_data(cylinder.shear_modulus, visco.storage, loss, band)
        fit = fit_prony(
            f, storage, loss_data, terms_per_decade=per_decade, source="storage law (eqs 2-37, 2-38)"
        )
        series = fit.series
    else:
        name = prony["master_curve"]
        if not isinstance(name, str) or not name:
            raise InputError(f"{where}.master_curve", f"must be a file name; got {name!r}")
        path = (folder / name) if folder is not None and not Path(name).is_absolute() else Path(name)
        f, storage, loss_data = read_master_curve(path)
        fit = fit_prony(f, storage, loss_data, band_hz=band, terms_per_decade=per_decade, source=path.name)
        series = fit.series
    wlf = _wlf(prony["wlf"], f"{where}.wlf") if "wlf" in prony else None
    material = PronyMaterial(series, fit, wlf, temperature)
    material.at()  # refuses a temperature outside the WLF data range now, naming the field
    return material


def _entries(table: dict, key: str, where: str) -> list:
    value = table.get(key, [])
    if not isinstance(value, list):
        raise InputError(f"{where}.{key}", "must be an array of tables")
    return value


def _pair(entry: dict, where: str) -> tuple[str, str]:
    pair = entry["between"]
    if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(x, str) for x in pair)):
        raise InputError(f"{where}.between", f"must be two station names; got {pair!r}")
    return pair[0], pair[1]


def _vehicle(table: object) -> tuple[TorsionVehicle, dict[str, float]]:
    where = "vehicle"
    table = check_keys(
        table,
        where,
        set(),
        {"stations", "springs", "dampers", "shaft", "lumped", "input_station", "input_name"},
    )
    stations: list[Station] = []
    springs: list[Spring] = []
    with_propellant: dict[str, float] = {}
    for k, entry in enumerate(_entries(table, "stations", where)):
        w = f"{where}.stations[{k}]"
        entry = check_keys(entry, w, {"name", "x", "inertia"}, {"inertia_with_propellant"})
        name = entry["name"]
        if not isinstance(name, str) or not name:
            raise InputError(f"{w}.name", f"must be a non-empty string; got {name!r}")
        inertia = parse_quantity(entry["inertia"], "kg*m**2", f"{w}.inertia")
        stations.append(Station(name, parse_quantity(entry["x"], "m", f"{w}.x", positive=False), inertia))
        if "inertia_with_propellant" in entry:
            with_propellant[name] = parse_quantity(
                entry["inertia_with_propellant"], "kg*m**2", f"{w}.inertia_with_propellant"
            )
    if "shaft" in table:
        w = f"{where}.shaft"
        shaft = check_keys(
            table["shaft"],
            w,
            {"length", "diameter", "density", "shear_modulus", "element_length"},
            {"stations"},
        )
        named = check_keys(shaft.get("stations", {}), f"{w}.stations", set(), set(shaft.get("stations", {})))
        positions = {n: parse_quantity(v, "m", f"{w}.stations.{n}", positive=False) for n, v in named.items()}
        shaft_stations, shaft_springs = uniform_shaft(
            parse_quantity(shaft["length"], "m", f"{w}.length"),
            parse_quantity(shaft["diameter"], "m", f"{w}.diameter"),
            parse_quantity(shaft["density"], "kg/m**3", f"{w}.density"),
            parse_quantity(shaft["shear_modulus"], "Pa", f"{w}.shear_modulus"),
            parse_quantity(shaft["element_length"], "m", f"{w}.element_length"),
            positions,
        )
        stations += shaft_stations
        springs += shaft_springs
    for k, entry in enumerate(_entries(table, "springs", where)):
        w = f"{where}.springs[{k}]"
        entry = check_keys(entry, w, {"between", "stiffness"})
        springs.append(
            Spring(*_pair(entry, w), parse_quantity(entry["stiffness"], "N*m/rad", f"{w}.stiffness"))
        )
    dampers = []
    for k, entry in enumerate(_entries(table, "dampers", where)):
        w = f"{where}.dampers[{k}]"
        entry = check_keys(entry, w, {"between", "coefficient"})
        dampers.append(
            Damper(
                *_pair(entry, w),
                parse_quantity(entry["coefficient"], "N*m*s/rad", f"{w}.coefficient", positive=False),
            )
        )
    added: dict[str, float] = {}
    for k, entry in enumerate(_entries(table, "lumped", where)):
        w = f"{where}.lumped[{k}]"
        entry = check_keys(entry, w, {"station", "inertia"})
        added[entry["station"]] = added.get(entry["station"], 0.0) + parse_quantity(
            entry["inertia"], "kg*m**2", f"{w}.inertia"
        )
    vehicle = TorsionVehicle(tuple(stations), tuple(springs), tuple(dampers))
    if added:
        vehicle = vehicle.with_added_inertia(added)
    return vehicle, with_propellant


def _signals(table: dict, vehicle: TorsionVehicle) -> Signals | None:
    if "input_station" not in table:
        return None
    station = table["input_station"]
    if station not in vehicle.index:
        raise InputError("vehicle.input_station", f"unknown station {station!r}")
    name = table.get("input_name", "booster")
    if not (isinstance(name, str) and name.isidentifier()):
        raise InputError("vehicle.input_name", f"must be an identifier such as 'booster'; got {name!r}")
    return Signals(station, name)


def _damping(table: object) -> Damping:
    where = "damping"
    table = check_keys(
        table,
        where,
        set(),
        {
            "vehicle_ratio",
            "propellant",
            "propellant_ratio",
            "propellant_viscosity",
            "propellant_coefficients",
            "discrete_dampers",
        },
    )
    coefficients = table.get("propellant_coefficients", [])
    if not isinstance(coefficients, list):
        raise InputError(f"{where}.propellant_coefficients", "must be an array of strings with units")
    k = tuple(
        parse_quantity(v, "N*s/m**2", f"{where}.propellant_coefficients[{i}]", positive=False)
        for i, v in enumerate(coefficients)
    )
    propellant = table.get("propellant", "none")
    if propellant == "ratio" and "propellant_ratio" not in table:
        raise InputError(f"{where}.propellant_ratio", "missing (required with propellant = 'ratio')")
    if propellant == "kelvin-voigt" and "propellant_viscosity" not in table:
        raise InputError(
            f"{where}.propellant_viscosity", "missing (required with propellant = 'kelvin-voigt')"
        )
    viscosity = (
        parse_quantity(table["propellant_viscosity"], "Pa*s", f"{where}.propellant_viscosity", positive=False)
        if "propellant_viscosity" in table
        else 0.0
    )
    if propellant == "coefficients" and not k:
        raise InputError(
            f"{where}.propellant_coefficients", "missing (required with propellant = 'coefficients')"
        )
    dampers = table.get("discrete_dampers", True)
    if not isinstance(dampers, bool):
        raise InputError(f"{where}.discrete_dampers", f"must be true or false; got {dampers!r}")
    return Damping(
        vehicle_ratio=table.get("vehicle_ratio", 0.0),
        propellant=propellant,
        propellant_ratio=table.get("propellant_ratio", 0.0),
        propellant_viscosity=viscosity,
        propellant_coefficients=k,
        discrete_dampers=dampers,
    )


def _coupling(
    table: object, vehicle: TorsionVehicle, with_propellant: dict[str, float]
) -> tuple[Attachment, ...]:
    where = "coupling"
    table = check_keys(
        table, where, {"stations"}, {"attachment_radius", "basis", "model", "bore", "grain_start"}
    )
    names = table["stations"]
    if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)):
        raise InputError(f"{where}.stations", f"must be a non-empty array of station names; got {names!r}")
    index = vehicle.index
    for n in names:
        if n not in index:
            raise InputError(f"{where}.stations", f"unknown vehicle station {n!r}")
    if len(names) == 1:
        return (Attachment(names[0], 1.0),)
    # Several slices: lengths proportional to the propellant inertia the table puts at each station.
    shares = []
    for n in names:
        if n not in with_propellant:
            raise InputError(
                f"{where}.stations",
                f"station {n!r} has no inertia_with_propellant, so its share of the propellant is unknown",
            )
        extra = with_propellant[n] - vehicle.inertias[index[n]]
        if extra <= 0.0:
            raise InputError(
                f"{where}.stations", f"station {n!r}: inertia_with_propellant must exceed inertia"
            )
        shares.append(extra)
    total = sum(shares)
    return tuple(Attachment(n, e / total) for n, e in zip(names, shares, strict=True))


def _bore(points: object, cylinder: HollowCylinder) -> BoreProfile:
    """``bore = [{ x = "0 in", radius = "4.5 in" }, ...]``: the continuum grain's bore, linear between the
    points, x from the grain's aft end; it must span the propellant's length."""
    where = "coupling.bore"
    if not isinstance(points, list) or len(points) < 2:
        raise InputError(where, "must be an array of at least two { x, radius } tables")
    xs, radii = [], []
    for k, point in enumerate(points):
        point = check_keys(point, f"{where}[{k}]", {"x", "radius"})
        xs.append(parse_quantity(point["x"], "m", f"{where}[{k}].x", positive=False))
        radii.append(parse_quantity(point["radius"], "m", f"{where}[{k}].radius"))
    bore = BoreProfile(tuple(xs), tuple(radii))
    if abs(bore.length - cylinder.length) > 1e-9 * cylinder.length:
        raise InputError(
            where,
            f"must run from x = 0 to the propellant length {cylinder.length:g} m; ends at {bore.length:g} m",
        )
    if max(radii) >= cylinder.outer_radius:
        raise InputError(where, f"radii must stay inside (0, R0 = {cylinder.outer_radius:g} m)")
    return bore


def load_case(case: str | Path) -> Case:
    """Load a built-in case by name, or a case file by path.

    Parameters
    ----------
    case : str or Path
        Built-in name (see :func:`builtin_cases`) or path to a TOML file.

    Returns
    -------
    Case

    Raises
    ------
    InputError
        For a missing file, invalid TOML, missing or unknown keys, values without units, wrong
        dimensions, NaN or non-positive values, Ri >= R0.
    """
    return case_from_document(*read_document(case))


def case_from_document(name: str, source: str, document: dict[str, Any]) -> Case:
    """The :class:`Case` of a parsed TOML document (what :func:`load_case` reads), with every check.

    Dispersion studies build one per sample from a copy of the document with one field changed, so that
    a sampled value passes the same validation as a value in a case file.
    """
    check_keys(document, "", {"propellant"}, TOP_LEVEL_KEYS - {"propellant"})
    title = document.get("title", name)
    if not isinstance(title, str):
        raise InputError("title", f"must be a string; got {title!r}")
    cylinder, visco = _propellant(document["propellant"])
    folder = None if source.startswith("builtin:") else Path(source).parent
    material = _prony(document["propellant"], cylinder, visco, folder)
    vehicle, with_propellant, system, signals, basis = None, {}, None, None, DEFAULT_BASIS
    if "vehicle" in document:
        vehicle, with_propellant = _vehicle(document["vehicle"])
        signals = _signals(document["vehicle"], vehicle)
    if "ports" in document:
        if signals is None:
            raise InputError("ports", "needs [vehicle] input_station (the default input comes first)")
        signals = signals.with_ports(*ports_from_table(document["ports"], list(vehicle.index)))
    if "coupling" in document:
        if vehicle is None:
            raise InputError("coupling", "needs a [vehicle] section")
        attachments = _coupling(document["coupling"], vehicle, with_propellant)
        table = document["coupling"]
        radius = table.get("attachment_radius", "outer")
        system = PropellantVehicle(
            cylinder,
            vehicle,
            attachments,
            radius,
            visco,
            None if material is None else material.at(),
            table.get("model", "slices"),
            _bore(table["bore"], cylinder) if "bore" in table else None,
            parse_quantity(table["grain_start"], "m", "coupling.grain_start", positive=False)
            if "grain_start" in table
            else None,
        )
        try:
            basis = check_basis(document["coupling"].get("basis", DEFAULT_BASIS))
        except InputError as exc:
            raise InputError("coupling.basis", exc.message) from None
    damping = _damping(document["damping"]) if "damping" in document else Damping()
    if system is not None and signals is not None:
        output_units(signals, system)  # every signal name once, ports included
    return Case(
        name,
        title,
        source,
        cylinder,
        visco,
        vehicle,
        with_propellant,
        system,
        signals,
        damping,
        basis,
        material,
        document,
    )
