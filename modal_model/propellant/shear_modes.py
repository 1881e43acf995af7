"""Pure circumferential shear modes of a thick-walled hollow propellant cylinder (report ch. II, App. A, B).

The circumferential deflection p(r) obeys Bessel's equation of order one (eq 2-15),
p'' + p'/r + (λ² − 1/r²) p = 0, so p = A J1(λr) + B Y1(λr) (eq 2-16), with λ² = ω² δ / G.

Each face is either *free* (zero shear stress: p' = p/r, eq 2-17) or *pinned* (p = 0, eq A-4). The
recurrence x Z0(x) − 2 Z1(x) = −x Z2(x) (eqs 2-21, 2-22) turns the free condition into a Z2 condition, so
for every case of the coefficient table of eq A-13 the secular equation is, up to a factor that never
vanishes for λ > 0,

    D(λ) = Jν(λR0) Yμ(λRi) − Yν(λR0) Jμ(λRi) = 0,       μ, ν = 2 (free) or 1 (pinned)

(μ for the inner face, ν for the outer). The printed form A-13 carries an extra factor λ²R0Ri (free-free),
which puts a spurious root at λ = 0; the rigid rotation p = r is added explicitly instead.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np
from scipy import special

from ..errors import InputError, require
from ..units import require_finite

Boundary = Literal["free-free", "free-pinned", "pinned-free"]
BOUNDARIES: tuple[str, ...] = get_args(Boundary)

# Bessel order of the face condition (inner, outer): free face -> Z2, pinned face -> Z1.
_ORDERS = {"free-free": (2, 2), "free-pinned": (2, 1), "pinned-free": (1, 2)}

# Root scan step in t = λ (R0 − Ri): the asymptotic root spacing is π, the scan is 16 times finer.
_SCAN_STEP = np.pi / 16.0


@dataclass(frozen=True)
class HollowCylinder:
    """A thick-walled hollow cylinder of propellant in pure circumferential shear (report fig. 1).

    All values in SI.

    Parameters
    ----------
    outer_radius : float
        R0 [m], the case-bonded radius.
    inner_radius : float
        Ri [m], the bore; 0 < Ri < R0.
    length : float
        l [m].
    density : float
        δ [kg/m³], mass density.
    shear_modulus : float
        G [Pa], the elastic (zero-frequency) shear modulus G0.
    """

    outer_radius: float
    inner_radius: float
    length: float
    density: float
    shear_modulus: float

    def __post_init__(self) -> None:
        for name in ("outer_radius", "inner_radius", "length", "density", "shear_modulus"):
            object.__setattr__(self, name, require_finite(getattr(self, name), name))
        if self.inner_radius >= self.outer_radius:
            raise InputError(
                "inner_radius",
                f"must be smaller than outer_radius ({self.inner_radius} m >= {self.outer_radius} m)",
            )

    @property
    def radius_ratio(self) -> float:
        """Ri / R0."""
        return self.inner_radius / self.outer_radius

    @property
    def thickness(self) -> float:
        """R0 − Ri [m]."""
        return self.outer_radius - self.inner_radius

    @property
    def shear_wave_speed(self) -> float:
        """sqrt(G/δ) [m/s]: ω = λ sqrt(G/δ)."""
        return float(np.sqrt(self.shear_modulus / self.density))

    @property
    def polar_inertia(self) -> float:
        """Rigid-body roll inertia π l δ (R0⁴ − Ri⁴) / 2 [kg·m²]."""
        return 0.5 * np.pi * self.length * self.density * (self.outer_radius**4 - self.inner_radius**4)

    @property
    def mass(self) -> float:
        """π l δ (R0² − Ri²) [kg]."""
        return np.pi * self.length * self.density * (self.outer_radius**2 - self.inner_radius**2)


def check_boundary(boundary: str) -> Boundary:
    """Return `boundary` if it is one of :data:`BOUNDARIES`, else raise :class:`InputError`."""
    if boundary not in _ORDERS:
        raise InputError("boundary", f"unknown boundary {boundary!r}; allowed: {', '.join(BOUNDARIES)}")
    return boundary  # type: ignore[return-value]


def bessel_jy(order: int, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J_order(x) and Y_order(x) for order 0, 1, 2 at x > 0, fast.

    Orders 0 and 1 use scipy's dedicated j0/j1/y0/y1 (about 10x faster than jv/yv); order 2 the
    recurrence Z2 = (2/x) Z1 − Z0, which is stable for Y and for J at x >= 1. J2 below x = 1 (where the
    recurrence cancels, relative error ~8 eps/x²) comes from jv.
    """
    x = np.asarray(x, dtype=float)
    if order == 0:
        return special.j0(x), special.y0(x)
    j1, y1 = special.j1(x), special.y1(x)
    if order == 1:
        return j1, y1
    j2 = 2.0 * j1 / x - special.j0(x)
    y2 = 2.0 * y1 / x - special.y0(x)
    small = x < 1.0
    if small.any():
        j2 = np.where(small, special.jv(2, np.where(small, x, 1.0)), j2)
    return j2, y2


