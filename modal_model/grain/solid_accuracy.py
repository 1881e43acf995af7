"""How accurate the solid grain's torsional frequencies are, and a mesh that is as accurate as asked.

The estimate is a-posteriori, from two meshes (Richardson): the same grain on the mesh and on the nested
one twice as coarse in every direction (:class:`MeshDensity`: the mesh the accuracy picks is a coarse one
with every element cut in two), the torsional fixed-interface modes paired in order, and the fine mesh's
relative error taken as

    e = |ω_coarse − ω_fine| / ω_fine / (r^p − 1),     r = 2,

p the element's order (:class:`modal_model.grain.solid.MeshRule`: 4 for P2/P1, whose eigenvalues converge
as h⁴; 4 for P3/P2 too, measured on the star, whose fillet holds it there; a circle keeps P2/P1).

The refinement must be the same in every direction: the Taylor–Hood frequencies are not bounds (a mixed
method), the errors of the directions can have opposite signs, and a coarse mesh refined unevenly
measured 40 times too small an error on one mode. Checked against the exact modes of
a circular bore and against an independent CalculiX model of the star (tests, docs/VALIDATION.md
section 11). Where the estimate exceeds the accuracy asked and the mesh is the accuracy's choice, the mesh
is refined by the factor the estimate predicts and solved again, up to :data:`ROUNDS` times; what was
reached is said either way. A mesh the case gives outright is estimated against its counts halved (exact
where they are even).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .continuum import GrainReduction, craig_bampton, fixed_face_modes
from .solid import MeshDensity, SolidGrain, SolidSettings, mesh_density, mesh_rule, solid_mesh
from .solid_fields import mode_characters

#: The modes the accuracy is about: the first this many torsional fixed-interface modes.
TORSIONAL_MODES = 10
#: Refinements after the first estimate, at most.
ROUNDS = 2
#: The accuracy counts as reached where the estimate is this many times below it: against the exact modes
#: of a circular bore the true errors were 1.04 to 1.27 times the estimate, against CalculiX's converged
#: star 0.96 to 1.9 times (the fillet's notch slows the convergence below h⁴ at these meshes); against a
#: finer reference the largest true error was 1.34 times the largest estimate at 1e-3 and 1.69 at 3e-4 on
#: P2/P1 (on a mode whose reference is that uncertain), 0.93 and 1.25 at 3e-4 and 1e-4 on P3/P2, which
#: meshes those accuracies now (docs/VALIDATION.md section 17).
SAFETY = 1.5
#: A refinement aims this much below the accuracy asked.
MARGIN = 0.8


@dataclass(frozen=True)
class GrainAccuracy:
    """The a-posteriori error of a solid grain's torsional frequencies (result object).

    Attributes
    ----------
    requested : float
        The accuracy asked for (relative).
    estimate : numpy.ndarray
        Each torsional mode's estimated relative error, in the order of `modes`.
    modes : numpy.ndarray
        Their indices among the reduction's fixed-interface modes.
    mesh, coarse : MeshDensity
        The mesh the answer is on and the coarser one of the estimate.
    ratio : float
        The refinement between them (2: nested).
    given : bool
        The case gave the mesh (no refinement).
    """

    requested: float
    estimate: np.ndarray
    modes: np.ndarray
    mesh: MeshDensity
    coarse: MeshDensity
    ratio: float = 2.0
    given: bool = False

    @property
    def largest(self) -> float:
        return float(self.estimate.max()) if self.estimate.size else float("nan")

    @property
    def reached(self) -> bool:
        """The estimate, times :data:`SAFETY`, within the accuracy asked."""
        return bool(self.estimate.size) and SAFETY * self.largest <= self.requested

    def describe(self) -> dict:
        return {
            "requested": self.requested,
            "estimated_largest": self.largest,
            "reached": self.reached,
            "reached_means": f"{SAFETY:g} times the estimate within the accuracy asked",
            "estimated": [float(e) for e in self.estimate],
            "torsional_modes": [int(k) for k in self.modes],
            "method": (
                f"Richardson from two meshes, order {self.mesh.rule.order:g}, refinement {self.ratio:.3g}"
            ),
            "mesh": self.mesh.describe(),
            "coarse_mesh": self.coarse.describe(),
            "mesh_given": self.given,
        }


def torsional_modes(fe, shapes: np.ndarray, count: int = TORSIONAL_MODES) -> np.ndarray:
    """Indices of the first `count` columns of `shapes` whose character is torsional."""
    characters = mode_characters(fe, shapes)
    return np.flatnonzero(np.array(characters) == "torsional")[:count]


def richardson(fine: np.ndarray, coarse: np.ndarray, ratio: float, order: float) -> np.ndarray:
    """The fine values' relative error from the same quantities on a mesh `ratio` times coarser, for a
    convergence of `order` in the element size."""
    n = min(fine.size, coarse.size)
    return np.abs(coarse[:n] - fine[:n]) / np.abs(fine[:n]) / (ratio**order - 1.0)


def _torsional_frequencies(grain: SolidGrain, density: MeshDensity, station_x: np.ndarray, count: int):
    """The first torsional fixed-interface frequencies [rad/s] of `grain` on the mesh `density`."""
    fe = solid_mesh(grain, **density.counts, breaks=station_x)
    omega, shapes = fixed_face_modes(fe, min(count, fe.n_dofs - fe.bonded.size - 2))
    return omega[torsional_modes(fe, shapes)]


def converged_reduction(
    grain: SolidGrain,
    settings: SolidSettings,
    stations: tuple[str, ...],
    station_x: np.ndarray,
    n_modes: int,
) -> GrainReduction:
    """The grain's Craig–Bampton reduction on a mesh as accurate as `settings` ask (module docstring), its
    :class:`GrainAccuracy` as ``accuracy``; with no fixed-interface mode (a rigid propellant) the mesh is
    the accuracy's choice and nothing is estimated."""
    rule = mesh_rule(grain, settings)
    level = rule.level(settings.accuracy)
    density = mesh_density(grain, settings)
    count = max(n_modes, 2 * TORSIONAL_MODES)
    for round_ in range(ROUNDS + 1):
        coarse = density.coarse()
        # the coarse mesh's modes on the second core while this one builds the fine reduction: SuperLU and
        # the assembly's array products release the GIL (measured: two factorizations 1.7x faster)
        with ThreadPoolExecutor(max_workers=1) as pool:
            pending = (
                pool.submit(_torsional_frequencies, grain, coarse, station_x, count) if n_modes else None
            )
            fe = solid_mesh(grain, **density.counts, breaks=station_x)
            red = craig_bampton(fe, stations, station_x, n_modes)
            if pending is None:
                return red
            omega_c = pending.result()
        modes = torsional_modes(fe, red.basis[:, red.n_stations : red.n_stations + n_modes])
        ratio = density.ratio(coarse)
        estimate = richardson(red.omega[modes], omega_c, ratio, rule.order)
        accuracy = GrainAccuracy(settings.accuracy, estimate, modes[: estimate.size], density, coarse, ratio,
                                 settings.mesh_given)  # fmt: skip
        if accuracy.reached or settings.mesh_given or round_ == ROUNDS or not estimate.size:
            break
        level *= (SAFETY * accuracy.largest / (MARGIN * settings.accuracy)) ** (1.0 / rule.level_order)
        try:
            density = mesh_density(grain, settings, level)
        except InputError as exc:  # say what the work so far reached: an accuracy the user can have
            solved = f"the mesh solved ({fe.n_dofs:,} unknowns) would count {SAFETY * accuracy.largest:.2g}"
            raise InputError(
                exc.field,
                f"{exc.message}: {solved} as reached ({SAFETY:g} times its estimated error, "
                f"{accuracy.largest:.2g})",
            ) from None
    return red.with_accuracy(accuracy)
