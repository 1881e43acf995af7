"""The propellant grain as a three-dimensional, nearly incompressible solid: mixed finite elements.

The grain, R0 (the bonded radius) outside, any star-shaped bore inside (:mod:`modal_model.grain.bore`), 0 <= x
<= L along its axis, is linear elastic and isotropic with shear modulus G and Poisson's ratio ν close to ½
(the propellant's binder is a rubber: ν = 0.4995 by default, a bulk modulus K = 2G(1 + ν)/(3(1 − 2ν)) of about
1000 G, i.e. 1.5 GPa for G = 1.4 MPa, as measured bulk moduli of composite propellants, 1-5 GPa). Displacement
elements lock as ν → ½ (they cannot represent isochoric fields; shown in docs/VALIDATION.md): the pressure is
an unknown of its own, p = K div u, with the energy

    U = ½ ∫ 2G dev ε(u) : dev ε(u) dV + ∫ p div u dV − ½ ∫ p²/K dV,    T = ½ ∫ δ |u̇|² dV,

on Taylor–Hood tetrahedra (quadratic displacement, linear continuous pressure: inf-sup stable, scikit-fem;
or, for a bore with points at accuracies tighter than the default, cubic displacement and quadratic pressure,
:mod:`modal_model.grain.cubic_element`).
The pressure is scaled by G (p = G p̂) so both unknowns are of the order of a strain. Static solutions
and modes satisfy the pressure's equation, so the reduced matrices of
:func:`modal_model.grain.continuum.craig_bampton` on them are the condensed ones; their shear part Vᵀ A V (∝
G) is kept apart, because a Prony law relaxes the shear modulus and not the bulk one.

Mesh: structured, mapped. A hexahedral grid in (s, θ, x), s from the bore (0) to R0 (1), is mapped to
r = r_b(θ, x) + s (R0 − r_b(θ, x)), with the angular nodes spaced evenly along the bore's arc length (so a
point's fillet gets its share), axial nodes at every station's x (the bond's piecewise-linear rotation
is then exact), and each hexahedron cut into six tetrahedra along its main diagonal (Kuhn), conforming
throughout. Curved: every node of the geometry is the map of its (s, θ, x), quadratic for P2/P1 and
cubic for P3/P2, so the bore, its fillets and the case are curved as they are.

Symmetry: the torsion-relevant field of a bore with N mirror planes through its points and N through its
valleys is antisymmetric about each plane (a rotation about the axis changes sign under a reflection), so
one half-sector 0 <= θ <= π/N carries it, with u_x = 0, u·e_r = 0 and p = 0 on both cut planes and u·e_θ
free; its matrices times 2N are the grain's. Verified against the whole cross-section (tests). A polygon
bore without symmetry takes the whole cross-section.

Mirror: a bore the same along the whole grain (not a finocyl) is meshed as its own mirror image about
x = L/2: nodes at each station and at its image, an even number of axial elements (the middle one cut at
L/2 where the count is odd), the upper half's cells the lower half's reflected (one diagonal throughout
is not symmetric). Its solves and modes then split into an even and an odd class, factored on the two
cores at once (:mod:`modal_model.grain.mirror`). A station within an eighth of an element of another's
image is not mirrored (the mesh would need a sliver element).

The bonded face r = R0 turns with the case: u = θ(x) e_x × r, θ(x) the stations' rotations interpolated
linearly in x (:func:`modal_model.grain.continuum.hat_functions`), as the continuum grain's.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse

from ..errors import InputError
from .bore import Bore
from .continuum import _axial_grid, _same_geometry, hat_functions
from .mirror import Mirror
from .solid_assembly import solid_matrices


@dataclass(frozen=True)
class MeshRule:
    """How an element's mesh follows from the accuracy asked (:func:`mesh_density`): the counts of level 1
    (elements across the wall, around a half-sector, along the grain per wall thickness and radial element;
    a circle's torsion-class field, nearly axisymmetric, needs `circle_angular` around at every level), a
    star's grading toward the bore (s^radial_grading across the wall) and toward each point's fillet
    ((arc fraction)^angular_grading along the bore: the fillet is a notch the torsional field bends
    around; a circle is not graded), the first ten torsional modes' error at level 1 and how it falls with
    the level (the level rule's order: the counts do not all grow as ℓ), the order in the element size the
    two-mesh estimate assumes (between a mesh and its nested half), and about how many unknowns a
    hexahedral cell holds (a bound of the cost)."""

    elements: str
    radial: int
    angular: int
    circle_angular: int
    axial_per_thickness: float
    radial_grading: float
    angular_grading: float
    level_error: float
    level_order: float
    order: float
    cell_dofs: int

    def level(self, accuracy: float) -> float:
        """The level ℓ = (level_error / accuracy)^(1/level_order) whose mesh is good to `accuracy`."""
        return (self.level_error / accuracy) ** (1.0 / self.level_order)


#: Taylor–Hood P2/P1, from the measured convergence (docs/VALIDATION.md section 17): at level 1 the first
#: ten torsional modes of the circular and the star bore are within 5e-4 of the converged ones (4.1e-4
#: circle, about 4.8e-4 star), most of it the radial count's (a second radial harmonic is among them); the
#: axial count (up to 8 axial half-waves) errs a third as much, the angular one an eighth, so the angular
#: count grows as ℓ^½. The grading exponents were chosen against CalculiX's converged star among 1 to 2:
#: without them the default mesh's tenth torsional frequency was 1.7e-3 high and the two-mesh estimate 7
#: times too small. P2 eigenvalues converge as h⁴; 8 P2 nodes and a P1 pressure a cell: 28 unknowns.
QUADRATIC = MeshRule("taylor-hood", 6, 6, 2, 1.2, 1.5, 1.6, 5e-4, 4.0, 4.0, 28)
#: Taylor–Hood P3/P2 on cubic geometry (:mod:`modal_model.grain.cubic_element`), against the finer CalculiX
#: star (docs/VALIDATION.md section 17): level 1 (4 × 4 × 0.8 per thickness) errs 4.8e-4, the tenth mode's
#: (at the star's points: the radial count's); the grading toward the bore and the fillets must be stronger
#: than P2/P1's (with P2/P1's the pairs converged at orders 2.1 to 8.4 and the estimate twice too small);
#: with it the pairs converged at 4.0 to 6.7, so the estimate assumes 4 (it was 0.59 to 0.92 of the true
#: error: safe). From level to level the largest error falls more slowly, at 2.7 to 3.0 (4.8e-4, 1.4e-4 at
#: 6 × 6, 7.5e-5 at 8 × 6: the tenth mode's radial rate, the angular count growing as ℓ^½): the level rule
#: takes 3, so 1e-4 is one round. 27 P3 nodes and 8 P2 pressures a cell: about 90 unknowns.
CUBIC = MeshRule("taylor-hood-3", 4, 4, 2, 0.8, 2.0, 2.2, 5e-4, 3.0, 4.0, 90)
#: Accuracies below this mesh a bore with points with the cubic element (the star at 1e-4 in 150 s and 6.8 GB
#: against P2/P1's 563 s and 14.2 GB in the same spell; at 3e-4 1.1-1.2 times faster and 1.4e-4 against
#: 2.4e-4 achieved, docs/VALIDATION.md section 17); the
#: default and looser ones keep P2/P1, calibrated and tested against CalculiX, and so does a circle at any
#: accuracy (P2/P1 gives it 1e-4 in 3 s, P3/P2 in 9: its field is smooth, and a cubic unknown costs more).
CUBIC_BELOW = 1e-3
#: The accuracy asked for by default: the first ten torsional modes' relative error.
ACCURACY = 1e-3
#: A mesh above this many unknowns is refused (memory: about 30 kB per P2/P1 unknown, 45 kB per P3/P2 one,
#: most of it the factor).
MAX_DOFS = 200_000
#: The element choices of :func:`solid_mesh`.
ELEMENTS = {
    "taylor-hood": "Taylor-Hood P2/P1 tetrahedra",
    "taylor-hood-3": "Taylor-Hood P3/P2 tetrahedra",
    "p1": "P1 tetrahedra (displacement only)",
    "p2": "P2 tetrahedra (displacement only)",
}
#: Each element's rule (the displacement elements, a demonstration only, mesh as P2/P1 does).
RULES = {"taylor-hood": QUADRATIC, "taylor-hood-3": CUBIC, "p1": QUADRATIC, "p2": QUADRATIC}
#: Poisson's ratio when the case gives none (module docstring).
POISSON_RATIO = 0.4995


@dataclass(frozen=True)
class MeshDensity:
    """Elements across the wall, around one half-sector (a polygon's whole section: per sixteenth), and
    along the grain (before the stations' nodes are added), each then cut into `split` along every
    direction: a mesh of split 2 nests the one of split 1 exactly (what the error estimate needs); and the
    elements (:data:`ELEMENTS`)."""

    radial: int
    angular: int
    axial: int
    split: int = 1
    elements: str = "taylor-hood"

    @property
    def rule(self) -> MeshRule:
        return RULES[self.elements]

    @property
    def counts(self) -> dict:
        """The keywords of :func:`solid_mesh`."""
        n = self.split
        return {"radial_elements": n * self.radial, "angular_elements": n * self.angular,
                "axial_elements": self.axial, "axial_split": n, "elements": self.elements}  # fmt: skip

    def coarse(self) -> MeshDensity:
        """The nested mesh twice as coarse (split 1), or, for a mesh of split 1, every count halved."""
        if self.split > 1:
            return dataclasses.replace(self, split=1)
        halves = (max(1, math.ceil(n / 2)) for n in (self.radial, self.angular, self.axial))
        return MeshDensity(*halves, elements=self.elements)

    def ratio(self, coarse: MeshDensity) -> float:
        """The element size's refinement from `coarse` to this mesh: 2 where nested, else the counts' ratios'
        geometric mean."""
        if coarse == self.coarse() and self.nested:
            return 2.0
        mine, theirs = self.counts, coarse.counts
        keys = ("radial_elements", "angular_elements")
        ratios = [mine[k] / theirs[k] for k in keys]
        ratios.append(
            mine["axial_elements"] * mine["axial_split"] / (theirs["axial_elements"] * theirs["axial_split"])
        )
        return float(np.prod(ratios) ** (1.0 / 3.0))

    @property
    def nested(self) -> bool:
        """Whether :meth:`coarse` is nested in this mesh at a ratio of exactly 2."""
        return self.split == 2 or all(n % 2 == 0 for n in (self.radial, self.angular, self.axial))

    def describe(self) -> dict:
        n = self.split
        return {"radial_elements": n * self.radial, "angular_elements": n * self.angular,
                "axial_elements_before_stations": n * self.axial,
                "elements": ELEMENTS[self.elements]}  # fmt: skip


@dataclass(frozen=True)
class SolidSettings:
    """What ``[coupling.solid]`` says: the bore along the grain, Poisson's ratio, the accuracy asked of the
    torsional frequencies (the mesh follows from it, :func:`mesh_density`) or a mesh given outright."""

    bore: Bore
    poisson_ratio: float = POISSON_RATIO
    accuracy: float = ACCURACY
    radial_elements: int | None = None
    angular_elements: int | None = None
    axial_elements: int | None = None

    def __post_init__(self) -> None:
        if not (0.0 < self.poisson_ratio < 0.5):
            raise InputError(
                "coupling.solid.poisson_ratio", f"must be in (0, 0.5); got {self.poisson_ratio!r}"
            )
        a = self.accuracy
        if isinstance(a, bool) or not isinstance(a, int | float) or not (1e-6 <= a <= 0.1):
            raise InputError("coupling.solid.accuracy", f"must be a number in [1e-6, 0.1]; got {a!r}")
        for name in ("radial_elements", "angular_elements", "axial_elements"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
                raise InputError(f"coupling.solid.{name}", f"must be an integer >= 1; got {value!r}")

    @property
    def mesh_given(self) -> bool:
        """Whether the case fixes the mesh (any count given) rather than the accuracy choosing it."""
        return any(n is not None for n in (self.radial_elements, self.angular_elements, self.axial_elements))

    def describe(self) -> dict:
        names = ("radial_elements", "angular_elements", "axial_elements")
        mesh = {k: getattr(self, k) for k in names if getattr(self, k) is not None}
        return {
            "bore": self.bore.describe(),
            "poisson_ratio": self.poisson_ratio,
            "accuracy": self.accuracy,
        } | ({"mesh": mesh} if mesh else {})


@dataclass(frozen=True)
class SolidGrain:
    """A case-bonded grain as a solid: bonded radius R0 [m], length L [m], bore, density δ [kg/m³], shear
    modulus G [Pa], Poisson's ratio ν."""

    outer_radius: float
    length: float
    bore_shape: Bore
    density: float
    shear_modulus: float
    poisson_ratio: float = POISSON_RATIO

    def __post_init__(self) -> None:
        if not (0.0 < self.poisson_ratio < 0.5):
            raise InputError(
                "coupling.solid.poisson_ratio", f"must be in (0, 0.5); got {self.poisson_ratio!r}"
            )
        for name in ("outer_radius", "length", "density", "shear_modulus"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise InputError(f"propellant.{name}", f"must be finite and > 0; got {value!r}")
        largest = _largest_bore_radius(self.bore_shape, self.length)
        if largest >= self.outer_radius:
            raise InputError(
                "coupling.solid",
                f"the bore must stay inside the bonded radius R0 = {self.outer_radius:g} m; it reaches "
                f"{largest:g} m",
            )

    @property
    def bulk_modulus(self) -> float:
        nu = self.poisson_ratio
        return 2.0 * self.shear_modulus * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu))

    def area(self, x: float = 0.0) -> float:
        """The cross-section's area at x [m²]."""
        return _section_area(self.bore_shape, self.outer_radius, float(x))

    def bore(self, x: np.ndarray) -> np.ndarray:
        """The circular bore of the same area at x [m] (the slices' and the bond stress's equivalent)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.array([math.sqrt(self.outer_radius**2 - self.area(float(xi)) / math.pi) for xi in x])
        return out if out.size > 1 else out[0]

    def polar_inertia(self) -> float:
        """∫ δ r² dV [kg·m²]: ¼ δ ∫∫ (R0⁴ − r_b⁴) dθ dx."""
        theta = np.linspace(0.0, 2 * np.pi, 2049)
        x = np.linspace(0.0, self.length, 401)
        rb = self.bore_shape.radius_at(theta[:, None], x[None, :])
        inner = np.trapezoid(self.outer_radius**4 - rb**4, theta, axis=0)
        return float(0.25 * self.density * np.trapezoid(inner, x))

    def mass(self) -> float:
        x = np.linspace(0.0, self.length, 201)
        return float(self.density * np.trapezoid([self.area(xi) for xi in x], x))


#: Geometry alone, cached: a study's samples vary the grain's modulus or density and build a grain 8 times
#: each (the bore's sampling and the sections' areas were 5 ms of the solid's 23 ms a sample).
@functools.lru_cache(maxsize=64)
def _largest_bore_radius(bore: Bore, length: float) -> float:
    """The bore's largest radius over the grain [m], sampled (721 angles, 41 stations)."""
    theta = np.linspace(0.0, 2 * np.pi, 721)
    x = np.linspace(0.0, length, 41)
    return float(bore.radius_at(theta[:, None], x[None, :]).max())


@functools.lru_cache(maxsize=1024)
def _section_area(bore: Bore, outer_radius: float, x: float) -> float:
    """The area between the case and the bore at x [m²]."""
    theta = np.linspace(0.0, 2 * np.pi, 4097)
    rb = bore.radius_at(theta, x)
    return float(0.5 * np.trapezoid(outer_radius**2 - rb**2, theta))


def _wall(grain: SolidGrain) -> float:
    """The wall's thickness at the bore's valleys [m] (its largest: where the axial count is set)."""
    symmetry = grain.bore_shape.symmetry
    return grain.outer_radius - grain.bore_shape.section.radius_at(np.array([np.pi / max(symmetry, 1)]))[0]


def _grading(grain: SolidGrain, rule: MeshRule) -> tuple[float, float]:
    """(radial, angular) grading of a bore with points (:class:`MeshRule`); a circle's field is smooth:
    none (it measured worse)."""
    return (1.0, 1.0) if grain.bore_shape.circular else (rule.radial_grading, rule.angular_grading)


def _axial(radial: int, length: float, wall: float, rule: MeshRule) -> int:
    return max(2, math.ceil(rule.axial_per_thickness * radial * length / wall - 1e-9))


def mesh_rule(grain: SolidGrain, settings: SolidSettings) -> MeshRule:
    """The element the settings mesh `grain` with: Taylor–Hood P3/P2 (:data:`CUBIC`) for a bore with points
    at accuracies tighter than :data:`CUBIC_BELOW`, else P2/P1 (a mesh the case gives, a circle)."""
    cubic = not (settings.mesh_given or grain.bore_shape.circular) and settings.accuracy < CUBIC_BELOW
    return CUBIC if cubic else QUADRATIC


def mesh_density(grain: SolidGrain, settings: SolidSettings, level: float | None = None) -> MeshDensity:
    """The mesh for the settings' accuracy (or the counts they give), on the element of
    :func:`mesh_rule`: at level ℓ (:meth:`MeshRule.level`), ℓ times the level-1 radial count, ℓ^½ times
    the angular one (a circle's fixed), the axial count the rule's per wall thickness along the grain
    times the radial one; each rounded up to an even count (a coarse mesh split in two,
    :class:`MeshDensity`). `level` overrides the accuracy's (a refinement after an estimate,
    :mod:`modal_model.grain.solid_accuracy`). Refused above :data:`MAX_DOFS`."""
    rule = mesh_rule(grain, settings)
    if level is None:
        level = rule.level(settings.accuracy)
    bore = grain.bore_shape
    circle = bore.circular
    wall = _wall(grain)
    if settings.mesh_given:  # as given, the rest from level 1
        radial = settings.radial_elements or rule.radial
        around = settings.angular_elements or (rule.circle_angular if circle else rule.angular)
        along = settings.axial_elements or _axial(radial, grain.length, wall, rule)
        density = MeshDensity(radial, around, along, elements=rule.elements)
    else:  # half the level's counts, each element split in two: the estimate's coarse mesh is nested
        half = max(1, math.ceil(rule.radial * level / 2 - 1e-9))
        angular = rule.circle_angular / 2 if circle else rule.angular * math.sqrt(level) / 2
        around = max(1, math.ceil(angular - 1e-9))
        density = MeshDensity(half, around, _axial(half, grain.length, wall, rule), 2, rule.elements)
    radial, around, along = (density.split * n for n in (density.radial, density.angular, density.axial))
    # a bore without mirror planes is meshed whole, 8 times the count around
    dofs = rule.cell_dofs * radial * around * along * (1 if bore.symmetry else 8)
    if dofs > MAX_DOFS:
        asked = "the mesh given" if settings.mesh_given else f"accuracy {settings.accuracy:g}"
        raise InputError(
            "coupling.solid" if settings.mesh_given else "coupling.solid.accuracy",
            f"{asked} needs {radial} x {around} x {along} elements, about {dofs:,} unknowns: more than the "
            f"{MAX_DOFS:,} this machine's solver takes (docs/VALIDATION.md section 17 gives the cost per "
            "accuracy); ask for less",
        )
    return density


def _arc_length_angles(
    grain: SolidGrain, start: float, stop: float, count: int, grading: float = 1.0
) -> np.ndarray:
    """`count` + 1 angles from `start` to `stop` along the bore's arc length at mid-grain, the fraction of
    it at node j (j/count)^grading: even for 1, closer together toward `start` (a point's fillet) above."""
    theta = np.linspace(start, stop, 4001)
    r = grain.bore_shape.radius_at(theta, 0.5 * grain.length)
    y, z = r * np.cos(theta), r * np.sin(theta)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))])
    return np.interp(s[-1] * np.linspace(0.0, 1.0, count + 1) ** grading, s, theta)


