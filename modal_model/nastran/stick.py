"""A launch vehicle's torsion stick read from NASTRAN bulk data: every card's content on the roll degree of
freedom about one axis, as a :class:`~modal_model.vehicle.TorsionVehicle` whose stations are named by
grid (or scalar point) id.

What each card gives (the deck's units; :func:`read_stick` converts with the deck's length and mass):

* GRID (basic or CORD2R position; a CD system with an axis along the vehicle's), SPOINT, GRDSET.
* Inertia: CONM2 (the roll inertia about the axis: its tensor, rotated from CID, plus m·d² of an offset d
  perpendicular to the axis), CMASS1/PMASS and CMASS2 on the roll DOF; PARAM,WTMASS scales all of it.
* Stiffness: G J / L of CBAR/PBAR, CBEAM/PBEAM (constant section), CROD/PROD, CONROD, CTUBE/PTUBE, and
  PBARL/PBEAML shapes (:mod:`.sections`), with MAT1 (G, or E/(2(1+ν))); CELAS1/PELAS and CELAS2 between
  two roll DOFs.
* Damping: CDAMP1/PDAMP and CDAMP2 between roll DOFs, CVISC/PVISC (its rotational CR).
* RBE2 whose dependent components include the roll: its grids one station (the independent grid's id).
* Stations without inertia are condensed out statically (the Schur complement of a spring network's
  Laplacian is one again: springs between the stations left).

Refused, naming the card, its id and file:line: a card that carries roll content in a way a torsion stick
cannot hold (CBUSH, CONM1, GENEL, a CONM2 whose inertia couples roll with another axis, a bar not along
the axis or off it, a pin flag or offset on a bar, a spring to ground or to another DOF, structural
damping GE, a grounded roll DOF), unknown cards, missing properties and materials, duplicate ids. Cards with
no roll content (loads, solution control, shells and solids away from the stick) are counted in
:attr:`StickModel.ignored`, never dropped silently. The mass of bars and beams is ignored with a note: the
lumped mass matrix NASTRAN uses by default carries no roll inertia for them.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, did_you_mean
from ..vehicle import Damper, Spring, Station, TorsionVehicle
from .bulk import Card, Deck, read_deck
from .sections import SHAPES, torsion_constant

AXES = {"x": 0, "y": 1, "z": 2}
NO_GE = "structural damping GE has no time-domain equivalent here: give [damping] instead (GE blank)"
#: Cards read for the torsion stick, and cards with no roll content (counted, not read).
LINE_ELEMENTS = {"CBAR", "CBEAM", "CROD", "CONROD", "CTUBE", "CVISC"}
PROPERTIES = {"PBAR", "PBEAM", "PBARL", "PBEAML", "PROD", "PTUBE", "PELAS", "PDAMP", "PMASS", "PVISC"}
READ = {"GRID", "GRDSET", "SPOINT", "CORD2R", "MAT1", "CONM2", "CMASS1", "CMASS2", "CELAS1", "CELAS2"}
READ |= {"CDAMP1", "CDAMP2", "RBE2", "SPC", "SPC1", "PARAM"} | LINE_ELEMENTS | PROPERTIES
#: Elements with no roll DOF of their own: ignored away from the stick, refused on one of its grids
#: (their connectivity: the data fields holding grid ids).
ELSEWHERE = {
    "CQUAD4": slice(2, 6),
    "CTRIA3": slice(2, 5),
    "CQUAD8": slice(2, 10),
    "CTRIA6": slice(2, 8),
    "CSHEAR": slice(2, 6),
    "CHEXA": slice(2, 22),
    "CPENTA": slice(2, 17),
    "CTETRA": slice(2, 12),
    "PLOTEL": slice(1, 3),
}
IGNORED = set(ELSEWHERE) | {
    "PSHELL", "PCOMP", "PSOLID", "PSHEAR", "MAT2", "MAT8", "MAT9", "FORCE", "MOMENT", "LOAD", "GRAV",
    "DLOAD", "TLOAD1", "TLOAD2", "RLOAD1", "RLOAD2", "DAREA", "TABLED1", "TABLED2", "TABDMP1", "FREQ",
    "FREQ1", "FREQ2", "TSTEP", "EIGR", "EIGRL", "SPCADD", "SUPORT", "ENDDATA",
}  # fmt: skip
#: Cards that can carry roll content this reader cannot represent.
UNSUPPORTED = {
    "CBUSH": "a bushing's six stiffnesses",
    "CBUSH1D": "a bushing",
    "CONM1": "a 6×6 mass matrix",
    "GENEL": "a general element",
    "CELAS3": "a scalar spring between scalar points",
    "CELAS4": "a scalar spring without a property",
    "CDAMP3": "a scalar damper between scalar points",
    "CDAMP4": "a scalar damper without a property",
    "CMASS3": "a scalar mass between scalar points",
    "CMASS4": "a scalar mass without a property",
    "RBE3": "an interpolation element",
    "RBAR": "a rigid bar",
    "RBE1": "a rigid element",
    "MPC": "a multipoint constraint",
    "CORD1R": "a coordinate system on grids (give CORD2R)",
    "CORD2C": "a cylindrical system (give CORD2R)",
    "CORD2S": "a spherical system (give CORD2R)",
    "DMIG": "direct matrix input",
}


@dataclass(frozen=True)
class DeckUnits:
    """The deck's units as factors to SI: length [m per deck unit], and mass·length² [kg·m² per deck unit],
    which is also the factor of a torsional stiffness and damping (force follows, time is seconds)."""

    length: float
    inertia: float


@dataclass(frozen=True, eq=False)
class StickModel:
    """A torsion stick read from a deck (result object).

    Attributes
    ----------
    vehicle : TorsionVehicle
        SI; stations named by grid or scalar point id, at their position along the axis.
    source : str
    axis : str
    cards : int
        Bulk data entries read.
    ignored : dict
        Card name -> count, for cards without roll content (and notes on what was not read).
    merged : dict
        Station -> the other grids an RBE2 joins to it.
    condensed : tuple of str
        Grids without roll inertia, condensed out.
    """

    vehicle: TorsionVehicle
    source: str
    axis: str
    cards: int
    ignored: dict[str, int] = field(default_factory=dict)
    merged: dict[str, tuple[str, ...]] = field(default_factory=dict)
    condensed: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def summary(self) -> list[str]:
        """Lines for ``lvtorsion case``: what was read, ignored, merged and condensed."""
        v = self.vehicle
        lines = [
            f"vehicle from {Path(self.source).name}: {self.cards} cards, roll about {self.axis}: "
            f"{len(v.stations)} stations, {len(v.springs)} springs, {len(v.dampers)} dampers"
        ]
        if self.merged:
            joined = ", ".join(f"{k} ← {' '.join(g)}" for k, g in self.merged.items())
            lines.append(f"joined by RBE2 (one station each): {joined}")
        if self.condensed:
            lines.append(
                f"no roll inertia, condensed out: {len(self.condensed)} grids "
                f"({', '.join(self.condensed[:8])}{' …' if len(self.condensed) > 8 else ''})"
            )
        if self.ignored:
            lines.append(
                "ignored (no roll content): "
                + ", ".join(f"{n} ×{c}" for n, c in sorted(self.ignored.items()))
            )
        lines.extend(self.notes)
        return lines


# ---- geometry ----


def _cord2r(card: Card, systems: dict[int, tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """(origin, R) in basic, R's rows the system's unit axes, of a CORD2R (its RID already known)."""
    rid = card.integer(1, "RID", 0)
    if rid not in systems:
        raise card.error(f"its reference system RID {rid} is not defined (before it, as a CORD2R)")
    points = [np.array([card.real(2 + 3 * p + k, f"point {p + 1}") for k in range(3)]) for p in range(3)]
    origin, b, c = (to_basic(p, rid, systems) for p in points)
    ez = b - origin
    if np.linalg.norm(ez) == 0.0:
        raise card.error("points A and B coincide")
    ez /= np.linalg.norm(ez)
    ey = np.cross(ez, c - origin)
    if np.linalg.norm(ey) < 1e-12 * np.linalg.norm(c - origin + 1e-300):
        raise card.error("point C lies on the z axis")
    ey /= np.linalg.norm(ey)
    return origin, np.vstack([np.cross(ey, ez), ey, ez])


def to_basic(point: np.ndarray, cid: int, systems: dict[int, tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    origin, rotation = systems[cid]
    return origin + rotation.T @ point


# ---- the reader ----


class _Stick:
    """The deck's cards sorted into what the stick needs (:func:`_assemble` makes the vehicle of them)."""

    def __init__(self, deck: Deck, axis: str) -> None:
        if axis not in AXES:
            raise InputError("vehicle.axis", f"must be one of x, y, z; got {axis!r}")
        self.deck, self.axis = deck, AXES[axis]
        self.unit = np.eye(3)[self.axis]
        self.roll = 4 + self.axis  # a grid's roll component in the basic system
        self.ignored: Counter[str] = Counter()
        self.line_elements: set[str] = set()  # their mass is not read: said once
        by: dict[str, dict[int, Card]] = {}
        self.systems: dict[int, tuple[np.ndarray, np.ndarray]] = {0: (np.zeros(3), np.eye(3))}
        self.wtmass = 1.0
        self.spoints: set[int] = set()
        self.constraints: list[Card] = []
        self.elsewhere: list[Card] = []
        grdset = None
        for card in deck.cards:
            name = card.name
            if name in UNSUPPORTED:
                raise card.error(f"{UNSUPPORTED[name]}: not supported in a torsion stick")
            if name in IGNORED:
                self.ignored[name] += 1
                if name in ELSEWHERE:
                    self.elsewhere.append(card)
                continue
            if name not in READ:
                raise card.error(
                    f"unknown card {name}{did_you_mean(name, READ | IGNORED)} "
                    "(docs/NASTRAN.md lists the cards read)"
                )
            if name == "GRDSET":
                grdset = card
            elif name == "SPOINT":
                self.spoints |= set(_id_list(card, 0))
            elif name in ("SPC", "SPC1"):
                self.constraints.append(card)
            elif name == "PARAM":
                self._param(card)
            elif name in ("PELAS", "PDAMP", "PMASS", "PVISC"):
                self._multi_property(card, by)
            else:
                table = by.setdefault(name, {})
                key = card.integer(0, "ID")
                if key in table:
                    raise card.error(f"duplicate {name} id {key} (also at {table[key].where})")
                table[key] = card
        self.by = by
        self.grdset = grdset
        self._read_systems()
        self.grids = self._read_grids()
        self._check_ids()

    # -- small cards --

    def _param(self, card: Card) -> None:
        if card.field(0) == "WTMASS":
            self.wtmass = card.real(1, "WTMASS")
        else:
            self.ignored[f"PARAM,{card.field(0)}"] += 1

    def _multi_property(self, card: Card, by: dict[str, dict[int, Card]]) -> None:
        """PELAS, PMASS, PDAMP, PVISC hold several properties a card: one per group of fields."""
        width = {"PELAS": 4, "PDAMP": 2, "PMASS": 2, "PVISC": 3}[card.name]
        table = by.setdefault(card.name, {})
        for start in range(0, len(card.fields), width):
            if not card.field(start):
                continue
            key = card.integer(start, "PID")
            if key in table:
                raise card.error(f"duplicate {card.name} id {key}")
            table[key] = Card(card.name, card.fields[start : start + width], card.file, card.line)

    def _read_systems(self) -> None:
        pending = dict(self.by.get("CORD2R", {}))
        while pending:  # a system may refer to one defined later
            ready = [c for c in pending.values() if c.integer(1, "RID", 0) in self.systems]
            if not ready:
                card = next(iter(pending.values()))
                raise card.error(f"its reference system RID {card.integer(1, 'RID', 0)} is not defined")
            for card in ready:
                self.systems[card.integer(0, "CID")] = _cord2r(card, self.systems)
                del pending[card.integer(0, "CID")]

    def _system(self, card: Card, cid: int) -> tuple[np.ndarray, np.ndarray]:
        if cid not in self.systems:
            raise card.error(f"coordinate system {cid} is not defined (give it as a CORD2R)")
        return self.systems[cid]

    def _read_grids(self) -> dict[int, tuple[np.ndarray, int]]:
        """Grid id -> (position in basic, its component number of the roll)."""
        default = self.grdset
        out = {}
        for gid, card in self.by.get("GRID", {}).items():

            def value(k: int, meaning: str, card=card) -> int:
                if card.field(k) or default is None:
                    return card.integer(k, meaning, 0)
                return default.integer(k, meaning, 0)

            cp, cd = value(1, "CP"), value(5, "CD")
            local = np.array([card.real(2 + k, "X", 0.0) for k in range(3)])
            self._system(card, cp)
            position = to_basic(local, cp, self.systems)
            roll = self.roll
            if cd:
                rotation = self._system(card, cd)[1]
                along = rotation @ self.unit
                k = int(np.argmax(np.abs(along)))
                if along[k] < 1.0 - 1e-9:
                    raise card.error(
                        f"its displacement system CD {cd} has no axis along the vehicle's "
                        f"{'xyz'[self.axis]} axis"
                    )
                roll = 4 + k
            ps = card.field(6) or (default.field(6) if default is not None else "")
            if str(roll) in ps:
                raise card.error(f"PS {ps} grounds the roll (component {roll}): the vehicle is free-free")
            out[gid] = (position, roll)
        return out

    def _check_ids(self) -> None:
        both = self.spoints & set(self.grids)
        if both:
            raise InputError("vehicle.bdf", f"ids both GRID and SPOINT: {sorted(both)[:5]}")

    # -- degrees of freedom --

    def point(self, card: Card, k_grid: int, k_component: int | None) -> int | None:
        """The point (grid or scalar point id) when the card's DOF (fields `k_grid`, `k_component`) is a roll
        DOF; None when it is another DOF; refused when it is ground or unknown."""
        gid = card.integer(k_grid, "grid id", 0)
        if gid == 0:
            return 0
        if gid in self.spoints:
            component = card.field(k_component) if k_component is not None else ""
            if component not in ("", "0", "1"):
                raise card.error(f"scalar point {gid} has one component (0, blank or 1); got {component}")
            return gid
        if gid not in self.grids:
            raise card.error(f"grid {gid} is not defined (no GRID or SPOINT)")
        if k_component is None:
            return gid
        component = card.integer(k_component, "component", 0)
        return gid if component == self.grids[gid][1] else None

    def pair(self, card: Card, k1: int, c1: int | None, k2: int, c2: int | None) -> tuple[int, int] | None:
        """Both ends of a scalar element on roll DOFs; None without roll content; refused for a mix."""
        a, b = self.point(card, k1, c1), self.point(card, k2, c2)
        if a is None and b is None:
            return None
        if a == 0 or b == 0:
            raise card.error("it connects a roll DOF to ground: the vehicle is free-free")
        if a is None or b is None:
            raise card.error("it couples the roll with another DOF: not a torsion stick")
        return a, b

    def property(self, card: Card, name: str, k: int = 1) -> Card:
        pid = card.integer(k, "PID")
        table = self.by.get(name, {})
        if pid not in table:
            raise card.error(f"its property {name} {pid} is not defined")
        return table[pid]

    def shear_modulus(self, card: Card, mid: int) -> float:
        mat = self.by.get("MAT1", {}).get(mid)
        if mat is None:
            raise card.error(f"its material MAT1 {mid} is not defined")
        e, g, nu = (mat.real(k, n, 0.0) for k, n in ((1, "E"), (2, "G"), (3, "NU")))
        if mat.real(7, "GE", 0.0):
            raise mat.error(NO_GE)
        if g > 0.0:
            return g
        if e > 0.0 and mat.field(3):
            return e / (2.0 * (1.0 + nu))
        raise mat.error("gives no shear modulus: give G, or E and NU")

    # -- elements --

    def line_axis(self, card: Card, ga: int, gb: int) -> float:
        """The length of a line element along the axis (refused off or across the axis, or of zero length)."""
        for g in (ga, gb):
            if g in self.spoints or g not in self.grids:
                raise card.error(f"its end {g} is not a GRID")
        d = self.grids[gb][0] - self.grids[ga][0]
        length = float(np.linalg.norm(d))
        if length == 0.0:
            raise card.error(f"zero length: grids {ga} and {gb} coincide")
        if np.linalg.norm(d - (d @ self.unit) * self.unit) > 1e-6 * length:
            raise card.error(f"not along the {'xyz'[self.axis]} axis (grids {ga} → {gb})")
        return length

    def torsion(self, card: Card) -> tuple[int, int, float] | None:
        """(a, b, G J / L) of a line element, (a, b, CR) for CVISC."""
        name = card.name
        ends = (1, 2) if name == "CONROD" else (2, 3)
        ga, gb = (card.integer(k, "grid id") for k in ends)
        length = self.line_axis(card, ga, gb)
        if name in ("CBAR", "CBEAM"):
            pins = card.field(8) + card.field(9)
            if "4" in pins:
                raise card.error("a pin flag releases its torsion")
            if any(card.real(k, "offset", 0.0) for k in range(10, 16)):
                raise card.error("bar offsets are not supported in a stick (put the grids on the axis)")
        if name == "CVISC":
            return ga, gb, self.property(card, "PVISC").real(2, "CR", 0.0)
        if name == "CONROD":
            g, j = self.shear_modulus(card, card.integer(3, "MID")), card.real(5, "J", 0.0)
        else:
            g, j = self._section(card)
        self.notes_mass(name)
        return ga, gb, g * j / length

    def _section(self, card: Card) -> tuple[float, float]:
        kind = {
            "CBAR": ("PBAR", "PBARL"),
            "CBEAM": ("PBEAM", "PBEAML"),
            "CROD": ("PROD",),
            "CTUBE": ("PTUBE",),
        }
        pid = card.integer(1, "PID")
        for name in kind[card.name]:
            prop = self.by.get(name, {}).get(pid)
            if prop is not None:
                break
        else:
            raise card.error(f"its property {' or '.join(kind[card.name])} {pid} is not defined")
        g = self.shear_modulus(prop, prop.integer(1, "MID"))
        if name == "PBAR":
            return g, prop.real(5, "J", 0.0)
        if name == "PROD":
            return g, prop.real(3, "J", 0.0)
        if name == "PTUBE":
            od = prop.real(2, "OD")
            t = prop.real(3, "T", od / 2.0)
            if prop.field(5) and prop.real(5, "OD2") != od:
                raise prop.error("a tapered tube is not supported (OD2 differs from OD)")
            return g, torsion_constant("TUBE", (od / 2.0, od / 2.0 - t))
        if name == "PBEAM":
            j = prop.real(6, "J(A)", 0.0)
            for k in range(8, len(prop.fields)):
                if prop.field(k) in ("YES", "YESA", "NO") and prop.field(k + 6):
                    if abs(prop.real(k + 6, "J") - j) > 1e-12 * abs(j):
                        raise prop.error("a tapered beam is not supported (J differs along it)")
            return g, j
        return g, self._shaped(prop)

    def _shaped(self, prop: Card) -> float:
        shape = prop.field(3)
        if shape not in SHAPES:
            raise prop.error(f"section TYPE {shape!r} is not supported; one of {', '.join(SHAPES)}")
        n = SHAPES[shape]
        dims = tuple(prop.real(8 + k, f"DIM{k + 1}") for k in range(n))
        if prop.name == "PBEAML":  # then NSM, and groups (SO, X/XB, DIMs, NSM) along the beam
            for start in range(8 + n + 1, len(prop.fields), n + 3):
                more = tuple(prop.real(start + 2 + k, f"DIM{k + 1}", dims[k]) for k in range(n))
                if any(abs(a - b) > 1e-12 * abs(b) for a, b in zip(more, dims, strict=True)):
                    raise prop.error("a tapered beam is not supported (its dimensions differ along it)")
        try:
            return torsion_constant(shape, dims)
        except ValueError as exc:
            raise prop.error(str(exc)) from None

    def notes_mass(self, name: str) -> None:
        self.line_elements.add(name)

    def conm2(self, card: Card) -> tuple[int, float]:
        gid = card.integer(1, "G")
        if gid in self.spoints or gid not in self.grids:
            raise card.error(f"grid {gid} is not defined (a CONM2 needs a GRID)")
        cid = card.integer(2, "CID", 0)
        mass = card.real(3, "M", 0.0)
        offset = np.array([card.real(4 + k, "X", 0.0) for k in range(3)])
        i11, i21, i22, i31, i32, i33 = (card.real(8 + k, "I", 0.0) for k in range(6))
        tensor = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
        if cid == -1:
            offset = offset - self.grids[gid][0]
        else:
            rotation = self._system(card, cid)[1]
            offset = rotation.T @ offset
            tensor = rotation.T @ tensor @ rotation
        e = self.unit
        roll = float(e @ tensor @ e)
        cross = tensor @ e - roll * e
        if np.linalg.norm(cross) > 1e-9 * max(np.abs(tensor).max(), 1e-300):
            raise card.error("its inertia couples roll with another axis (products of inertia with the axis)")
        perpendicular = offset - (offset @ e) * e
        return gid, roll + mass * float(perpendicular @ perpendicular)