def secular_function(t: np.ndarray, radius_ratio: np.ndarray | float, boundary: Boundary) -> np.ndarray:
    """The scaled secular determinant (eq A-13 in the Z2/Z1 form) as a function of t = λ (R0 − Ri).

    Scaled by (π/2) sqrt(λR0 · λRi) so that it behaves like ±sin(t + phase) and stays O(1) for large t.

    Parameters
    ----------
    t : array_like
        Dimensionless eigenvalue λ (R0 − Ri) > 0.
    radius_ratio : array_like
        Ri / R0, broadcast against `t`.
    boundary : {"free-free", "free-pinned", "pinned-free"}
        Inner–outer face conditions.

    Returns
    -------
    numpy.ndarray
        The scaled determinant; its zeros are the eigenvalues.
    """
    inner_order, outer_order = _ORDERS[check_boundary(boundary)]
    rho = np.asarray(radius_ratio, dtype=float)
    x_outer = np.asarray(t, dtype=float) / (1.0 - rho)  # λ R0
    x_inner = rho * x_outer  # λ Ri
    j_outer, y_outer = bessel_jy(outer_order, x_outer)
    j_inner, y_inner = bessel_jy(inner_order, x_inner)
    det = j_outer * y_inner - y_outer * j_inner
    return 0.5 * np.pi * np.sqrt(x_outer * x_inner) * det


def _refine(f, lo: np.ndarray, hi: np.ndarray, f_lo: np.ndarray, f_hi: np.ndarray) -> np.ndarray:
    """Vectorized Illinois (modified regula falsi) refinement of bracketed roots to ~1e-14 relative.

    Every bracket keeps a sign change, so convergence is guaranteed; the Illinois halving makes it
    superlinear. One call refines all brackets at once, which is what makes sweeps over thousands of
    geometries cheap (see benchmarks/bench_propellant.py). Checked against scipy.optimize.brentq in the
    tests.
    """
    a, b, fa, fb = lo.copy(), hi.copy(), f_lo.copy(), f_hi.copy()
    for _ in range(200):
        active = np.abs(b - a) > 1e-14 * np.abs(b)
        if not active.any():
            break
        c = np.where(active, (a * fb - b * fa) / (fb - fa), b)
        # Guard the secant point inside the bracket (round-off at tiny brackets).
        c = np.clip(c, np.minimum(a, b), np.maximum(a, b))
        fc = np.where(active, f(c), fb)
        exact = fc == 0.0
        flip = (np.sign(fc) != np.sign(fb)) & active
        keep = ~flip & active
        a = np.where(flip, b, a)
        fa = np.where(flip, fb, np.where(keep, 0.5 * fa, fa))
        b, fb = np.where(active, c, b), np.where(active, fc, fb)
        a = np.where(exact, c, a)
    return 0.5 * (a + b)


