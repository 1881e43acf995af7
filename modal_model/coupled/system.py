"""The coupled system's definition: propellant, vehicle, where the slices are bonded, and the choices a
model is built with (propellant law, component basis)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np

from ..errors import InputError
from ..grain.bore import Bore, CircularBore
from ..grain.continuum import BoreProfile, Grain
from ..grain.solid import SolidGrain, SolidSettings
from ..propellant.laws import Materials, PropellantLaw, available_laws, law_class
from ..propellant.shear_modes import Bond, HollowCylinder
from ..vehicle import TorsionVehicle

#: Component bases of the propellant: the fixed-interface (Craig–Bampton) one and the report's free-free.
Basis = Literal["fixed-interface", "free-free"]
BASES: tuple[str, ...] = get_args(Basis)
DEFAULT_BASIS: Basis = "fixed-interface"

#: Shear modes per slice by basis (docs/VALIDATION.md section 2). Fixed-interface: 9 put the first 8 system
#: frequencies of every built-in case within 1e-5 of the FE reference, 11 the elastic Atlas propellant
#: twists within 1e-3 of the exact frequency response; 12 for margin. Free-free: the first version's 40,
#: within 0.5 % in frequency.
DEFAULT_PROPELLANT_MODES: dict[str, int] = {"fixed-interface": 12, "free-free": 40}

#: How the grain meets the vehicle: the report's independent pure-shear slices, one per station, or the
#: grain as a continuum along its length bonded to the case between the stations
#: (:mod:`modal_model.grain.continuum`).
CouplingModel = Literal["slices", "continuum", "solid"]
COUPLING_MODELS: tuple[str, ...] = get_args(CouplingModel)
#: Fixed-interface modes of the continuum grain (plus one residual vector per station); docs/VALIDATION.md
#: section 9 has the convergence of the Atlas frequencies with it.
DEFAULT_GRAIN_MODES = 24


#: Every coupling model a registered kind builds (:mod:`modal_model.coupled.kinds`): the built-in ones
#: and any a script registers.
_ACCEPTED: dict[str, None] = dict.fromkeys(COUPLING_MODELS)


def accept_coupling_model(model: str) -> None:
    """Let systems name `model` (a coupling kind registers its own)."""
    _ACCEPTED[model] = None


def check_coupling_model(model: str) -> CouplingModel:
    if model not in _ACCEPTED:
        raise InputError("coupling.model", f"must be one of {', '.join(_ACCEPTED)}; got {model!r}")
    return model  # type: ignore[return-value]


def check_basis(basis: str) -> Basis:
    """Return `basis` if it is one of :data:`BASES`, else raise :class:`InputError`."""
    if basis not in BASES:
        raise InputError("basis", f"unknown basis {basis!r}; allowed: {', '.join(BASES)}")
    return basis  # type: ignore[return-value]


@dataclass(frozen=True)
class Attachment:
    """One propellant slice: the vehicle station it is bonded to and its share of the propellant length."""

    station: str
    share: float

    def __post_init__(self) -> None:
        if not 0.0 < self.share <= 1.0:
            raise InputError(f"coupling.{self.station}", f"share must lie in (0, 1]; got {self.share!r}")


@dataclass(frozen=True, kw_only=True)
class PropellantVehicle:
    """The coupled system's inputs (SI).

    Parameters
    ----------
    propellant : HollowCylinder
        The whole propellant; it is split into slices of length ``share · l``.
    vehicle : TorsionVehicle
        The vehicle *without* the propellant's inertia.
    attachments : tuple of Attachment
        Where the slices sit; shares add up to 1.
    attachment_radius : {"outer", "inner"}
        Bond at R0 (vehicle case) or at Ri (the disc-shaft rig's disc on its shaft).
    materials : Materials
        The material data beyond G0 (viscoelastic power laws, Prony series, temperature): which
        propellant laws the system has (:meth:`law`).
    coupling_model : {"slices", "continuum"}
        The report's slices, or the grain as a continuum (:meth:`grain`) bonded along the case between the
        attachment stations, which then only say where the case is held (their shares are not used).
    bore : BoreProfile or None
        The continuum's bore Ri(x) (default: the constant inner radius).
    grain_start : float or None
        The vehicle x [m] of the grain's aft end (default: centred on the attachment stations' span).
    grain_axial_stiffness : float
        The factor on G for the continuum's axial shear (1; 0 is the slices' assumption of no shear between
        neighbouring slices, for the limit study in docs/VALIDATION.md section 9).
    """

    propellant: HollowCylinder
    vehicle: TorsionVehicle
    attachments: tuple[Attachment, ...]
    attachment_radius: Bond = "outer"
    materials: Materials = field(default_factory=Materials)
    coupling_model: CouplingModel = "slices"
    bore: BoreProfile | None = None
    grain_start: float | None = None
    grain_axial_stiffness: float = 1.0
    solid: SolidSettings | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "attachments", tuple(self.attachments))
        if not self.attachments:
            raise InputError("coupling.stations", "at least one attachment station is required")
        index = self.vehicle.index
        for a in self.attachments:
            if a.station not in index:
                raise InputError("coupling.stations", f"unknown vehicle station {a.station!r}")
        names = [a.station for a in self.attachments]
        if len(set(names)) != len(names):
            raise InputError("coupling.stations", "a station is listed twice")
        total = sum(a.share for a in self.attachments)
        if abs(total - 1.0) > 1e-9:
            raise InputError("coupling.stations", f"slice shares must add up to 1; got {total:.12g}")
        if self.attachment_radius not in ("outer", "inner"):
            raise InputError(
                "coupling.attachment_radius", f"must be 'outer' or 'inner'; got {self.attachment_radius!r}"
            )
        check_coupling_model(self.coupling_model)
        if self.coupling_model in ("continuum", "solid"):
            if self.attachment_radius != "outer":
                raise InputError(
                    "coupling.model",
                    f"the {self.coupling_model} grain is bonded at its outer radius (a case bond)",
                )
            x = self.grain_station_x()
            if not np.any((x >= -1e-12) & (x <= self.grain().length + 1e-12)):
                start, end = self.grain_start_x(), self.grain_start_x() + self.grain().length
                raise InputError(
                    "coupling.grain_start",
                    f"the grain ({start:g} m to {end:g} m) spans no attachment station",
                )

    @property
    def radius(self) -> float:
        """The attachment radius r_a [m]."""
        c = self.propellant
        return c.outer_radius if self.attachment_radius == "outer" else c.inner_radius

    @property
    def slices(self) -> list[HollowCylinder]:
        """One pure-shear cylinder per attachment, of length share · l."""
        c = self.propellant
        return [
            HollowCylinder(c.outer_radius, c.inner_radius, c.length * a.share, c.density, c.shear_modulus)
            for a in self.attachments
        ]

    def grain(self) -> Grain | SolidGrain:
        """The propellant as a continuum grain (its bore: `bore`, else the constant inner radius), or for the
        solid coupling model as a solid (its bore: `solid`, else the circle of the inner radius)."""
        c = self.propellant
        if self.coupling_model == "solid":
            settings = self.solid_settings()
            return SolidGrain(
                c.outer_radius, c.length, settings.bore, c.density, c.shear_modulus, settings.poisson_ratio
            )
        bore = self.bore if self.bore is not None else BoreProfile.uniform(c.inner_radius, c.length)
        return Grain(c.outer_radius, bore, c.density, c.shear_modulus, self.grain_axial_stiffness)

    def grain_inertia(self) -> tuple[float, float, str]:
        """The modelled propellant's mass [kg], polar inertia [kg·m²] and what they are of: the cylinder for
        the slices, the grain with its bore for the continuum and the solid."""
        if self.coupling_model in ("continuum", "solid"):
            grain = self.grain()
            what = "the solid grain's bore" if self.coupling_model == "solid" else "the continuum's bore"
            return grain.mass(), grain.polar_inertia(), what
        return self.propellant.mass, self.propellant.polar_inertia, "the [propellant] cylinder"

    def solid_settings(self) -> SolidSettings:
        """`solid`, else a circular bore of the inner radius with the defaults."""
        return self.solid or SolidSettings(Bore(CircularBore(self.propellant.inner_radius)))

    def grain_start_x(self) -> float:
        """The vehicle x [m] of the grain's aft end: `grain_start`, else centred on the stations' span."""
        if self.grain_start is not None:
            return self.grain_start
        xs = [self.vehicle.stations[self.vehicle.index[a.station]].position for a in self.attachments]
        return 0.5 * (min(xs) + max(xs) - self.grain().length)

    def grain_station_x(self) -> np.ndarray:
        """The attachment stations' x [m] from the grain's aft end."""
        start = self.grain_start_x()
        return np.array(
            [self.vehicle.stations[self.vehicle.index[a.station]].position - start for a in self.attachments]
        )

    def rigid_vehicle(self) -> TorsionVehicle:
        """The vehicle with each slice's rigid polar inertia lumped at its station (rigid assumption); made
        once, since every law's model starts from it."""
        return self._rigid_vehicle

    @functools.cached_property
    def _rigid_vehicle(self) -> TorsionVehicle:
        return self.vehicle.with_added_inertia(
            {a.station: s.polar_inertia for a, s in zip(self.attachments, self.slices, strict=True)}
        )

    def laws(self) -> dict[str, PropellantLaw]:
        """Name -> law, for every propellant law this system has the data for (report order); the solid grain
        takes no law that scales each mode by its own modulus (the report's quasi-elastic one): its modes
        have a bulk part that no shear modulus scales."""
        laws = available_laws(self.materials)
        if self.coupling_model == "solid":
            laws = {n: law for n, law in laws.items() if not law.per_mode}
        return laws

    def law(self, name: str) -> PropellantLaw:
        """The propellant law `name` with this system's data, or :class:`InputError` (unknown name, or
        the data it needs missing)."""
        cls = law_class(name)
        if self.coupling_model == "solid" and cls.per_mode:
            raise InputError(
                "assumption",
                f"{name} scales each mode by the modulus at its own frequency, which the solid grain's modes "
                "(shear and bulk) do not allow: use prony, the causal law, with --coupling-model solid",
            )
        law = cls.from_materials(self.materials)
        if law is None:
            raise InputError("assumption", f"{name} needs {cls.needs}, which this case does not have")
        return law