def _id_list(card: Card, start: int) -> list[int]:
    """Ids in fields `start`.. with ``THRU`` ranges."""
    out: list[int] = []
    k = start
    while k < len(card.fields):
        if card.field(k) == "THRU":
            first, last = out[-1], card.integer(k + 1, "THRU end")
            out.extend(range(first + 1, last + 1))
            k += 2
            continue
        if card.field(k):
            out.append(card.integer(k, "id"))
        k += 1
    return out


def _assemble(stick: _Stick, units: DeckUnits, source: str, axis: str) -> StickModel:
    inertia: Counter[int] = Counter()
    springs: list[tuple[int, int, float, Card]] = []
    dampers: list[tuple[int, int, float, Card]] = []
    by = stick.by
    for card in by.get("CONM2", {}).values():
        gid, value = stick.conm2(card)
        inertia[gid] += value * stick.wtmass
    for name in ("CMASS1", "CMASS2"):
        for card in by.get(name, {}).values():
            a, b = stick.point(card, 2, 3), stick.point(card, 4, 5)
            if (a is None and b in (None, 0)) or (a == 0 and b is None):
                stick.ignored[f"{name} (not on the roll)"] += 1
                continue
            if a in (None, 0) or b != 0:
                raise card.error("a mass between two points is not supported (give one point, on the roll)")
            m = card.real(1, "M") if name == "CMASS2" else stick.property(card, "PMASS").real(1, "M")
            inertia[a] += m * stick.wtmass
    for name in ("CELAS1", "CELAS2", "CDAMP1", "CDAMP2"):
        for card in by.get(name, {}).values():
            ends = stick.pair(card, 2, 3, 4, 5)
            if ends is None:
                stick.ignored[f"{name} (not on the roll)"] += 1
                continue
            if name.endswith("2"):
                value = card.real(1, "K" if name == "CELAS2" else "B")
                ge = card.real(6, "GE", 0.0) if name == "CELAS2" else 0.0
            else:
                prop = stick.property(card, "PELAS" if name == "CELAS1" else "PDAMP")
                value = prop.real(1, "K" if name == "CELAS1" else "B")
                ge = prop.real(2, "GE", 0.0) if name == "CELAS1" else 0.0
            if ge:
                raise card.error(NO_GE)
            (springs if name.startswith("CELAS") else dampers).append((*ends, value, card))
    for name in sorted(LINE_ELEMENTS):
        for card in by.get(name, {}).values():
            ga, gb, value = stick.torsion(card)
            if value:
                (dampers if name == "CVISC" else springs).append((ga, gb, value, card))
            else:
                stick.ignored[f"{name} (no torsion constant or CR)"] += 1
    station_of, merged = _rigid_groups(stick)
    return _vehicle(stick, units, source, axis, inertia, springs, dampers, station_of, merged)