def find_roots(
    func: Callable[[np.ndarray, np.ndarray], np.ndarray], radius_ratio: np.ndarray | float, n_roots: int
) -> np.ndarray:
    """The first `n_roots` roots t > 0 of ``func(t, radius_ratio)``, vectorized over radius ratios.

    Parameters
    ----------
    func : callable
        ``func(t, rho)`` -> values, an O(1), pole-free secular function of t = λ (R0 − Ri).
    radius_ratio : array_like
        Ri / R0 values in (0, 1), any shape.
    n_roots : int
        Number of roots per ratio (>= 1).

    Returns
    -------
    numpy.ndarray
        Shape ``radius_ratio.shape + (n_roots,)``, ascending along the last axis.

    Notes
    -----
    The grid steps π/16 from π/16 upward, 16 times finer than the asymptotic spacing π; below π/16 it
    is logarithmic (16 points a decade) down to t = 1e-4 ρ. The small-t part is needed: pinned-free with
    a small bore has a nearly rigid first mode, λ1 R0 ≈ 2√2 Ri/R0 (from the small-argument Bessel
    expansions), which a grid starting at a fixed t would miss. The scaled determinants keep one sign
    as t → 0 (no spurious root there). Roots of this Sturm–Liouville problem are simple and no two lie
    within one grid step, so every root shows as one sign change. The grid grows until every ratio has
    `n_roots` sign changes.
    """
    n_roots = check_modes(n_roots)
    rho = np.asarray(radius_ratio, dtype=float)
    if np.any(~np.isfinite(rho)) or np.any(rho <= 0.0) or np.any(rho >= 1.0):
        raise InputError("radius_ratio", "must lie in (0, 1)")
    flat = rho.reshape(-1, 1)
    t_max = (n_roots + 2) * np.pi
    t_min = 1e-4 * rho.min()
    low = np.geomspace(t_min, _SCAN_STEP, max(2, int(16 * np.log10(_SCAN_STEP / t_min))), endpoint=False)
    while True:
        grid = np.concatenate([low, np.arange(_SCAN_STEP, t_max + _SCAN_STEP, _SCAN_STEP)])
        values = func(grid[None, :], flat)
        change = np.signbit(values[:, :-1]) != np.signbit(values[:, 1:])
        if change.sum(axis=1).min() >= n_roots:
            break
        t_max *= 1.5
    # Column index of the first n_roots sign changes in every row.
    order = np.argsort(~change, axis=1, kind="stable")[:, :n_roots]
    rows = np.arange(flat.shape[0])[:, None]
    ratio = np.broadcast_to(flat, order.shape)
    roots = _refine(
        lambda t: func(t, ratio), grid[order], grid[order + 1], values[rows, order], values[rows, order + 1]
    )
    return roots.reshape((*rho.shape, n_roots))


@functools.lru_cache(maxsize=64)
def _roots_of_one_ratio(radius_ratio: float, boundary: Boundary, n_roots: int) -> np.ndarray:
    """:func:`dimensionless_roots` of one ratio, kept: they depend on the geometry only, and a dispersion
    study builds thousands of models of one bore whose modulus and vehicle vary (read only)."""
    roots = dimensionless_roots(radius_ratio, boundary, n_roots)
    roots.flags.writeable = False
    return roots


def dimensionless_roots(radius_ratio: np.ndarray | float, boundary: Boundary, n_roots: int) -> np.ndarray:
    """The first positive roots t_k = λ_k (R0 − Ri) of the secular equation A-13.

    They depend on Ri/R0 only. λ = 0 (the rigid rotation of the free-free case) is not a root of the
    scaled determinant and is not returned. See :func:`find_roots` for shapes and the method.
    """
    boundary = check_boundary(boundary)
    return find_roots(lambda t, rho: secular_function(t, rho, boundary), radius_ratio, n_roots)


#: Evaluates mode shapes: ``evaluator(r, derivative)`` -> p_n(r) or p_n'(r), shape (n_modes, len(r)).
ShapeEvaluator = Callable[[np.ndarray, bool], np.ndarray]


