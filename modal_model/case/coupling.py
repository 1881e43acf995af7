"""``[coupling]``: where the propellant is bonded to the vehicle, how the grain is modelled, its basis."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..coupled.system import (
    BASES,
    COUPLING_MODELS,
    DEFAULT_BASIS,
    Attachment,
    check_basis,
    check_coupling_model,
)
from ..errors import InputError, did_you_mean
from ..grain.bore import Bore, CircularBore, PolygonBore, StarBore
from ..grain.continuum import BoreProfile
from ..grain.solid import ACCURACY, CUBIC_BELOW, POISSON_RATIO, SolidSettings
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
            "continuum and solid: the vehicle x of the grain's aft end",
            "m",
            default="centred on the stations",
        ),
        Key("solid", "the solid grain's bore and mesh", kind="table"),
    ),
)
SOLID = Table(
    "coupling.solid",
    "The solid grain (model = \"solid\"): its bore's cross-section, constant along the grain or a star over "
    "part of it (a finocyl), Poisson's ratio and mesh (docs/VALIDATION.md section 11).",
    (
        Key("bore", "the cross-section's bore", kind="string", default='"circle"',
            allowed='"circle", "star", "polygon"'),
        Key("radius", "the circle's radius; for a finocyl, the circle outside the star's part", "m",
            default="the propellant's inner_radius"),
        Key("points", "star: the number of points", kind="number", allowed="integer >= 3"),
        Key("point_radius", "star: the bore's largest radius, at a point's tip (the web: R0 minus it)", "m"),
        Key("valley_radius", "star: the bore's smallest radius, between points", "m"),
        Key("fillet_radius", "star: the rounding of each point's tip", "m", default='"0 m" (sharp)'),
        Key("vertices", "polygon: [[y, z], ...] in order, star-shaped about the axis", kind="array"),
        Key("star_from", "finocyl: where the star begins, from the grain's aft end", "m", default="0 m"),
        Key("star_to", "finocyl: where the star ends", "m", default="the grain's length"),
        Key("blend", "finocyl: the length of the linear change from star to circle", "m", default="0 m"),
        Key("poisson_ratio", "ν of the propellant (nearly incompressible)", kind="number",
            default=f"{POISSON_RATIO}", allowed="(0, 0.5)"),
        Key("accuracy", "the relative error asked of the first ten torsional frequencies: picks the mesh "
            f"(a bore with points tighter than {CUBIC_BELOW:g}: cubic Taylor-Hood elements), estimated a "
            "posteriori from two meshes, refined until reached (docs/VALIDATION.md section 17)",
            kind="number", default=f"{ACCURACY:g}", allowed="1e-6 to 0.1"),
        Key("radial_elements", "mesh given outright: elements across the wall (no refinement)",
            kind="number", default="from the accuracy"),
        Key("angular_elements", "mesh given outright: elements around one half-sector (a polygon: per "
            "sixteenth)", kind="number", default="from the accuracy"),
        Key("axial_elements", "mesh given outright: elements along the grain, before the stations' nodes",
            kind="number", default="from the accuracy"),
    ),
)  # fmt: skip
BORE_POINT = Table(
    "coupling.bore[]",
    "A point of the bore profile.",
    (
        Key("x", "from the grain's aft end", "m", required=True),
        Key("radius", "bore radius", "m", required=True),
    ),
)
TABLES = (COUPLING, BORE_POINT, SOLID)
#: The keys that give the solid's mesh outright.
MESH_KEYS = ("radial_elements", "angular_elements", "axial_elements")


@dataclass(frozen=True, kw_only=True)
class CouplingSection:
    """The parsed ``[coupling]`` (SI)."""

    stations: tuple[str, ...]
    attachment_radius: str = "outer"
    basis: str = DEFAULT_BASIS
    model: str = "slices"
    bore: BoreProfile | None = None
    grain_start: float | None = None
    solid: SolidSettings | None = None

    def bore_span(self, length: float) -> tuple[float, float] | None:
        """The smallest and largest radius [m] of the bore this section gives (a continuum's profile, a
        solid's section over the grain's `length`), or None where it gives none: the grain's one geometry,
        which the [propellant] inner radius may not contradict."""
        if self.bore is not None:
            return min(self.bore.radius), max(self.bore.radius)
        if self.solid is not None:
            theta = np.linspace(0.0, 2 * np.pi, 4096, endpoint=False)
            x = np.linspace(0.0, length, 41)
            radii = self.solid.bore.radius_at(theta[:, None], x[None, :])
            return float(radii.min()), float(radii.max())
        return None

    def attachments(
        self, vehicle: TorsionVehicle, section: VehicleSection, propellant_inertia: float | None = None
    ) -> tuple[Attachment, ...]:
        """One slice per station; several: lengths proportional to the propellant inertia the table puts at
        each station (with minus without).

        Where the table gives inertia_with_propellant, the propellant the column adds over all its stations
        must be the [propellant] cylinder's polar inertia (`propellant_inertia`, unless a bore profile makes
        the cylinder not the modelled grain) within :data:`INERTIA_AGREEMENT`: the column only sets the
        shares, and two values of one inertia that disagree mean one of them is wrong.
        """
        index = vehicle.index
        for n in self.stations:
            if n not in index:
                raise InputError(
                    "coupling.stations", f"unknown vehicle station {n!r}{did_you_mean(n, index)}"
                )
        with_propellant = dict(section.with_propellant)
        given = [n for n in vehicle.names if n in with_propellant]
        if given and propellant_inertia is not None and self.bore is None:
            added = sum(with_propellant[n] - vehicle.inertias[index[n]] for n in given)
            if abs(added / propellant_inertia - 1.0) > INERTIA_AGREEMENT:
                raise InputError(
                    "vehicle.stations.inertia_with_propellant",
                    f"adds {added:.6g} kg·m² of propellant at station{'s' * (len(given) > 1)} "
                    f"{', '.join(given)}, but the [propellant] cylinder has {propellant_inertia:.6g} kg·m² "
                    f"(from its radii, length and density): they must agree within "
                    f"{100 * INERTIA_AGREEMENT:.0f} % (the column only sets each station's share)",
                )
        if len(self.stations) == 1:
            return (Attachment(self.stations[0], 1.0),)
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


#: How far the propellant inertia_with_propellant adds may be from the cylinder's (atlas-fire's table: 3.8 %
#: below, the report's own rounding).
INERTIA_AGREEMENT = 0.1


def _bore(points: object, outer_radius: float, length: float) -> BoreProfile:
    where = "coupling.bore"
    if not isinstance(points, list) or len(points) < 2:
        raise InputError(where, "must be an array of at least two { x, radius } tables")
    xs, radii = [], []
    for k, point in enumerate(points):
        point = BORE_POINT.check(point, f"{where}[{k}]")
        xs.append(quantity(point, "x", "m", f"{where}[{k}]", positive=False))
        radii.append(quantity(point, "radius", "m", f"{where}[{k}]"))
    bore = BoreProfile(tuple(xs), tuple(radii))
    if abs(bore.length - length) > 1e-9 * length:
        raise InputError(
            where, f"must run from x = 0 to the propellant length {length:g} m; ends at {bore.length:g} m"
        )
    if max(radii) >= outer_radius:
        raise InputError(where, f"radii must stay inside (0, R0 = {outer_radius:g} m)")
    return bore


def _number(table: dict, key: str, default, kind=float):
    value = table.get(key, default)
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or (kind is int and not isinstance(value, int))
    ):
        raise InputError(
            f"coupling.solid.{key}", f"must be {'an integer' if kind is int else 'a number'}; got {value!r}"
        )
    return kind(value)


def _solid(table: object, inner_radius: float | None) -> SolidSettings:
    where = "coupling.solid"
    table = SOLID.check(table)
    shape = table.get("bore", "circle")
    radius = quantity(table, "radius", "m", where) if "radius" in table else inner_radius
    if shape == "circle":
        if radius is None:
            raise InputError(
                f"{where}.radius", "missing: a circular bore needs its radius (or propellant.inner_radius)"
            )
        section = CircularBore(radius)
    elif shape == "star":
        for key in ("points", "point_radius", "valley_radius"):
            if key not in table:
                raise InputError(
                    f"{where}.{key}", "missing: a star needs points, point_radius and valley_radius"
                )
        section = StarBore(
            _number(table, "points", 0, int),
            quantity(table, "point_radius", "m", where),
            quantity(table, "valley_radius", "m", where),
            quantity(table, "fillet_radius", "m", where, positive=False) if "fillet_radius" in table else 0.0,
        )
    elif shape == "polygon":
        vertices = table.get("vertices")
        if not isinstance(vertices, list) or not all(isinstance(v, list) and len(v) == 2 for v in vertices):
            raise InputError(
                f"{where}.vertices", 'must be an array of [y, z] pairs, e.g. [["0.1 m", "0 m"], ...]'
            )
        section = PolygonBore(
            tuple(
                tuple(quantity({"v": c}, "v", "m", f"{where}.vertices[{k}]", positive=False) for c in v)
                for k, v in enumerate(vertices)
            )
        )
    else:
        raise InputError(f"{where}.bore", f'must be "circle", "star" or "polygon"; got {shape!r}')
    finocyl = "star_from" in table or "star_to" in table
    if finocyl and shape == "circle":
        raise InputError(
            f"{where}.star_from", "a finocyl needs a star or polygon bore over part of the grain"
        )
    bore = Bore(
        section,
        start=quantity(table, "star_from", "m", where, positive=False) if "star_from" in table else 0.0,
        end=quantity(table, "star_to", "m", where) if "star_to" in table else math.inf,
        outside_radius=radius if finocyl else None,
        blend=quantity(table, "blend", "m", where, positive=False) if "blend" in table else 0.0,
    )
    return SolidSettings(
        bore,
        poisson_ratio=_number(table, "poisson_ratio", POISSON_RATIO),
        accuracy=_number(table, "accuracy", ACCURACY),
        **{key: _number(table, key, None, int) for key in MESH_KEYS if key in table},
    )


def _write_solid(settings: SolidSettings) -> dict:
    bore, section = settings.bore, settings.bore.section
    out: dict = {}
    if isinstance(section, CircularBore):
        out |= {"bore": "circle", "radius": si(section.radius, "m")}
    elif isinstance(section, StarBore):
        out |= {
            "bore": "star",
            "points": section.points,
            "point_radius": si(section.point_radius, "m"),
            "valley_radius": si(section.valley_radius, "m"),
            "fillet_radius": si(section.fillet_radius, "m"),
        }
    else:
        out |= {"bore": "polygon", "vertices": [[si(y, "m"), si(z, "m")] for y, z in section.vertices]}
    if bore.outside_radius is not None:
        out |= {
            "radius": si(bore.outside_radius, "m"),
            "star_from": si(bore.start, "m"),
            "blend": si(bore.blend, "m"),
        }
        if math.isfinite(bore.end):
            out["star_to"] = si(bore.end, "m")
    mesh = {key: getattr(settings, key) for key in MESH_KEYS if getattr(settings, key) is not None}
    return out | {"poisson_ratio": settings.poisson_ratio, "accuracy": settings.accuracy} | mesh


def read(table: object, outer_radius: float, length: float, inner_radius: float | None) -> CouplingSection:
    """``[coupling]``, read before the propellant's cylinder is whole: its bore may give the cylinder's
    inner radius (`inner_radius`: the [propellant] one, None where it leaves it out)."""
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
        bore=_bore(table["bore"], outer_radius, length) if "bore" in table else None,
        grain_start=quantity(table, "grain_start", "m", "coupling", positive=False)
        if "grain_start" in table
        else None,
        solid=_solid(table["solid"], inner_radius) if "solid" in table else None,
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
    if section.solid is not None:
        out["solid"] = _write_solid(section.solid)
    return out