def _rigid_groups(stick: _Stick) -> tuple[dict[int, int], dict[int, list[int]]]:
    """Point -> its station (the RBE2's independent grid), and each station's joined grids."""
    station_of: dict[int, int] = {}
    for card in stick.by.get("RBE2", {}).values():
        gn = card.integer(1, "GN")
        cm = card.field(2)
        members = [card.integer(k, "GM") for k in range(3, len(card.fields)) if card.field(k).isdigit()]
        if gn not in stick.grids:
            raise card.error(f"its independent grid {gn} is not a GRID")
        for g in members:
            if g not in stick.grids:
                raise card.error(f"its dependent grid {g} is not a GRID")
            if str(stick.grids[g][1]) not in cm:
                continue  # no roll content: the grids roll on their own
            if g in station_of:
                raise card.error(f"grid {g} is dependent in two rigid elements")
            station_of[g] = gn
        if all(str(stick.grids[g][1]) not in cm for g in members):
            stick.ignored["RBE2 (no roll)"] += 1

    # follow chains: an independent grid that is itself dependent elsewhere
    def root(g: int) -> int:
        seen = set()
        while g in station_of:
            if g in seen:
                raise InputError("RBE2", f"rigid elements form a loop through grid {g}")
            seen.add(g)
            g = station_of[g]
        return g

    resolved = {g: root(g) for g in station_of}
    groups: dict[int, list[int]] = {}
    for g, r in resolved.items():
        groups.setdefault(r, []).append(g)
    return resolved, groups