@dataclass(frozen=True, eq=False)
class ShearModes:
    """Shear modes of one cylinder for one boundary case (result object).

    Attributes
    ----------
    cylinder : HollowCylinder
        The geometry and material.
    boundary : str
        Inner–outer face conditions.
    method : {"exact", "asymptotic"}
        Bessel solution or the Appendix C asymptotic approximation.
    eigenvalues : numpy.ndarray
        λ_n [1/m], ascending; free-free starts with the rigid rotation λ = 0.
    generalized_mass : numpy.ndarray
        M_Fn = 2π l δ ∫ r p_n² dr [kg] (eq B-9 with the length l that C-2 and program A2168 include).
    normalization_radius : float
        Radius where p_n = 1: R0, except free-pinned (p(R0) = 0 there), normalized at Ri.
    rigid_coupling : numpy.ndarray or None
        L_n = 2π l δ ∫ r² p_n dr [kg·m], the mass coupling of each mode with the rigid rotation (the
        angular momentum per unit modal velocity); closed form for the exact modes, None for the
        asymptotic ones. Zero for the elastic free-free modes (orthogonal to p = r), J_p / R0 for their
        rigid rotation.
    """

    cylinder: HollowCylinder
    boundary: Boundary
    method: str
    eigenvalues: np.ndarray
    generalized_mass: np.ndarray
    normalization_radius: float
    evaluator: ShapeEvaluator = field(repr=False)
    rigid_coupling: np.ndarray | None = None

    @property
    def n_modes(self) -> int:
        return int(self.eigenvalues.size)

    @property
    def omega(self) -> np.ndarray:
        """Elastic natural frequencies ω_n = λ_n sqrt(G/δ) [rad/s]."""
        return self.eigenvalues * self.cylinder.shear_wave_speed

    @property
    def generalized_inertia(self) -> np.ndarray:
        """I_Fn = M_Fn R0² [kg·m²] (used in eq 3-49)."""
        return self.generalized_mass * self.cylinder.outer_radius**2

    @property
    def rigid(self) -> np.ndarray:
        """True for the rigid rotation mode (λ = 0)."""
        return self.eigenvalues == 0.0

    def shape(self, r: np.ndarray) -> np.ndarray:
        """Normalized mode shapes p_n(r) (eq A-14), shape (n_modes, len(r))."""
        return self.evaluator(np.atleast_1d(np.asarray(r, dtype=float)), False)

    def slope(self, r: np.ndarray) -> np.ndarray:
        """Derivatives p_n'(r) [1/m], shape (n_modes, len(r))."""
        return self.evaluator(np.atleast_1d(np.asarray(r, dtype=float)), True)

    def subset(self, index: slice) -> ShearModes:
        """The modes `index` (a slice of mode numbers) as their own ShearModes."""
        evaluator = self.evaluator

        def part(r: np.ndarray, derivative: bool) -> np.ndarray:
            return evaluator(r, derivative)[index]

        coupling = None if self.rigid_coupling is None else self.rigid_coupling[index]
        return ShearModes(
            self.cylinder,
            self.boundary,
            self.method,
            self.eigenvalues[index],
            self.generalized_mass[index],
            self.normalization_radius,
            part,
            coupling,
        )

    def shear_strain(self, r: np.ndarray) -> np.ndarray:
        """γ_n(r) = p_n' − p_n / r (eqs 2-6, 2-10), shape (n_modes, len(r))."""
        r = np.atleast_1d(np.asarray(r, dtype=float))
        return self.slope(r) - self.shape(r) / r


def rigid_rotation(cylinder: HollowCylinder, r: np.ndarray, derivative: bool) -> np.ndarray:
    """The rigid rotation p = r / R0 (unit deflection at R0) or its slope 1 / R0."""
    return (np.ones_like(r) if derivative else r) / cylinder.outer_radius


def check_modes(n_modes: object) -> int:
    """Return `n_modes` as int if it is an integer >= 1, else raise :class:`InputError` for ``modes``."""
    if isinstance(n_modes, bool) or not isinstance(n_modes, int | np.integer) or n_modes < 1:
        raise InputError("modes", f"must be an integer >= 1; got {n_modes!r}")
    return int(n_modes)


def normalization_radius(cylinder: HollowCylinder, boundary: Boundary) -> float:
    """R0 (eq A-14), except free-pinned: p(R0) = 0 there, so normalize at Ri (A-12 is in error)."""
    return cylinder.inner_radius if boundary == "free-pinned" else cylinder.outer_radius


