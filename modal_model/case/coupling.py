"""``[coupling]``: where the propellant is bonded to the vehicle, how the grain is modelled, its basis."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..grain import BoreProfile
from ..propellant import HollowCylinder
from ..system import BASES, COUPLING_MODELS, DEFAULT_BASIS, Attachment, check_basis, check_coupling_model
from ..vehicle import TorsionVehicle
from .keys import Key, Table, quantity, si
from .vehicle import VehicleSection

COUPLING = Table(
    "coupling",
    "How the propellant meets the vehicle.",
    (
        Key(
            "stations",
            "the stations the propellant is bonded to (several: the grain is shared out by "
            "each station's inertia_with_propellant minus inertia)",
            kind="array",
            required=True,
        ),
        Key(
            "attachment_radius",
            "the bonded face",
            kind="string",
            default='"outer"',
            allowed='"outer" (R0, a case bond) or "inner" (Ri, a disc on a shaft)',
        ),
        Key(
            "basis",
            "the propellant's component basis",
            kind="string",
            default=f'"{DEFAULT_BASIS}"',
            allowed=", ".join(f'"{b}"' for b in BASES),
        ),
        Key(
            "model",
            "the report's independent slices, or the grain as one body bonded along the case",
            kind="string",
            default='"slices"',
            allowed=", ".join(f'"{m}"' for m in COUPLING_MODELS),
        ),
        Key(
            "bore",
            "continuum: the bore radius along the grain, [{ x, radius }, ...], linear between; x "
            "from the grain's aft end",
            kind="array of tables",
            default="the constant inner_radius",
        ),
        Key(
            "grain_start",
            "continuum: the vehicle x of the grain's aft end",
            "m",
            default="centred on the stations",
        ),
    ),
)
BORE_POINT = Table(
    "coupling.bore[]",
    "A point of the bore profile.",
    (
        Key("x", "from the grain's aft end", "m", required=True),
        Key("radius", "bore radius", "m", required=True),
    ),
)
TABLES = (COUPLING, BORE_POINT)


@dataclass(frozen=True, kw_only=True)
class CouplingSection:
    """The parsed ``[coupling]`` (SI)."""

    stations: tuple[str, ...]
    attachment_radius: str = "outer"
    basis: str = DEFAULT_BASIS
    model: str = "slices"
    bore: BoreProfile | None = None
    grain_start: float | None = None

    def attachments(self, vehicle: TorsionVehicle, section: VehicleSection) -> tuple[Attachment, ...]:
        """One slice per station; several: lengths proportional to the propellant inertia the table puts at
        each station (with minus without)."""
        index = vehicle.index
        for n in self.stations:
            if n not in index:
                raise InputError("coupling.stations", f"unknown vehicle station {n!r}")
        if len(self.stations) == 1:
            return (Attachment(self.stations[0], 1.0),)
        with_propellant = dict(section.with_propellant)
        shares = []
        for n in self.stations:
            if n not in with_propellant:
                raise InputError(
                    "coupling.stations",
                    f"station {n!r} has no inertia_with_propellant, so its share of the propellant is "
                    "unknown",
                )
            extra = with_propellant[n] - vehicle.inertias[index[n]]
            if extra <= 0.0:
                raise InputError(
                    "coupling.stations", f"station {n!r}: inertia_with_propellant must exceed inertia"
                )
            shares.append(extra)
        total = sum(shares)
        return tuple(Attachment(n, e / total) for n, e in zip(self.stations, shares, strict=True))


def _bore(points: object, cylinder: HollowCylinder) -> BoreProfile:
    where = "coupling.bore"
    if not isinstance(points, list) or len(points) < 2:
        raise InputError(where, "must be an array of at least two { x, radius } tables")
    xs, radii = [], []
    for k, point in enumerate(points):
        point = BORE_POINT.check(point, f"{where}[{k}]")
        xs.append(quantity(point, "x", "m", f"{where}[{k}]", positive=False))
        radii.append(quantity(point, "radius", "m", f"{where}[{k}]"))
    bore = BoreProfile(tuple(xs), tuple(radii))
    if abs(bore.length - cylinder.length) > 1e-9 * cylinder.length:
        raise InputError(
            where,
            f"must run from x = 0 to the propellant length {cylinder.length:g} m; ends at {bore.length:g} m",
        )
    if max(radii) >= cylinder.outer_radius:
        raise InputError(where, f"radii must stay inside (0, R0 = {cylinder.outer_radius:g} m)")
    return bore


def read(table: object, cylinder: HollowCylinder) -> CouplingSection:
    table = COUPLING.check(table)
    names = table["stations"]
    if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)):
        raise InputError("coupling.stations", f"must be a non-empty array of station names; got {names!r}")
    radius = table.get("attachment_radius", "outer")
    if radius not in ("outer", "inner"):
        raise InputError("coupling.attachment_radius", f"must be 'outer' or 'inner'; got {radius!r}")
    try:
        basis = check_basis(table.get("basis", DEFAULT_BASIS))
    except InputError as exc:
        raise InputError("coupling.basis", exc.message) from None
    return CouplingSection(
        stations=tuple(names),
        attachment_radius=radius,
        basis=basis,
        model=check_coupling_model(table.get("model", "slices")),
        bore=_bore(table["bore"], cylinder) if "bore" in table else None,
        grain_start=quantity(table, "grain_start", "m", "coupling", positive=False)
        if "grain_start" in table
        else None,
    )


def write(section: CouplingSection) -> dict:
    out = {
        "stations": list(section.stations),
        "attachment_radius": section.attachment_radius,
        "basis": section.basis,
        "model": section.model,
    }
    if section.bore is not None:
        out["bore"] = [
            {"x": si(x, "m"), "radius": si(r, "m")}
            for x, r in zip(section.bore.x, section.bore.radius, strict=True)
        ]
    if section.grain_start is not None:
        out["grain_start"] = si(section.grain_start, "m")
    return out