def _check_constraints(stick: _Stick, used: set[int]) -> None:
    for card in stick.constraints:
        if card.name == "SPC1":
            component, grids = card.field(1), _id_list(card, 2)
            pairs = [(g, component) for g in grids]
        else:
            pairs = [(card.integer(k, "G"), card.field(k + 1)) for k in (1, 4) if card.field(k)]
        for g, component in pairs:
            if g in used and (g in stick.spoints or str(stick.grids[g][1]) in component):
                raise card.error(f"it grounds the roll of {g}: the vehicle is free-free")
        stick.ignored[f"{card.name} (not on the roll)"] += 1


def _check_elsewhere(stick: _Stick, used: set[int]) -> None:
    """Shells and solids may stay in the deck, away from the stick's grids."""
    for card in stick.elsewhere:
        grids = {int(f) for f in card.fields[ELSEWHERE[card.name]] if f.isdigit()}
        shared = grids & used
        if shared:
            raise card.error(
                f"it connects to grid {min(shared)} of the torsion stick: its stiffness there is not read"
            )


def _vehicle(stick, units, source, axis, inertia, springs, dampers, station_of, merged) -> StickModel:
    def station(p: int) -> int:
        return station_of.get(p, p)

    totals: Counter[int] = Counter()
    for p, value in inertia.items():
        totals[station(p)] += value
    links: list[tuple[int, int, float]] = []
    for a, b, k, _ in springs:
        a, b = station(a), station(b)
        if a != b:
            links.append((a, b, k))
    points = sorted({p for a, b, _ in links for p in (a, b)} | set(totals))
    if not points:
        raise InputError("vehicle.bdf", f"{Path(source).name} has no roll inertia or stiffness about {axis}")
    used = set(points) | set(station_of)
    _check_constraints(stick, used)
    _check_elsewhere(stick, used)
    _check_on_axis(stick, sorted(g for g in used if g in stick.grids))
    massless = [p for p in points if totals.get(p, 0.0) <= 0.0]
    for a, b, _, card in dampers:
        for p in (station(a), station(b)):
            if p in massless:
                raise card.error(f"it acts at {p}, which has no roll inertia: give it one (CONM2)")
    links = _condense(links, points, massless)
    kept = [p for p in points if p not in massless]
    position = {g: float(stick.grids[g][0] @ stick.unit) if g in stick.grids else 0.0 for g in kept}
    stations = tuple(Station(str(p), position[p] * units.length, totals[p] * units.inertia) for p in kept)
    vehicle = TorsionVehicle(
        stations,
        tuple(Spring(str(a), str(b), k * units.inertia) for a, b, k in links),
        tuple(
            Damper(str(station(a)), str(station(b)), c * units.inertia)
            for a, b, c, _ in dampers
            if station(a) != station(b)
        ),
    )
    return StickModel(
        vehicle=vehicle,
        source=source,
        axis=axis,
        cards=len(stick.deck.cards),
        ignored=dict(stick.ignored),
        merged={str(k): tuple(str(g) for g in v) for k, v in merged.items()},
        condensed=tuple(str(p) for p in massless),
        notes=(
            (
                f"the mass of the {', '.join(sorted(stick.line_elements))} elements carries no roll inertia "
                "(NASTRAN's lumped mass): give it as CONM2",
            )
            if stick.line_elements
            else ()
        ),
    )


