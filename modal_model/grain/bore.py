"""Bore shapes of a case-bonded grain's cross-section: a circle, a star, any star-shaped polygon, and a
finocyl (a star over part of the length, a circle over the rest).

Every shape is held as its polar function r_b(θ, x): the bore's radius along the ray at angle θ of the
cross-section at x. That asks the bore to be star-shaped about the axis (each ray from the axis leaves the
bore once), which star and finocyl grains are by design, and lets the solid grain be meshed by mapping a
structured (r, θ, x) grid between the bore and the bonded radius R0 (:mod:`modal_model.grain.solid`). A
polygon that is not star-shaped about the axis is refused.

A star of N points: the points (the slots, reaching furthest into the propellant) at θ = 2πk/N, the
valleys halfway between; straight flanks from each point to the valleys on either side, each point rounded
by a fillet (a circular arc tangent to both flanks). `point_radius` is the bore's largest radius (the
fillet's apex), so the web, the thinnest propellant between bore and case, is R0 − point_radius. The shape
has N mirror planes through its points and N through its valleys: the torsion-relevant field is
antisymmetric about each, which lets the solid be solved on one half-sector (:mod:`modal_model.grain.solid`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ..errors import InputError

FIELD = "coupling.solid"


def _positive(value: float, name: str) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise InputError(f"{FIELD}.{name}", f"must be a finite length > 0; got {value!r}")
    return float(value)


@dataclass(frozen=True)
class CircularBore:
    """A circular bore of radius `radius` [m]."""

    radius: float

    def __post_init__(self) -> None:
        _positive(self.radius, "radius")

    #: Mirror planes: any number; the solid takes this many half-sectors (a circle has no preferred one).
    symmetry = 8

    def radius_at(self, theta: np.ndarray) -> np.ndarray:
        return np.full(np.shape(theta), self.radius)

    def describe(self) -> dict:
        return {"shape": "circle", "radius_m": self.radius}


@dataclass(frozen=True)
class StarBore:
    """A star of `points` points: largest radius `point_radius` (a point's fillet apex), smallest
    `valley_radius` (between points), each point rounded by a fillet of `fillet_radius` [m] (0: sharp)."""

    points: int
    point_radius: float
    valley_radius: float
    fillet_radius: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.points, bool) or not isinstance(self.points, int) or self.points < 3:
            raise InputError(
                f"{FIELD}.points", f"a star needs an integer number of points >= 3; got {self.points!r}"
            )
        _positive(self.point_radius, "point_radius")
        _positive(self.valley_radius, "valley_radius")
        if not self.valley_radius < self.point_radius:
            raise InputError(
                f"{FIELD}.valley_radius",
                f"must be below point_radius ({self.point_radius:g} m); got {self.valley_radius:g} m",
            )
        if not (math.isfinite(self.fillet_radius) and self.fillet_radius >= 0):
            raise InputError(f"{FIELD}.fillet_radius", f"must be >= 0; got {self.fillet_radius!r}")
        self._geometry()  # refuses a fillet that does not fit the point

    @property
    def symmetry(self) -> int:
        return self.points

    @property
    def half_angle(self) -> float:
        """π/N: from a point to the next valley."""
        return math.pi / self.points

    def _sharp(self, tip: float) -> tuple[float, float, float]:
        """For a sharp point at radius `tip`: the flank's half-angle β at the point, and the fillet's centre
        c and apex on the point's axis."""
        a = self.half_angle
        valley = np.array([self.valley_radius * math.cos(a), self.valley_radius * math.sin(a)])
        flank = valley - np.array([tip, 0.0])
        beta = math.atan2(flank[1], -flank[0])  # between the flank and the axis, at the point
        centre = tip - self.fillet_radius / math.sin(beta)
        return beta, centre, centre + self.fillet_radius

    def _geometry(self) -> tuple[float, float, float, float]:
        """(sharp tip radius, β, fillet centre on the axis, polar angle where the fillet meets the flank)."""
        r_f, apex = self.fillet_radius, self.point_radius
        if r_f == 0.0:
            beta = self._sharp(apex)[0]
            return apex, beta, apex, 0.0
        try:
            tip = optimize.brentq(lambda t: self._sharp(t)[2] - apex, apex, 2 * apex + 100 * r_f)
        except ValueError:
            raise InputError(f"{FIELD}.fillet_radius", f"{r_f:g} m is larger than the point") from None
        beta, centre, _ = self._sharp(tip)
        # the tangent point: from the centre, perpendicular to the flank
        a = self.half_angle
        valley = np.array([self.valley_radius * math.cos(a), self.valley_radius * math.sin(a)])
        direction = (valley - np.array([tip, 0.0])) / np.linalg.norm(valley - np.array([tip, 0.0]))
        foot = np.array([tip, 0.0]) + direction * (r_f / math.tan(beta))
        if np.dot(foot - np.array([tip, 0.0]), direction) >= np.linalg.norm(valley - np.array([tip, 0.0])):
            raise InputError(
                f"{FIELD}.fillet_radius",
                f"{r_f:g} m does not fit the point: the fillet would reach past the valley (a smaller "
                "fillet, fewer points or a deeper valley)",
            )
        if centre <= 0:
            raise InputError(f"{FIELD}.fillet_radius", f"{r_f:g} m is larger than the point")
        return tip, beta, centre, math.atan2(foot[1], foot[0])

    def radius_at(self, theta: np.ndarray) -> np.ndarray:
        """r_b(θ): the fillet arc near each point, the flank elsewhere (mirror and N-fold periodic)."""
        a = self.half_angle
        t = np.mod(np.asarray(theta, dtype=float), 2 * a)
        t = np.where(t > a, 2 * a - t, t)  # the mirror about the valley
        tip, _, centre, meet = self._geometry()
        valley = np.array([self.valley_radius * math.cos(a), self.valley_radius * math.sin(a)])
        normal = np.array([-(valley[1]), valley[0] - tip])  # normal of the flank line
        flank = normal @ np.array([tip, 0.0]) / (normal[0] * np.cos(t) + normal[1] * np.sin(t))
        r_f = self.fillet_radius
        arc = centre * np.cos(t) + np.sqrt(np.clip(r_f**2 - (centre * np.sin(t)) ** 2, 0.0, None))
        return np.where(t < meet, arc, flank)

    def describe(self) -> dict:
        return {
            "shape": "star",
            "points": self.points,
            "point_radius_m": self.point_radius,
            "valley_radius_m": self.valley_radius,
            "fillet_radius_m": self.fillet_radius,
        }


@dataclass(frozen=True)
class PolygonBore:
    """A closed polygon (vertices (y, z) [m], in order), star-shaped about the axis."""

    vertices: tuple[tuple[float, float], ...]

    #: No symmetry is assumed: the solid takes the whole cross-section.
    symmetry = 0

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
            raise InputError(f"{FIELD}.vertices", "needs at least three finite (y, z) points [m]")
        # tuples whatever a script gave (lists, an array): the grain's geometry is cached by its bore
        object.__setattr__(self, "vertices", tuple((float(y), float(z)) for y, z in v))
        angle = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
        steps = np.diff(np.append(angle, angle[0] + 2 * np.pi * np.sign(angle[-1] - angle[0] or 1)))
        if not (np.all(steps > 0) or np.all(steps < 0)) or not math.isclose(abs(steps.sum()), 2 * np.pi):
            raise InputError(
                f"{FIELD}.vertices",
                "must go once around the axis, each ray from the axis crossing the bore once (a star-shaped "
                "polygon); this one crosses itself or does not enclose the axis",
            )

    def _polar(self) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(self.vertices, dtype=float)
        angle = np.arctan2(v[:, 1], v[:, 0])
        if np.unwrap(angle)[-1] < np.unwrap(angle)[0]:
            v, angle = v[::-1], angle[::-1]
        start = int(np.argmin(np.mod(angle, 2 * np.pi)))
        return np.roll(v, -start, axis=0), np.roll(np.mod(angle, 2 * np.pi), -start)

    def radius_at(self, theta: np.ndarray) -> np.ndarray:
        v, angle = self._polar()
        t = np.mod(np.asarray(theta, dtype=float), 2 * np.pi)
        ends = np.append(angle, angle[0] + 2 * np.pi)
        k = np.clip(
            np.searchsorted(ends, np.where(t < angle[0], t + 2 * np.pi, t), side="right") - 1, 0, len(v) - 1
        )
        p, q = v[k], v[(k + 1) % len(v)]
        direction = np.stack([np.cos(t), np.sin(t)], axis=-1)
        edge = q - p
        # ray ρ d = p + s edge: ρ = (p × edge) / (d × edge)
        cross = direction[..., 0] * edge[..., 1] - direction[..., 1] * edge[..., 0]
        return (p[..., 0] * edge[..., 1] - p[..., 1] * edge[..., 0]) / cross

    def describe(self) -> dict:
        return {"shape": "polygon", "vertices_m": [list(map(float, p)) for p in self.vertices]}


@dataclass(frozen=True)
class Bore:
    """The bore along the grain: `section` over x in [start, end] (the whole length by default), a circle of
    `outside_radius` elsewhere (a finocyl), blended linearly over `blend` [m] at each end of the section."""

    section: CircularBore | StarBore | PolygonBore
    start: float = 0.0
    end: float = math.inf
    outside_radius: float | None = None
    blend: float = 0.0

    def __post_init__(self) -> None:
        if not (0.0 <= self.start < self.end):
            raise InputError(
                f"{FIELD}.star_from", f"needs 0 <= star_from < star_to; got {self.start}, {self.end}"
            )
        finocyl = self.start > 0.0 or math.isfinite(self.end)
        if finocyl and self.outside_radius is None:
            raise InputError(
                f"{FIELD}.radius", "a finocyl (star over part of the length) needs the circle's radius"
            )
        if self.outside_radius is not None:
            _positive(self.outside_radius, "radius")

    @property
    def symmetry(self) -> int:
        return self.section.symmetry

    @property
    def uniform(self) -> bool:
        """The same section along the whole grain (no finocyl): the grain is its own mirror image about its
        mid-length (:mod:`modal_model.grain.mirror`)."""
        return self.outside_radius is None

    @property
    def circular(self) -> bool:
        """A circle along the whole grain (no finocyl): its torsion field is axisymmetric."""
        return isinstance(self.section, CircularBore) and self.outside_radius is None

    def radius_at(self, theta: np.ndarray, x: np.ndarray) -> np.ndarray:
        """r_b(θ, x) [m], θ and x broadcast."""
        inside = self.section.radius_at(theta)
        if self.outside_radius is None:
            return np.broadcast_to(inside, np.broadcast(np.asarray(theta), np.asarray(x)).shape).copy()
        x = np.asarray(x, dtype=float)
        if self.blend > 0:
            weight = np.clip(np.minimum(x - self.start, self.end - x) / self.blend + 0.5, 0.0, 1.0)
        else:
            weight = ((x >= self.start) & (x <= self.end)).astype(float)
        return weight * inside + (1.0 - weight) * self.outside_radius

    def describe(self) -> dict:
        out = self.section.describe()
        if self.outside_radius is not None:
            out |= {"star_from_m": self.start, "star_to_m": self.end, "outside_radius_m": self.outside_radius}
        return out