class _BesselShapes:
    """Exact mode shapes C1(λr)/C1(λ r_norm) with C_k = J_μ(λRi) Y_k − Y_μ(λRi) J_k (eqs 2-28, A-9, A-14).

    μ is the inner face's order, so the inner condition holds for every λ; the outer one holds at the
    eigenvalues.
    """

    def __init__(self, cylinder: HollowCylinder, boundary: Boundary, lam: np.ndarray, r_norm: float):
        self.cylinder = cylinder
        self.elastic = lam > 0.0
        self.lam = lam[self.elastic][:, None]
        inner_order = _ORDERS[boundary][0]
        x_inner = self.lam * cylinder.inner_radius
        self.c_j, self.c_y = bessel_jy(inner_order, x_inner)
        self.norm = self.cylinder_function(1, self.lam * r_norm)

    def cylinder_function(self, order: int, x: np.ndarray) -> np.ndarray:
        j, y = bessel_jy(order, x)
        return self.c_j * y - self.c_y * j

    def __call__(self, r: np.ndarray, derivative: bool) -> np.ndarray:
        out = np.empty((self.elastic.size, r.size))
        out[~self.elastic] = rigid_rotation(self.cylinder, r, derivative)
        x = self.lam * r[None, :]
        p = self.cylinder_function(1, x) / self.norm
        if derivative:
            # C1'(x) = C1/x − C2, so p' = p/r − λ C2(λr) / norm.
            p = p / r[None, :] - self.lam * self.cylinder_function(2, x) / self.norm
        out[self.elastic] = p
        return out

    def generalized_mass(self) -> np.ndarray:
        """M_Fn = 2π l δ ∫ r p_n² dr in closed form (Lommel's integral).

        ∫ x C1(x)² dx = (x²/2) [C1(x)² − C0(x) C2(x)] for any cylinder function C; the rigid mode gives
        π l δ (R0⁴ − Ri⁴) / (2 R0²). Checked against Gauss–Legendre quadrature in the tests.
        """
        c = self.cylinder

        def lommel(x: np.ndarray) -> np.ndarray:
            c1 = self.cylinder_function(1, x)
            return 0.5 * x**2 * (c1**2 - self.cylinder_function(0, x) * self.cylinder_function(2, x))

        out = np.empty(self.elastic.size)
        out[~self.elastic] = c.polar_inertia / c.outer_radius**2
        integral = (lommel(self.lam * c.outer_radius) - lommel(self.lam * c.inner_radius)) / (
            self.lam * self.norm
        ) ** 2
        out[self.elastic] = 2.0 * np.pi * c.length * c.density * integral[:, 0]
        return out

    def rigid_coupling(self) -> np.ndarray:
        """L_n = 2π l δ ∫ r² p_n dr in closed form.

        d/dx [x² C2(x)] = x² C1(x) for any cylinder function, so ∫ r² C1(λr) dr = r² C2(λr) / λ; the rigid
        rotation p = r/R0 gives J_p / R0. Checked against Gauss–Legendre quadrature in the tests.
        """
        c = self.cylinder
        out = np.empty(self.elastic.size)
        out[~self.elastic] = c.polar_inertia / c.outer_radius
        lam = self.lam

        def antiderivative(r: float) -> np.ndarray:
            return r**2 * self.cylinder_function(2, lam * r)

        integral = (antiderivative(c.outer_radius) - antiderivative(c.inner_radius)) / (lam * self.norm)
        out[self.elastic] = 2.0 * np.pi * c.length * c.density * integral[:, 0]
        return out


def shear_modes(cylinder: HollowCylinder, n_modes: int = 9, boundary: Boundary = "free-free") -> ShearModes:
    """Pure circumferential shear modes of a hollow cylinder (eqs A-13, A-14, B-9), exact Bessel solution.

    Parameters
    ----------
    cylinder : HollowCylinder
        Geometry and elastic shear modulus.
    n_modes : int
        Number of modes returned (>= 1). For free-free the rigid rotation λ = 0 is the first of them.
    boundary : {"free-free", "free-pinned", "pinned-free"}
        Inner–outer face conditions: free-pinned is free at Ri and p(R0) = 0 (eqs A-10, A-11);
        pinned-free is p(Ri) = 0 and free at R0 (eqs A-4..A-9).

    Returns
    -------
    ShearModes
        Eigenvalues, generalized masses, and mode shape evaluation.

    See Also
    --------
    modal_model.propellant.asymptotic.asymptotic_shear_modes : the Appendix C approximation.
    """
    require(cylinder, HollowCylinder, "cylinder", "a HollowCylinder")
    boundary = check_boundary(boundary)
    n_modes = check_modes(n_modes)
    n_rigid = 1 if boundary == "free-free" else 0
    lam = np.zeros(n_modes)
    if n_modes > n_rigid:
        roots = _roots_of_one_ratio(float(cylinder.radius_ratio), boundary, n_modes - n_rigid)
        lam[n_rigid:] = roots / cylinder.thickness
    r_norm = normalization_radius(cylinder, boundary)
    shapes = _BesselShapes(cylinder, boundary, lam, r_norm)
    return ShearModes(
        cylinder, boundary, "exact", lam, shapes.generalized_mass(), r_norm, shapes, shapes.rigid_coupling()
    )


Bond = Literal["outer", "inner"]


def fixed_interface_boundary(bond: Bond) -> Boundary:
    """The boundary of the fixed-interface modes: the bonded face pinned, the other free."""
    return "free-pinned" if bond == "outer" else "pinned-free"


def free_radius(cylinder: HollowCylinder, bond: Bond) -> float:
    """The radius of the free face of a slice bonded at `bond`."""
    return cylinder.inner_radius if bond == "outer" else cylinder.outer_radius


def bond_radius(cylinder: HollowCylinder, bond: Bond) -> float:
    """The bonded radius a: R0 for a case bond, Ri for a bore bond (the disc rig)."""
    return cylinder.outer_radius if bond == "outer" else cylinder.inner_radius