def _check_on_axis(stick: _Stick, grids: list[int]) -> None:
    """Every stick grid on the axis: rolling about it must not move a grid sideways."""
    if not grids:
        return
    positions = np.array([stick.grids[g][0] for g in grids])
    scale = max(float(np.ptp(positions @ stick.unit)), float(np.abs(positions).max()), 1e-300)
    off = np.linalg.norm(positions - np.outer(positions @ stick.unit, stick.unit), axis=1)
    worst = int(np.argmax(off))
    if off[worst] > 1e-6 * scale:
        card = stick.by["GRID"][grids[worst]]
        raise card.error(f"off the {'xyz'[stick.axis]} axis by {off[worst]:.4g}: a stick lies on it")


def _condense(links: list[tuple[int, int, float]], points: list[int], massless: list[int]):
    """The springs between the stations with inertia once those without are condensed out statically."""
    if not massless:
        return links
    index = {p: k for k, p in enumerate(points)}
    n = len(points)
    k = np.zeros((n, n))
    for a, b, value in links:
        i, j = index[a], index[b]
        k[[i, j], [i, j]] += value
        k[i, j] -= value
        k[j, i] -= value
    drop = np.array([index[p] for p in massless])
    keep = np.array([index[p] for p in points if p not in set(massless)])
    if keep.size == 0:
        raise InputError("vehicle.bdf", "no grid of the stick has roll inertia")
    try:
        reduced = k[np.ix_(keep, keep)] - k[np.ix_(keep, drop)] @ np.linalg.solve(
            k[np.ix_(drop, drop)], k[np.ix_(drop, keep)]
        )
    except np.linalg.LinAlgError:
        raise InputError(
            "vehicle.bdf", "grids without roll inertia form a part joined to no station with inertia"
        ) from None
    names = [points[i] for i in keep]
    tol = 1e-12 * np.abs(reduced).max()
    return [
        (names[i], names[j], -reduced[i, j])
        for i in range(len(names))
        for j in range(i + 1, len(names))
        if -reduced[i, j] > tol
    ]


def read_stick(path: str | Path, axis: str, units: DeckUnits) -> StickModel:
    """The torsion stick of the deck at `path` about `axis` ("x", "y" or "z"), in SI.

    Raises
    ------
    InputError
        Naming the card, its id and file:line (see the module's docstring for what is refused).
    """
    deck = read_deck(path)
    return _assemble(_Stick(deck, axis), units, deck.source, axis)
