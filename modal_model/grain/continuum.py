"""The propellant grain as a continuum along its length: axisymmetric torsion by finite elements.

The report cuts the grain into independent pure-shear slices (ch. II); its closing chapter recommends a
solution "which would thereby permit torsional as well as shear deflection throughout the propellant
length". Here the circumferential displacement is u_θ(r, x) = r ψ(r, x), ψ the local rotation, in the
meridian section Ri(x) <= r <= R0, 0 <= x <= L (any bore profile Ri(x), linear between given points). With
γ_rθ = r ∂ψ/∂r and γ_xθ = r ∂ψ/∂x (the report's eq 2-10 with an axial term),

    U = ½ ∫ G r² |∇ψ|² dV,    T = ½ ∫ δ r² ψ̇² dV,    dV = 2π r dr dx.

A rigid rotation (ψ constant) strains nothing. The bore and the ends are free (their conditions are
natural: τ_rθ = G r ∂ψ/∂r = 0, τ_xθ = 0); the bonded face r = R0 follows the case, whose rotation is
interpolated linearly in x between the vehicle stations that span the grain.

Elements and mesh: quadratic triangles (P2, scikit-fem) on a structured mesh mapped to the bore, with
element edges at every station's x, so that the bonded face's piecewise-linear rotation is represented
exactly and the mesh follows a conical or stepped bore without distortion at the face. Quadratic because
the field is smooth (Bessel-like radially, trigonometric axially) and P2 eigenvalues converge as h⁴,
measured (docs/VALIDATION.md); quadrature of order 6 integrates the r³ weight on straight-sided triangles
exactly.

The grain enters a vehicle model by a Craig–Bampton reduction (:func:`craig_bampton`) with one interface
rotation per station: the static constraint modes (the grain's deformation under a unit rotation of one
station, the others held) and the fixed-interface modes (bonded face held). Only the reduced matrices leave
this module; the FE mesh never reaches a state-space model or an FMU.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg, sparse
from scipy.sparse import linalg as sparse_linalg

from ..errors import InputError
from ..propellant.shear_modes import HollowCylinder, shear_modes
from . import block_lanczos
from .mirror import Mirror

#: ARPACK's relative residual for the grain's modes: eigenvalues to about its square, far below any mesh's
#: error, and 12 % fewer shift-invert solves than machine precision (measured on the star: 105 against 119).
EIGEN_TOLERANCE = 1e-10
#: Default mesh density: radial elements across the wall, and axial elements per wall thickness.
RADIAL_ELEMENTS = 8
AXIAL_PER_THICKNESS = 1.0
#: Modes beyond half the count each symmetry class is first asked for (:func:`_class_modes`).
CLASS_MARGIN = 4


@dataclass(frozen=True)
class BoreProfile:
    """The bore radius Ri(x) [m], linear between points at x [m] (x from 0, the grain's aft end, to L)."""

    x: tuple[float, ...]
    radius: tuple[float, ...]

    def __post_init__(self) -> None:
        x, r = np.asarray(self.x, dtype=float), np.asarray(self.radius, dtype=float)
        if x.size < 2 or x.size != r.size:
            raise InputError("coupling.bore", "needs at least two points, each with an x and a radius")
        if not np.all(np.isfinite(x)) or not np.all(np.isfinite(r)):
            raise InputError("coupling.bore", "every x and radius must be finite")
        if x[0] != 0.0 or np.any(np.diff(x) <= 0.0):
            raise InputError("coupling.bore", f"x must start at 0 and increase strictly; got {x.tolist()} m")
        if np.any(r <= 0.0):
            raise InputError("coupling.bore", f"radii must be > 0; got {r.tolist()} m")
        object.__setattr__(self, "x", tuple(x.tolist()))
        object.__setattr__(self, "radius", tuple(r.tolist()))

    @classmethod
    def uniform(cls, radius: float, length: float) -> BoreProfile:
        return cls((0.0, length), (radius, radius))

    @property
    def length(self) -> float:
        return self.x[-1]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return np.interp(x, self.x, self.radius)


@dataclass(frozen=True)
class Grain:
    """A case-bonded grain: bonded radius R0 [m], bore profile, density δ [kg/m³], shear modulus G [Pa],
    and `axial_stiffness` the factor on G for the axial shear γ_xθ (1: isotropic; → 0: the slice model's
    assumption of no shear between neighbouring slices)."""

    outer_radius: float
    bore: BoreProfile
    density: float
    shear_modulus: float
    axial_stiffness: float = 1.0

    def __post_init__(self) -> None:
        if np.max(self.bore.radius) >= self.outer_radius:
            raise InputError(
                "coupling.bore",
                f"the bore must stay inside the bonded radius R0 = {self.outer_radius:g} m; "
                f"largest bore radius {np.max(self.bore.radius):g} m",
            )
        for name in ("outer_radius", "density", "shear_modulus"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise InputError(f"propellant.{name}", f"must be finite and > 0; got {getattr(self, name)!r}")
        if not (np.isfinite(self.axial_stiffness) and self.axial_stiffness >= 0.0):
            raise InputError("axial_stiffness", f"must be >= 0; got {self.axial_stiffness!r}")

    @property
    def length(self) -> float:
        return self.bore.length

    def _integral(self, power: int) -> float:
        """∫ (R0^p − Ri(x)^p) dx, exact for a linear Ri (Gauss–Legendre: Ri^p is of degree p per segment)."""
        nodes, weights = np.polynomial.legendre.leggauss(power // 2 + 1)
        total = 0.0
        for a, b in itertools.pairwise(np.asarray(self.bore.x)):
            xs = a + 0.5 * (b - a) * (nodes + 1.0)
            total += 0.5 * (b - a) * np.sum(weights * (self.outer_radius**power - self.bore(xs) ** power))
        return float(total)

    def polar_inertia(self) -> float:
        """∫ δ r² dV = π δ ∫ (R0⁴ − Ri(x)⁴) / 2 dx [kg·m²]."""
        return 0.5 * np.pi * self.density * self._integral(4)

    def mass(self) -> float:
        """∫ δ dV = π δ ∫ (R0² − Ri(x)²) dx [kg]."""
        return np.pi * self.density * self._integral(2)


@dataclass(frozen=True, eq=False)
class GrainMesh:
    """The assembled FE model of a grain (result object; no boundary condition applied).

    Attributes
    ----------
    grain : Grain
    mesh, basis : skfem objects
        The mapped P2 triangle mesh in (x, r) and its basis.
    mass, stiffness : scipy.sparse.csr_matrix
        Of the nodal rotations ψ [kg·m², N·m/rad].
    location : numpy.ndarray
        (2, n_dofs): x [m] from the aft end and r [m] of each degree of freedom.
    bonded : numpy.ndarray
        Indices of the degrees of freedom on the bonded face r = R0.
    """

    grain: Grain
    mesh: object = field(repr=False)
    basis: object = field(repr=False)
    mass: sparse.csr_matrix = field(repr=False)
    stiffness: sparse.csr_matrix = field(repr=False)
    location: np.ndarray = field(repr=False)
    bonded: np.ndarray = field(repr=False)
    #: Not split by the mirror symmetry (:mod:`modal_model.grain.mirror`): the axisymmetric meshes are small.
    mirror = None

    @property
    def n_dofs(self) -> int:
        return int(self.location.shape[1])

    def scaled(self, grain: Grain) -> GrainMesh:
        """The same mesh for `grain`, which differs from this one only in density and shear modulus: the
        mass scales with δ, the stiffness with G (exactly: both are linear in them)."""
        return dataclasses.replace(
            self,
            grain=_same_geometry(self.grain, grain),
            mass=self.mass * (grain.density / self.grain.density),
            stiffness=self.stiffness * (grain.shear_modulus / self.grain.shear_modulus),
        )

    def at(self, x: float, r: float) -> int:
        """The degree of freedom at (x, r) [m] (nearest)."""
        return int(np.argmin((self.location[0] - x) ** 2 + (self.location[1] - r) ** 2))

    @property
    def shear(self) -> sparse.csr_matrix:
        """The part of the stiffness proportional to G: all of it (torsion is pure shear)."""
        return self.stiffness

    def interface(self, station_x: np.ndarray) -> np.ndarray:
        """T (bonded dofs, stations): the bonded face's rotation ψ(R0, x) = Σ_s N_s(x) θ_s, x from the
        grain's aft end (:func:`hat_functions`)."""
        return hat_functions(self.location[0, self.bonded], station_x)

    def rotation_rows(self, x: float, radius: str | float) -> np.ndarray:
        """A row over the dofs: the rotation at x on the bore (`radius` "bore"), the bonded face ("bonded")
        or at a radius [m]."""
        row = np.zeros(self.n_dofs)
        named = {"bonded": self.grain.outer_radius, "bore": float(self.grain.bore(x))}
        row[self.at(x, named.get(radius, radius))] = 1.0
        return row

    def rigid_rotation(self) -> np.ndarray:
        """The dofs of a unit rotation: ψ = 1 everywhere."""
        return np.ones(self.n_dofs)


def _same_geometry(old, new):
    """`new`, checked to differ from `old` in nothing but the density and the shear modulus."""
    material = {"density": 1.0, "shear_modulus": 1.0}
    if dataclasses.replace(old, **material) != dataclasses.replace(new, **material):
        raise ValueError("a mesh is rescaled only to a grain of the same geometry")
    return new


def _axial_grid(length: float, breaks: np.ndarray, n_elements: int) -> np.ndarray:
    """Axial node positions: about `n_elements` elements, with nodes at every break point in (0, L)."""
    cuts = np.unique(np.concatenate([[0.0, length], breaks[(breaks > 0.0) & (breaks < length)]]))
    h = length / max(n_elements, 1)
    pieces = [
        np.linspace(a, b, max(1, int(np.ceil((b - a) / h - 1e-9))) + 1)[:-1]
        for a, b in itertools.pairwise(cuts)
    ]
    return np.concatenate([*pieces, [length]])


def grain_mesh(
    grain: Grain,
    *,
    radial_elements: int = RADIAL_ELEMENTS,
    axial_elements: int | None = None,
    breaks: np.ndarray | None = None,
) -> GrainMesh:
    """Mesh and assemble the grain (P2 triangles on a structured mesh mapped to the bore).

    Parameters
    ----------
    grain : Grain
    radial_elements : int
        Elements across the wall (>= 1).
    axial_elements : int, optional
        Elements along the length (default: the length over the mean wall thickness, times
        :data:`AXIAL_PER_THICKNESS`, times `radial_elements`); nodes are added at the bore profile's points
        and at `breaks` (the stations' x from the aft end).
    """
    from skfem import Basis, ElementTriP2, MeshTri

    from . import fe_forms

    if radial_elements < 1 or (axial_elements is not None and axial_elements < 1):
        raise InputError("mesh", "needs at least one element in each direction")
    length, r0 = grain.length, grain.outer_radius
    thickness = r0 - float(np.mean(grain.bore.radius))
    if axial_elements is None:
        axial_elements = max(2, int(np.ceil(AXIAL_PER_THICKNESS * radial_elements * length / thickness)))
    extra = np.asarray(grain.bore.x) if breaks is None else np.concatenate([grain.bore.x, breaks])
    xs = _axial_grid(length, np.asarray(extra, dtype=float), axial_elements)
    mesh = MeshTri.init_tensor(xs, np.linspace(0.0, 1.0, radial_elements + 1))
    p = mesh.p.copy()
    bore = grain.bore(p[0])
    p[1] = bore + (r0 - bore) * p[1]
    mesh = MeshTri(p, mesh.t)
    basis = Basis(mesh, ElementTriP2(), intorder=6)
    stiffness = fe_forms.torsion_stiffness.assemble(basis, g=grain.shear_modulus, axial=grain.axial_stiffness)
    mass = fe_forms.torsion_mass.assemble(basis, rho=grain.density)
    location = basis.doflocs
    bonded = np.flatnonzero(np.isclose(location[1], r0, rtol=0.0, atol=1e-12 * r0))
    return GrainMesh(grain, mesh, basis, mass.tocsr(), stiffness.tocsr(), location, bonded)


def factorized(k: sparse.spmatrix, mirror: Mirror | None = None):
    """A solver of K x = b for the symmetric (possibly indefinite: the solid's saddle point) K, from one
    sparse LU: a band ordering (:func:`band_order`) and SuperLU's symmetric mode without pivoting. On the
    solid grain's slender mesh the band along the axis is the natural separator: measured against SuperLU's
    default (COLAMD, partial pivoting) at 21 215 unknowns, 0.57 of the fill and a quarter of the time,
    residuals 6e-14.

    With `mirror` (K's unknowns' reflection, :mod:`modal_model.grain.mirror`), the even and the odd class
    are factored apart, on two threads (SuperLU releases the GIL): a :class:`ClassSolver`."""
    if mirror is None:
        return _band_lu(k)
    classes = [(basis, (basis.T @ k @ basis).tocsc()) for basis in mirror.classes()]
    with ThreadPoolExecutor(max_workers=2) as pool:
        solvers = list(pool.map(_band_lu, [k_c for _, k_c in classes]))
    return ClassSolver(tuple((b, k_c, solve) for (b, k_c), solve in zip(classes, solvers, strict=True)))


def band_order(k: sparse.spmatrix) -> np.ndarray:
    """A band ordering of the symmetric pattern of `k`: breadth first from a pseudo-peripheral node (George
    and Liu's search: restart from the last level's least connected node until the eccentricity stops
    growing), reversed. scipy's reverse Cuthill–McKee starts from the least connected node wherever it is,
    which on a mirror class of the star at 1e-4 was mid-grain: that class's factor took 104 s against the
    other's 43 s; at 3e-4 this order took 12.8 s and 11.8 s, fill 9.8e7 and 9.6e7, where reverse
    Cuthill–McKee took 22.8 s and 14.9 s, fill 1.25e8 and 1.05e8 (at 1e-3 1.1 and 0.9 s against 1.4 and
    1.3). A pattern in pieces gets reverse Cuthill–McKee's order."""
    from scipy.sparse import csgraph

    pattern = k.tocsr(copy=True)
    pattern.data = np.ones_like(pattern.data)
    start, eccentricity = 0, -1
    while True:
        level = csgraph.shortest_path(pattern, indices=start, unweighted=True, directed=False)
        if not np.isfinite(level).all():
            return csgraph.reverse_cuthill_mckee(pattern, symmetric_mode=True)
        if level.max() <= eccentricity:
            break
        eccentricity = level.max()
        last = np.flatnonzero(level == eccentricity)
        start = int(last[np.argmin(np.diff(pattern.indptr)[last])])
    return csgraph.breadth_first_order(pattern, start, directed=False, return_predecessors=False)[::-1]


def _band_lu(k: sparse.spmatrix):
    k = k.tocsr()
    order = band_order(k)
    lu = sparse_linalg.splu(
        k[order][:, order].tocsc(),
        permc_spec="NATURAL",
        diag_pivot_thresh=0.0,
        options={"SymmetricMode": True},
    )

    def solve(b: np.ndarray) -> np.ndarray:
        b = np.asarray(b)
        out = np.empty(b.shape, dtype=np.result_type(b, float))
        out[order] = lu.solve(b[order])
        return out

    return solve


@dataclass(frozen=True, eq=False)
class ClassSolver:
    """K⁻¹ over the symmetry classes of a reflection (:func:`factorized`): each class's orthonormal basis
    P, its stiffness Pᵀ K P and that one's solver; K⁻¹ b = Σ P (Pᵀ K P)⁻¹ Pᵀ b."""

    classes: tuple

    def __call__(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b)
        return sum(basis @ solve(np.asarray(basis.T @ b)) for basis, _, solve in self.classes)


def _eigen(k: sparse.spmatrix, m: sparse.spmatrix, n_modes: int, solve=None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest `n_modes` of (K, M), mass-normalized: ω [rad/s], shapes as columns. `solve`: K⁻¹ from
    :func:`factorized` where the caller has it (shift-invert about 0 reuses it): ARPACK's, or above
    :data:`~modal_model.grain.block_lanczos.MIN_UNKNOWNS` unknowns the block Lanczos iteration's; a
    :class:`ClassSolver` each class's apart (:func:`_class_modes`)."""
    if isinstance(solve, ClassSolver):
        return _class_modes(m, n_modes, solve)
    n = k.shape[0]
    if n_modes >= n - 1:
        w2, v = linalg.eigh(k.toarray(), m.toarray())
        w2, v = w2[:n_modes], v[:, :n_modes]
    else:
        solve = solve or factorized(k)
        if n >= block_lanczos.MIN_UNKNOWNS:
            w2, v = block_lanczos.lowest_modes(m, n_modes, solve)
        else:
            inverse = sparse_linalg.LinearOperator(k.shape, matvec=solve, dtype=float)
            # a fixed start: ARPACK's own is drawn afresh at every call, so the same mesh's modes (and the
            # accuracy estimate from them) differed in the last bits from one build to the next
            start = np.random.default_rng(0).uniform(-1.0, 1.0, n)
            w2, v = sparse_linalg.eigsh(
                k.tocsc(), k=n_modes, M=m.tocsc(), sigma=0.0, which="LM", OPinv=inverse, tol=EIGEN_TOLERANCE,
                v0=start,
            )  # fmt: skip
            order = np.argsort(w2)
            w2, v = w2[order], v[:, order]
    v = v / np.sqrt(np.einsum("ij,ij->j", v, m @ v))
    return np.sqrt(np.clip(w2, 0.0, None)), v


def _class_modes(m: sparse.spmatrix, n_modes: int, solver: ClassSolver) -> tuple[np.ndarray, np.ndarray]:
    """The lowest `n_modes` of (K, M) as the lowest of both symmetry classes' modes, each class's on one
    thread: about half of them and :data:`CLASS_MARGIN` more from each; a class whose highest mode found
    lies below the n-th of the two together may hold more below it, and is solved again for all n."""

    masses = [(basis.T @ m @ basis).tocsc() for basis, _, _ in solver.classes]

    def modes(c: int, count: int) -> tuple[np.ndarray, np.ndarray]:
        basis, k_c, solve = solver.classes[c]
        omega, v = _eigen(k_c, masses[c], count, solve)
        return omega, basis @ v

    largest = [min(n_modes, k_c.shape[0] - 2) for _, k_c, _ in solver.classes]
    counts = [min(n_modes // 2 + CLASS_MARGIN, most) for most in largest]
    with ThreadPoolExecutor(max_workers=2) as pool:
        found = list(pool.map(modes, range(len(counts)), counts))
        while True:
            omega = np.concatenate([w for w, _ in found])
            nth = np.sort(omega)[min(n_modes, omega.size) - 1]
            short = [c for c, (w, _) in enumerate(found) if counts[c] < largest[c] and w[-1] < nth]
            if not short:
                break
            for c in short:
                counts[c] = largest[c]
            again = pool.map(modes, short, [largest[c] for c in short])
            for c, result in zip(short, again, strict=True):
                found[c] = result
    shapes = np.hstack([v for _, v in found])
    order = np.argsort(omega, kind="stable")[:n_modes]
    return omega[order], shapes[:, order]


def fixed_face_modes(fe: GrainMesh, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """The grain's modes with the bonded face held (ψ = 0 at r = R0): ω [rad/s] and shapes over every
    degree of freedom (zero on the face), mass-normalized."""
    free = np.setdiff1d(np.arange(fe.n_dofs), fe.bonded)
    k = fe.stiffness[free][:, free]
    solve = factorized(k, fe.mirror.restricted(free)) if fe.mirror is not None else None
    omega, v = _eigen(k, fe.mass[free][:, free], n_modes, solve)
    shapes = np.zeros((fe.n_dofs, n_modes))
    shapes[free] = v
    return omega, shapes


def hat_functions(x: np.ndarray, station_x: np.ndarray) -> np.ndarray:
    """N (len(x), stations): the linear hat functions over the stations' x, constant beyond the outermost
    stations; Σ_s N_s(x) = 1 (a common rotation is reproduced)."""
    station_x = np.asarray(station_x, dtype=float)
    order = np.argsort(station_x)
    out = np.zeros((np.size(x), station_x.size))
    for k, s in enumerate(order):
        out[:, s] = np.interp(x, station_x[order], np.eye(station_x.size)[k])
    return out


def tributary_lengths(grain: Grain, station_x: np.ndarray) -> np.ndarray:
    """∫ N_s dx over the grain [m] for each station: the bond length a station holds (its bond stress is its
    bond torque over 2π R0² times this)."""
    x = np.linspace(0.0, grain.length, 2001)
    return np.trapezoid(hat_functions(x, station_x), x, axis=0)


@dataclass(frozen=True, eq=False)
class GrainReduction:
    """The grain in Craig–Bampton coordinates q = [θ_s (one per station); η (fixed-interface modes)].

    Attributes
    ----------
    stations : tuple of str
    station_x : numpy.ndarray
        Their x from the grain's aft end [m].
    mass, stiffness : numpy.ndarray
        Reduced (n_s + n_m) square matrices; the stiffness is block diagonal (constraint modes are
        stiffness-orthogonal to fixed-interface modes), its station block Ψᵀ K Ψ the grain's static
        station-to-station stiffness [N·m/rad].
    shear : numpy.ndarray
        The part of `stiffness` proportional to the shear modulus (all of it for the continuum; the solid's
        bulk part is the rest): what a Prony law relaxes.
    omega : numpy.ndarray
        The fixed-interface modes' frequencies [rad/s].
    basis : numpy.ndarray
        (n_dofs, n_s + n_m): ψ = basis @ q over the FE degrees of freedom (for outputs and checks).
    mesh : GrainMesh or SolidMesh
        The FE model the reduction was built on (its material may be another grain's: :meth:`scaled`); what
        depends on the geometry alone (rows, node sets) is read off it. :attr:`fe` is it for this grain.
    accuracy : modal_model.grain.solid_accuracy.GrainAccuracy or None
        The solid's torsional frequencies' estimated error (None: not estimated).
    grain : Grain, SolidGrain or None
        The grain this reduction is of where it is not the mesh's (None: the mesh's).
    """

    stations: tuple[str, ...]
    station_x: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    shear: np.ndarray
    omega: np.ndarray
    basis: np.ndarray = field(repr=False)
    mesh: GrainMesh = field(repr=False)
    accuracy: object = None
    grain: object = None

    @functools.cached_property
    def fe(self):
        """The FE model of this reduction's grain: the mesh, its matrices rescaled to the grain's material
        on first use (most samples of a study never need them: their 160 MB of copies were a tenth of a
        second a sample)."""
        return self.mesh if self.grain is None else self.mesh.scaled(self.grain)

    @property
    def n_stations(self) -> int:
        return len(self.stations)

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    def scaled(self, grain) -> GrainReduction:
        """The reduction of `grain`, which differs from this one's only in density δ and shear modulus G (at
        the same Poisson's ratio for a solid): the constraint modes are statics, independent of both; the
        fixed-interface modes keep their shapes, ω scaling as √(G/δ) and the mass-normalized shapes as
        1/√δ; the reduced mass scales with δ, the stiffness with G (their modal rows and columns by 1/√δ
        too). Exact, not an approximation (tested
        against a rebuild): what lets a study that varies only the grain's material reuse one mesh."""
        rho = grain.density / self.mesh.grain.density
        g = grain.shear_modulus / self.mesh.grain.shear_modulus
        d = np.ones(self.n_stations + self.n_modes)
        d[self.n_stations :] = 1.0 / np.sqrt(rho)  # q's modal part: the mass-normalized shapes rescale

        def reduced(matrix: np.ndarray, factor: float) -> np.ndarray:
            return factor * (d[:, None] * matrix * d[None, :])

        return GrainReduction(
            self.stations,
            self.station_x,
            reduced(self.mass, rho),
            reduced(self.stiffness, g),
            reduced(self.shear, g),
            self.omega * np.sqrt(g / rho),
            self.basis * d[None, :],
            self.mesh,
            self.accuracy,
            None if grain == self.mesh.grain else _same_geometry(self.mesh.grain, grain),
        )

    def with_accuracy(self, accuracy) -> GrainReduction:
        return dataclasses.replace(self, accuracy=accuracy)

    @functools.cached_property
    def momentum_row(self) -> np.ndarray:
        """The grain's angular momentum per unit rate of its FE unknowns: the rigid rotation's row times the
        mass (its unit-material row, kept in the mesh's geometry rows, times the density)."""
        mesh = self.mesh
        density = (self.grain or mesh.grain).density
        rows = getattr(mesh, "geometry_rows", None)
        if rows is None:
            return mesh.rigid_rotation() @ mesh.mass * (density / mesh.grain.density)
        if "momentum" not in rows:  # first for this geometry: per unit density
            rows["momentum"] = (mesh.rigid_rotation() @ mesh.mass) / mesh.grain.density
        return rows["momentum"] * density


def craig_bampton(
    fe, stations: tuple[str, ...], station_x: np.ndarray, n_modes: int, *, residual: bool = True
) -> GrainReduction:
    """Reduce the grain to one rotation per station plus `n_modes` fixed-interface modes.

    `fe`: the grain's FE model, a :class:`GrainMesh` or a :class:`modal_model.grain.solid.SolidMesh` (its
    interface(), mass, stiffness, shear and bonded unknowns). Constraint modes: ψ_b = T θ on the face,
    ψ_i = −K_ii⁻¹ K_ib T θ inside (statics, the other stations
    held); with every θ equal they are the rigid rotation (no strain). Fixed-interface modes: the face held.
    With `residual`, one residual inertia vector per station is added to the fixed-interface subspace (the
    static response of the held grain to the inertia load of each constraint mode, as the slices'
    fixed-interface basis does) and the subspace is re-diagonalized (Rayleigh–Ritz), so the modal block
    stays diagonal while the truncated modes' static flexibility is kept.
    """
    station_x = np.asarray(station_x, dtype=float)
    if station_x.size == 0:
        raise InputError("coupling.stations", "the grain spans no station")
    if n_modes < 0:
        raise InputError("propellant_modes", f"must be >= 0; got {n_modes}")
    b = fe.bonded
    i = np.setdiff1d(np.arange(fe.n_dofs), b)
    t = fe.interface(station_x)
    k, m = fe.stiffness, fe.mass
    k_ii, m_ii = k[i][:, i].tocsc(), m[i][:, i].tocsc()
    solve = factorized(k_ii, fe.mirror.restricted(i) if fe.mirror is not None else None)
    constraint = np.zeros((fe.n_dofs, station_x.size))
    constraint[b] = t
    constraint[i] = -solve(np.asarray(k[i][:, b] @ t))
    omega, phi_i = _eigen(k_ii, m_ii, n_modes, solve) if n_modes else (np.zeros(0), np.zeros((i.size, 0)))
    if residual:
        loads = np.asarray(m[i] @ constraint)  # inertia of the constraint modes on the held grain
        subspace = np.hstack([phi_i, solve(loads)])
        q, _ = np.linalg.qr(subspace)
        w2, y = linalg.eigh(q.T @ (k_ii @ q), q.T @ (m_ii @ q))
        keep = w2 > 0.0
        phi_i = q @ y[:, keep]
        phi_i /= np.sqrt(np.einsum("ij,ij->j", phi_i, m_ii @ phi_i))
        omega = np.sqrt(w2[keep])
    phi = np.zeros((fe.n_dofs, omega.size))
    phi[i] = phi_i
    basis = np.hstack([constraint, phi])
    mass = basis.T @ (m @ basis)
    stiffness = basis.T @ (k @ basis)
    shear = basis.T @ (fe.shear @ basis)
    return GrainReduction(
        tuple(stations),
        station_x,
        0.5 * (mass + mass.T),
        0.5 * (stiffness + stiffness.T),
        0.5 * (shear + shear.T),
        omega,
        basis,
        fe,
    )


def closed_form_modes(grain: Grain, radial: int, axial: int) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """A uniform grain with the bonded face held and free bore and ends: ψ = p_n(r)/r cos(mπx/L) with
    ω² = (G/δ)(λ_n² + (mπ/L)²), λ_n the exact free-pinned Bessel roots (n = 1..radial, m = 0..axial-1),
    sorted by ω, with their (n, m). Not defined for a bore that varies."""
    if len(set(grain.bore.radius)) != 1:
        raise InputError("coupling.bore", "the closed form is for a uniform bore")
    cylinder = HollowCylinder(
        grain.outer_radius, grain.bore.radius[0], grain.length, grain.density, grain.shear_modulus
    )
    c2 = grain.shear_modulus / grain.density
    lam = shear_modes(cylinder, radial, "free-pinned").omega / np.sqrt(c2)
    pairs = [(n + 1, m) for n in range(radial) for m in range(axial)]
    omega = np.array([np.sqrt(c2 * (lam[n - 1] ** 2 + (m * np.pi / grain.length) ** 2)) for n, m in pairs])
    order = np.argsort(omega)
    return omega[order], [pairs[k] for k in order]


def mode_labels(grain: Grain, omega: np.ndarray, tolerance: float = 1e-3) -> list[tuple[int, int] | None]:
    """(n, m) of each FE mode of a uniform grain (the closed-form mode within `tolerance`), None where the
    bore varies or nothing is that close."""
    if len(set(grain.bore.radius)) != 1:
        return [None] * len(omega)
    exact, pairs = closed_form_modes(grain, 12, 4 * len(omega) + 4)
    labels = []
    for w in omega:
        k = int(np.argmin(np.abs(exact / w - 1)))
        labels.append(pairs[k] if abs(exact[k] / w - 1) < tolerance else None)
    return labels