def _mapped(grain: SolidGrain, params: np.ndarray) -> np.ndarray:
    """(x, y, z) of points given as (s, θ, x): r = r_b(θ, x) + s (R0 − r_b(θ, x))."""
    s, theta, x = params
    rb = grain.bore_shape.radius_at(theta, x)
    r = rb + s * (grain.outer_radius - rb)
    return np.stack([x, r * np.cos(theta), r * np.sin(theta)])


def _kuhn(shape: tuple[int, int, int]) -> np.ndarray:
    """Tetrahedra (4, 6 · cells) of a structured grid of `shape` nodes (i fastest), six per hexahedron, all
    cut along the same main diagonal: conforming across every face."""
    ni, nj, nk = shape
    i, j, k = np.meshgrid(np.arange(ni - 1), np.arange(nj - 1), np.arange(nk - 1), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()

    def node(a, b, c):
        return (i + a) + ni * ((j + b) + nj * (k + c))

    tets = []
    for order in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
        corner = [0, 0, 0]
        path = [node(*corner)]
        for axis in order:
            corner[axis] = 1
            path.append(node(*corner))
        tets.append(np.stack(path))
    return np.concatenate(tets, axis=1)


@dataclass(frozen=True, eq=False)
class VectorDofs:
    """The displacement's unknowns as scikit-fem's ``ElementVector`` numbers them (component k of scalar
    node n is 3n + k), without building that basis (its 30 vector functions cost more than the assembly).

    Attributes
    ----------
    nodes : numpy.ndarray
        (3, scalar nodes): where each node is [m].
    """

    nodes: np.ndarray = field(repr=False)

    @property
    def N(self) -> int:  # scikit-fem's name
        return 3 * self.nodes.shape[1]

    @property
    def doflocs(self) -> np.ndarray:
        return np.repeat(self.nodes, 3, axis=1)

    def split_indices(self) -> list[np.ndarray]:
        n = np.arange(self.nodes.shape[1])
        return [3 * n + k for k in range(3)]


@dataclass(frozen=True, eq=False)
class SolidMesh:
    """The assembled mixed FE model of a solid grain, the cut planes' conditions applied (result object).

    The unknowns are the reduced ones, w = [displacement dofs left by the cut planes; scaled pressures];
    `expand` gives the full displacement vector u = expand @ w. Everything is the whole grain's (a
    half-sector's matrices are multiplied by the number of half-sectors).

    Attributes
    ----------
    grain : SolidGrain
    mesh, pressure : skfem objects
    displacement : VectorDofs
    mass, stiffness, shear : scipy.sparse.csr_matrix
        Over w: the mass, the whole mixed stiffness [[A, Bᵀ], [B, −C]] and its shear part [[A, 0], [0, 0]].
    bonded : numpy.ndarray
        Indices of w on the bonded face.
    expand : scipy.sparse.csr_matrix
        (displacement dofs in the skfem basis's order, len(w)): u = expand @ w; its columns are orthonormal
        (a unit component, or a cut-plane node's unit e_θ), zero for the pressures.
    displacement_mass : scipy.sparse.csr_matrix
        The mesh's mass over the full displacement dofs (one sector's, the cut planes' conditions not
        applied): what a mode's kinetic energy per direction is read with.
    sectors : int
        How many copies of the mesh make the grain (2N for a half-sector, 1 for the whole section).
    half_angle : float
        The mesh's angular extent [rad] (π/N; 2π for the whole section).
    faces : dict
        The scalar nodes on the "bore" and on the "bonded" face (found by the boundary's facets).
    corner_weights : scipy.sparse.csr_matrix
        (scalar nodes, vertices): the bonded nodes' rows of the P1-in-P_k interpolation (their barycentric
        coordinates), what lumps their forces onto the face's corners (the bond stress).
    mirror : Mirror or None
        The reflection x → L − x of w where the mesh is its own mirror image (:func:`solid_mesh`): the
        solves and the modes then split into two classes (:mod:`modal_model.grain.mirror`).
    """

    grain: SolidGrain
    mesh: object = field(repr=False)
    displacement: VectorDofs = field(repr=False)
    pressure: object = field(repr=False)
    mass: sparse.csr_matrix = field(repr=False)
    stiffness: sparse.csr_matrix = field(repr=False)
    shear: sparse.csr_matrix = field(repr=False)
    bonded: np.ndarray = field(repr=False)
    expand: sparse.csr_matrix = field(repr=False)
    displacement_mass: sparse.csr_matrix = field(repr=False)
    sectors: int
    half_angle: float
    faces: dict = field(default_factory=dict, repr=False)
    corner_weights: sparse.csr_matrix | None = field(default=None, repr=False)
    mirror: Mirror | None = field(default=None, repr=False)
    settings: dict = field(default_factory=dict)
    #: Rows that depend on the geometry alone (:meth:`rotation_rows`), shared with the meshes :meth:`scaled`
    #: makes: a study's samples of another material reuse them.
    geometry_rows: dict = field(default_factory=dict, repr=False)

    @property
    def n_dofs(self) -> int:
        return int(self.stiffness.shape[0])

    def scaled(self, grain: SolidGrain) -> SolidMesh:
        """The same mesh for `grain`, which differs from this one only in density and shear modulus: the
        masses scale with δ, the whole mixed stiffness with G (the pressure is scaled by G, and the bulk
        modulus is proportional to G at a fixed Poisson's ratio)."""
        rho = grain.density / self.grain.density
        g = grain.shear_modulus / self.grain.shear_modulus
        return dataclasses.replace(
            self,
            grain=_same_geometry(self.grain, grain),
            mass=self.mass * rho,
            displacement_mass=self.displacement_mass * rho,
            stiffness=self.stiffness * g,
            shear=self.shear * g,
        )

    @functools.cached_property
    def _nodes(self) -> np.ndarray:
        """(3, displacement dofs / 3): where each displacement node is."""
        return self.displacement.doflocs[:, self.displacement.split_indices()[0]]

    def rigid_rotation(self) -> np.ndarray:
        """w of a unit rotation about the axis (u = e_x × r): its row with the mass gives the momentum."""
        y, z = self._nodes[1], self._nodes[2]
        u = np.zeros(self.displacement.N)
        index = self.displacement.split_indices()
        u[index[1]], u[index[2]] = -z, y
        return self._restrict(u)

    def interface(self, station_x: np.ndarray) -> np.ndarray:
        """T (bonded unknowns, stations): the bonded face's displacement θ(x) e_x × r for unit station
        rotations (:func:`modal_model.grain.continuum.hat_functions`)."""
        columns = []
        y, z = self._nodes[1], self._nodes[2]
        index = self.displacement.split_indices()
        for n in hat_functions(self._nodes[0], station_x).T:
            u = np.zeros(self.displacement.N)
            u[index[1]], u[index[2]] = -z * n, y * n
            columns.append(self._restrict(u)[self.bonded])
        return np.stack(columns, axis=1)

    def _restrict(self, u: np.ndarray) -> np.ndarray:
        """w of a full displacement u that satisfies the cut planes' conditions (its pressures zero):
        `expand` has orthonormal columns (a unit component, or a node's unit e_θ), so its transpose."""
        return np.asarray(self.expand.T @ u).ravel()

    def rotation_rows(self, x: float, radius: str | float) -> np.ndarray:
        """A row over w: the mean rotation u_θ / r over the nodes of the cross-section nearest x on the bore
        (`radius` "bore") or on the bonded face ("bonded"); at a radius [m], on the ray through a valley
        (the mesh's last angle) at the node nearest it. Kept in :attr:`geometry_rows`."""
        key = (round(float(x), 12), radius if isinstance(radius, str) else round(float(radius), 12))
        if key not in self.geometry_rows:
            self.geometry_rows[key] = self._rotation_rows(x, radius)
        return self.geometry_rows[key]

    def _rotation_rows(self, x: float, radius: str | float) -> np.ndarray:
        nodes = self._nodes
        planes = np.unique(np.round(nodes[0], 12))
        plane = planes[np.argmin(np.abs(planes - x))]
        r = np.hypot(nodes[1], nodes[2])
        on = np.isclose(nodes[0], plane, atol=1e-9 * self.grain.length)
        theta = np.arctan2(nodes[2], nodes[1])
        if radius in ("bonded", "bore"):
            on &= np.isin(np.arange(on.size), self.faces[radius])
        else:  # linear between the two nodes of the ray that bracket the radius
            ray = np.flatnonzero(
                on & np.isclose(np.mod(theta, 2 * np.pi), np.mod(theta[on], 2 * np.pi).max(), atol=1e-9)
            )
            ray = ray[np.argsort(r[ray])]
            k = int(np.clip(np.searchsorted(r[ray], float(radius)), 1, ray.size - 1))
            near, far = ray[k - 1], ray[k]
            t = float(np.clip((float(radius) - r[near]) / (r[far] - r[near]), 0.0, 1.0))
            index = self.displacement.split_indices()
            row = np.zeros(self.displacement.N)
            for node, weight in ((near, 1.0 - t), (far, t)):
                row[index[1][node]] += -np.sin(theta[node]) / r[node] * weight
                row[index[2][node]] += np.cos(theta[node]) / r[node] * weight
            return np.asarray(self.expand.T @ row).ravel()
        picked = np.flatnonzero(on)
        index = self.displacement.split_indices()
        row = np.zeros(self.displacement.N)
        row[index[1][picked]] = -np.sin(theta[picked]) / r[picked] / picked.size
        row[index[2][picked]] = np.cos(theta[picked]) / r[picked] / picked.size
        return np.asarray(self.expand.T @ row).ravel()


def solid_mesh(
    grain: SolidGrain,
    *,
    radial_elements: int | None = None,
    angular_elements: int | None = None,
    axial_elements: int | None = None,
    axial_split: int = 1,
    breaks: np.ndarray | None = None,
    whole: bool = False,
    elements: str = "taylor-hood",
    grading: tuple[float, float] | None = None,
) -> SolidMesh:
    """Mesh and assemble the grain (module docstring).

    Long because the mapped mesh, its boundary sets, the assembly of both fields and the condensation are one
    sequence of arrays each step reuses.

    Parameters
    ----------
    radial_elements, angular_elements : int, optional
        Elements across the wall and around one half-sector (around the whole section: that times the
        number of half-sectors); by default level 1 of the element's :class:`MeshRule`.
    axial_elements : int, optional
        Elements along the length (default: the length over the wall at the valleys, times
        the rule's axial count per thickness and `radial_elements`), plus nodes at `breaks` (the stations'
        x).
    axial_split : int
        Each axial element of that grid then cut into this many (:class:`MeshDensity`).
    whole : bool
        Mesh the whole cross-section even where the bore has mirror planes (the check of the half-sector).
    elements : {"taylor-hood", "taylor-hood-3", "p1", "p2"}
        Taylor–Hood P2/P1 (default) or P3/P2 on cubic geometry (:mod:`modal_model.grain.cubic_element`);
        "p1" or "p2": displacement elements only, the bulk modulus in the stiffness (the locking
        demonstration).
    grading : (float, float), optional
        The (radial, angular) grading exponents of a bore with points (default: the element's
        :class:`MeshRule`; a circle is never graded).
    """
    from skfem import Basis, ElementTetP1, ElementTetP2, MeshTet, MeshTet2
    from skfem.assembly import Dofs

    from .cubic_element import ElementTetP3, MeshTet3

    if elements not in ELEMENTS:
        raise InputError("elements", f"must be one of {', '.join(ELEMENTS)}; got {elements!r}")
    mixed = elements.startswith("taylor-hood")
    cubic = elements == "taylor-hood-3"
    rule = RULES[elements]
    radial_elements = rule.radial if radial_elements is None else radial_elements
    if angular_elements is None:
        angular_elements = rule.circle_angular if grain.bore_shape.circular else rule.angular
    if min(radial_elements, angular_elements) < 1 or (axial_elements is not None and axial_elements < 1):
        raise InputError("mesh", "needs at least one element in each direction")
    symmetry = grain.bore_shape.symmetry
    if whole or symmetry == 0:
        sectors, extent = 1, 2 * np.pi
        count = angular_elements * max(2 * symmetry, 8)
    else:
        sectors, extent = 2 * symmetry, np.pi / symmetry
        count = angular_elements
    length = grain.length
    if grading is None or grain.bore_shape.circular:
        grading = _grading(grain, rule)
    if axial_elements is None:
        axial_elements = _axial(radial_elements, length, _wall(grain), rule)
    breaks = np.asarray([] if breaks is None else breaks, dtype=float)
    xs = _mirrored_grid(length, breaks, axial_elements) if grain.bore_shape.uniform else None
    mirrored = xs is not None
    if not mirrored:
        xs = _axial_grid(length, breaks, axial_elements)
    if axial_split > 1:
        cuts = np.linspace(0.0, 1.0, axial_split + 1)[:-1]
        xs = np.append((xs[:-1, None] + np.diff(xs)[:, None] * cuts[None, :]).ravel(), xs[-1])
    if symmetry:  # the half-sector's angles, mirrored around the whole section where asked
        half = _arc_length_angles(grain, 0.0, np.pi / symmetry, angular_elements, grading[1])
        copies = 1 if sectors > 1 else 2 * symmetry
        pieces = [
            (half if k % 2 == 0 else np.pi / symmetry - half[::-1])[:-1] + k * np.pi / symmetry
            for k in range(copies)
        ]
        thetas = np.concatenate(pieces) if sectors == 1 else half
    else:
        thetas = _arc_length_angles(grain, 0.0, 2 * np.pi, count)[:-1]  # periodic: the last is the first
    s = np.linspace(0.0, 1.0, radial_elements + 1) ** grading[0]
    ss, tt, xx = (a.ravel("F") for a in np.meshgrid(s, thetas, xs, indexing="ij"))
    params = np.stack([ss, tt, xx])  # (s, θ, x) of every vertex, i fastest
    shape = (s.size, thetas.size, xs.size)
    if sectors == 1:  # close the ring: the last angular column of cells joins the first
        ni, nj = s.size, thetas.size
        if symmetry:  # the half-sector's cells reflected into each half-sector: a mirror-symmetric mesh
            tets = _kuhn((ni, angular_elements + 1, xs.size))
            a = angular_elements
            i, j, k = tets % ni, (tets // ni) % (a + 1), tets // (ni * (a + 1))
            mirrored = [(c * a + (j if c % 2 == 0 else a - j)) % nj for c in range(2 * symmetry)]
            tets = np.hstack([i + ni * (jc + nj * k) for jc in mirrored])
        else:
            tets = _kuhn((ni, nj + 1, xs.size))
            i, j, k = tets % ni, (tets // ni) % (nj + 1), tets // (ni * (nj + 1))
            tets = i + ni * ((j % nj) + nj * k)
    else:
        tets = _kuhn(shape)
    if mirrored:  # the upper half's cells the lower half's reflected: a mesh that is its own mirror image
        plane, cells = s.size * thetas.size, xs.size - 1
        lower = tets[:, tets.max(axis=0) // plane <= cells // 2]
        tets = np.hstack([lower, lower % plane + plane * (cells - lower // plane)])
    points = _mapped(grain, params)
    p = points[:, tets]
    volume = np.einsum("ij,ij->j", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], axis=0), p[:, 3] - p[:, 0])
    if cubic:  # an edge's two nodes numbered alike from every side (modal_model.grain.cubic_element)
        tets = np.sort(tets, axis=0)
    else:
        tets[[1, 2]] = np.where(volume < 0, tets[[2, 1]], tets[[1, 2]])  # every tetrahedron positive
    linear = MeshTet(points, tets)
    # Isoparametric quadratic geometry: each edge's middle node is the map of its middle in (s, θ, x), so
    # the bore, the fillets and the bonded face are curved as they are (not cut by chords).
    a, b = params[:, linear.edges[0]], params[:, linear.edges[1]]
    mesh = MeshTet2(np.hstack([points, _mapped(grain, _between(a, b, 0.5))]), linear.t)
    geometry = mesh
    if elements == "p1":
        mesh = geometry = linear
    if cubic:  # cubic geometry for the cubic element: the quadratic map's error on the star's fillets
        # (4e-5 of the polar inertia at 4 elements around) converged at order 2 and set the low modes' error
        edges = np.stack([_between(a, b, 1 / 3), _between(a, b, 2 / 3)], axis=2).reshape(3, -1)
        f = params[:, linear.facets]
        centroids = (
            f[:, 0] + (_between(f[:, 0], f[:, 1], 1.0) + _between(f[:, 0], f[:, 2], 1.0) - 2 * f[:, 0]) / 3
        )
        geometry = MeshTet3(np.hstack([points, _mapped(grain, edges), _mapped(grain, centroids)]), linear.t)
        # quadrature exact for the cubic mass on an affine element
        scalar_element, pressure_element, order = ElementTetP3(), ElementTetP2(), 6
    else:
        scalar_element = ElementTetP1() if elements == "p1" else ElementTetP2()
        pressure_element, order = ElementTetP1(), 4
    sb = Basis(geometry, scalar_element, intorder=order)
    ub = VectorDofs(sb.doflocs)
    pb = Basis(geometry, pressure_element, intorder=order)
    moduli = {"g": grain.shear_modulus, "bulk": grain.bulk_modulus, "rho": grain.density}
    parts = solid_matrices(sb, pb if mixed else None, **moduli)
    a, m_u = parts["a"], parts["m"]
    nu, npr = ub.N, pb.N if mixed else 0
    if mixed:
        stiffness = sparse.bmat([[a, parts["b"].T], [parts["b"], -parts["c"]]]).tocsr()
        shear = sparse.bmat([[a, None], [None, sparse.csr_matrix((npr, npr))]]).tocsr()
        mass = sparse.bmat([[m_u, None], [None, sparse.csr_matrix((npr, npr))]]).tocsr()
    else:
        stiffness, shear, mass = (a + parts["v"]).tocsr(), a, m_u
    # the cut planes' conditions as a map from the kept unknowns w to [u; p̂]: an interior node keeps its
    # three components, a node on a cut plane its e_θ (u_x = 0, u·e_r = 0), a pressure off the planes itself
    index = ub.split_indices()
    nodes = ub.doflocs[:, index[0]]
    theta = np.arctan2(nodes[2], nodes[1])
    cut = np.zeros(nodes.shape[1], dtype=int)  # 0: interior; 1: the plane θ = 0; 2: θ = extent
    if sectors > 1:
        cut[np.isclose(theta, 0.0, atol=1e-9)] = 1
        cut[np.isclose(theta, extent, atol=1e-9)] = 2
    width = np.where(cut == 0, 3, 1)  # unknowns per node
    first = np.concatenate([[0], np.cumsum(width)[:-1]])
    inner = np.flatnonzero(cut == 0)
    planar = np.flatnonzero(cut > 0)
    angle = np.where(cut[planar] == 1, 0.0, extent)
    rows = [np.stack(index)[:, inner].T.ravel(), index[1][planar], index[2][planar]]
    columns = [(first[inner, None] + np.arange(3)).ravel(), first[planar], first[planar]]
    values = [np.ones(3 * inner.size), -np.sin(angle), np.cos(angle)]
    kept = displacement_columns = int(width.sum())
    if npr:
        pt = np.arctan2(pb.doflocs[2], pb.doflocs[1])
        free = np.ones(npr, dtype=bool)
        if sectors > 1:  # p = 0 on the cut planes (an odd field)
            free &= ~(np.isclose(pt, 0.0, atol=1e-9) | np.isclose(pt, extent, atol=1e-9))
        q = np.flatnonzero(free)
        rows.append(nu + q)
        columns.append(kept + np.arange(q.size))
        values.append(np.ones(q.size))
        kept += q.size
    rows, columns, values = (np.concatenate(v) for v in (rows, columns, values))
    t = sparse.csr_matrix((values, (rows, columns)), shape=(nu + npr, kept))
    scale = float(sectors)
    reduced = {
        k: (scale * (t.T @ mat @ t)).tocsr() for k, mat in (("k", stiffness), ("s", shear), ("m", mass))
    }
    # the bore's and the bonded face's nodes by their facets, for any element: no tolerance on positions;
    # on the linear topology (same numbering), as scikit-fem's facet query on a mesh of cubic geometry
    # returns only the vertices
    topology = Dofs(linear, scalar_element)
    faces = {"bore": _face_nodes(linear, topology, ss == 0.0),
             "bonded": _face_nodes(linear, topology, ss == 1.0)}  # fmt: skip
    bonded_full = np.zeros(nu + npr, dtype=bool)
    for comp in range(3):
        bonded_full[index[comp][faces["bonded"]]] = True
    bonded = np.flatnonzero(np.asarray(abs(t[:nu]).T @ bonded_full[:nu].astype(float)).ravel() > 0)
    bonded = bonded[bonded < displacement_columns]
    settings = {
        "elements": ELEMENTS[elements],
        "tetrahedra": int(mesh.t.shape[1]),
        "dofs": int(kept),
        "sectors": sectors,
        "mesh": [radial_elements, count, int(xs.size - 1)],
        "poisson_ratio": grain.poisson_ratio,
    }
    mirror = None
    if mirrored:
        pressures = pb.doflocs[:, q] if npr else np.zeros((3, 0))
        mirror = _reflection(nodes, first, width, pressures, displacement_columns, length)
    return SolidMesh(
        grain=grain,
        mesh=mesh,
        displacement=ub,
        pressure=pb,
        mass=reduced["m"],
        stiffness=reduced["k"],
        shear=reduced["s"],
        bonded=bonded,
        expand=t[:nu].tocsr(),
        displacement_mass=m_u,
        sectors=sectors,
        half_angle=extent,
        faces=faces,
        corner_weights=_corner_weights(sb, faces["bonded"]),
        mirror=mirror,
        settings=settings,
    )


def _mirrored_grid(length: float, breaks: np.ndarray, count: int) -> np.ndarray | None:
    """Axial nodes that are their own mirror image about L/2: about `count` elements, nodes at the breaks
    and at their images, an even number of elements (the middle one, if odd, cut at L/2). None where a
    break and another's image are closer than an eighth of an element but not equal (the mesh would need
    a sliver: it is then not mirrored, :mod:`modal_model.grain.mirror`)."""
    inside = breaks[(breaks > 0.0) & (breaks < length)]
    cuts = np.unique(np.concatenate([[0.0, length], inside, length - inside]))
    if (np.diff(cuts) < length / max(count, 1) / 8).any():
        return None
    xs = _axial_grid(length, cuts[1:-1], count)
    if (xs.size - 1) % 2:
        xs = np.insert(xs, xs.size // 2, 0.5 * length)
    if not np.allclose(xs + xs[::-1], length, rtol=0.0, atol=1e-12 * length):
        return None
    return xs


def _reflection(nodes: np.ndarray, first: np.ndarray, width: np.ndarray, pressures: np.ndarray,
                displacement_columns: int, length: float) -> Mirror:  # fmt: skip
    """The reflection x → L − x of w: each displacement node's unknowns onto its image's (u_x's sign
    changes, u_y, u_z and a cut plane's u_θ keep theirs), each pressure onto its image's."""
    from scipy.spatial import cKDTree

    def images(points: np.ndarray) -> np.ndarray:
        reflected = points.copy()
        reflected[0] = length - reflected[0]
        distance, image = cKDTree(points.T).query(reflected.T)
        if points.shape[1] and distance.max() > 1e-9 * length:
            raise AssertionError("a mirrored mesh whose nodes are not their own mirror image")
        return image

    node_image = images(nodes)
    image, sign = [], []
    full = np.flatnonzero(width == 3)  # a node with 3 unknowns: u_x, u_y, u_z
    for component, flip in enumerate((-1.0, 1.0, 1.0)):
        image.append((first[full] + component, first[node_image[full]] + component))
        sign.append(np.full(full.size, flip))
    planar = np.flatnonzero(width == 1)
    image.append((first[planar], first[node_image[planar]]))
    sign.append(np.ones(planar.size))
    pressure = np.arange(pressures.shape[1])
    image.append((displacement_columns + pressure, displacement_columns + images(pressures)))
    sign.append(np.ones(pressure.size))
    source = np.concatenate([a for a, _ in image])
    target = np.empty(source.size, dtype=int)
    values = np.empty(source.size)
    target[source] = np.concatenate([b for _, b in image])
    values[source] = np.concatenate(sign)
    return Mirror(target, values)


def _between(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """(s, θ, x) a fraction `t` of the way from `a` to `b`, θ the short way round (across θ = 0 of a ring)."""
    out = a + t * (b - a)
    span = b[1] - a[1]
    out[1] = a[1] + t * (span - 2 * np.pi * np.round(span / (2 * np.pi)))
    return out


def _face_nodes(linear, dofs, on_vertex: np.ndarray) -> np.ndarray:
    """The scalar nodes (`dofs`, scikit-fem's numbering on the linear mesh `linear`) on the boundary facets
    whose three vertices are all `on_vertex`."""
    facets = linear.boundary_facets()
    facets = facets[on_vertex[linear.facets[:, facets]].all(axis=0)]
    return np.unique(dofs.get_facet_dofs(facets).flatten())


def _corner_weights(basis, nodes: np.ndarray) -> sparse.csr_matrix:
    """(scalar nodes, vertices): the P1 function of each vertex at each of `nodes` (its barycentric
    coordinates in an element holding it; other rows zero), i.e. those rows of the P1-in-P_k
    interpolation, whose transpose lumps nodal forces onto the corners."""
    dofs = basis.element_dofs  # (local nodes, elements)
    first_node, first = np.unique(dofs.T.ravel(), return_index=True)
    keep = np.isin(first_node, nodes)
    element, local = np.divmod(first[keep], dofs.shape[0])
    reference = basis.elem.doflocs[local]  # (nodes, 3)
    lam = np.column_stack([1.0 - reference.sum(axis=1), reference])  # (nodes, 4)
    vertices = basis.mesh.t[:, element].T  # (nodes, 4)
    rows = np.repeat(first_node[keep], 4)
    shape = (basis.N, int(basis.mesh.t.max()) + 1)
    return sparse.csr_matrix((lam.ravel(), (rows, vertices.ravel())), shape=shape)
