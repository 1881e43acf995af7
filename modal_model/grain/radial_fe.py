"""An independent radial finite-element model of the propellant shear eigenproblem.

Same physics as the Bessel solution, none of its formulas: Lagrange elements in r, with

    kinetic energy  T = π l δ ω² ∫ r p² dr,      strain energy  U = π l G ∫ r (p' − p/r)² dr

(eqs 3-4, 3-10 with eq 2-10) and the essential condition p = 0 at a pinned radius. A free face needs
nothing (its condition is natural). Elements of degree >= 1 reproduce p = r exactly, so the free-free
rigid rotation has a zero eigenvalue to round-off. Used to verify :mod:`modal_model.propellant.shear_modes`
and, later, as the untruncated propellant in the coupled-system reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from ..errors import InputError, require
from ..propellant.shear_modes import Boundary, HollowCylinder, check_boundary, normalization_radius


@dataclass(frozen=True, eq=False)
class RadialMesh:
    """Assembled radial FE matrices of one cylinder (no boundary condition applied).

    Attributes
    ----------
    nodes : numpy.ndarray
        Node radii [m], ascending, Ri first and R0 last.
    mass : numpy.ndarray
        Consistent mass matrix 2π l δ ∫ r N Nᵀ dr [kg].
    stiffness : numpy.ndarray
        Stiffness matrix 2π l G ∫ r (N' − N/r)(N' − N/r)ᵀ dr [N/m].
    """

    nodes: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray


def _lagrange(degree: int, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Equispaced Lagrange shape functions on [−1, 1] and their derivatives at points `xi`."""
    nodes = np.linspace(-1.0, 1.0, degree + 1)
    n = np.ones((degree + 1, xi.size))
    dn = np.zeros((degree + 1, xi.size))
    for a in range(degree + 1):
        others = [b for b in range(degree + 1) if b != a]
        for b in others:
            n[a] *= (xi - nodes[b]) / (nodes[a] - nodes[b])
        for c in others:
            term = np.full(xi.size, 1.0 / (nodes[a] - nodes[c]))
            for b in others:
                if b != c:
                    term *= (xi - nodes[b]) / (nodes[a] - nodes[b])
            dn[a] += term
    return n, dn


def radial_mesh(
    cylinder: HollowCylinder, n_elements: int, degree: int = 2, grading: float = 0.5
) -> RadialMesh:
    """Assemble mass and stiffness on a graded mesh of `n_elements` elements of the given degree.

    Parameters
    ----------
    cylinder : HollowCylinder
        Geometry and shear modulus (G0 for the elastic problem).
    n_elements : int
        Number of elements across R0 − Ri (>= 1).
    degree : int
        Polynomial degree 1, 2 or 3.
    grading : float
        Element edges are ``(1 − grading) · uniform + grading · logarithmic`` in r (0: uniform). Near a
        small bore a mode can vary like 1/r (the nearly rigid pinned-free mode, and any deflection when
        the cylinder is driven at Ri): logarithmic spacing resolves that, uniform spacing the waves.

    Returns
    -------
    RadialMesh
    """
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 1:
        raise InputError("n_elements", f"must be an integer >= 1; got {n_elements!r}")
    if degree not in (1, 2, 3):
        raise InputError("degree", f"must be 1, 2 or 3; got {degree!r}")
    if not 0.0 <= grading <= 1.0:
        raise InputError("grading", f"must lie in [0, 1]; got {grading!r}")
    c = cylinder
    s = np.linspace(0.0, 1.0, n_elements + 1)
    uniform = c.inner_radius + (c.outer_radius - c.inner_radius) * s
    logarithmic = c.inner_radius * (c.outer_radius / c.inner_radius) ** s
    edges = (1.0 - grading) * uniform + grading * logarithmic
    edges[[0, -1]] = c.inner_radius, c.outer_radius
    n_nodes = n_elements * degree + 1
    local = np.linspace(0.0, 1.0, degree + 1)[:-1]
    nodes = np.append((edges[:-1, None] + np.diff(edges)[:, None] * local).ravel(), c.outer_radius)
    # Gauss–Legendre with degree + 4 points: exact for the r-weighted polynomial mass, and the 1/r term
    # of the stiffness is smooth on r >= Ri > 0 (its quadrature error converges faster than the FE error).
    xi, w = np.polynomial.legendre.leggauss(degree + 4)
    shape, dshape = _lagrange(degree, xi)
    mass = np.zeros((n_nodes, n_nodes))
    stiffness = np.zeros((n_nodes, n_nodes))
    for e in range(n_elements):
        half = 0.5 * (edges[e + 1] - edges[e])
        r = edges[e] + half * (xi + 1.0)
        strain = dshape / half - shape / r  # (N' − N/r) at the Gauss points
        dofs = slice(e * degree, e * degree + degree + 1)
        mass[dofs, dofs] += (shape * (w * r * half)) @ shape.T
        stiffness[dofs, dofs] += (strain * (w * r * half)) @ strain.T
    scale = 2.0 * np.pi * c.length
    return RadialMesh(nodes, scale * c.density * mass, scale * c.shear_modulus * stiffness)


@dataclass(frozen=True, eq=False)
class RadialFEModes:
    """FE eigen-solution (result object).

    Attributes
    ----------
    nodes : numpy.ndarray
        Node radii [m].
    eigenvalues : numpy.ndarray
        λ_n = ω_n sqrt(δ/G) [1/m], ascending (rigid rotation ~0 for free-free).
    omega : numpy.ndarray
        ω_n [rad/s].
    shapes : numpy.ndarray
        Nodal mode shapes (n_modes, n_nodes), normalized to 1 at the same radius as the Bessel modes.
    generalized_mass : numpy.ndarray
        φᵀ M φ of the normalized shapes [kg].
    """

    nodes: np.ndarray
    eigenvalues: np.ndarray
    omega: np.ndarray
    shapes: np.ndarray
    generalized_mass: np.ndarray


def pinned_nodes(mesh: RadialMesh, boundary: Boundary) -> np.ndarray:
    """Indices of the nodes where p = 0 is imposed (inner node for pinned-free, outer for free-pinned)."""
    return {
        "free-free": np.array([], dtype=int),
        "pinned-free": np.array([0]),
        "free-pinned": np.array([mesh.nodes.size - 1]),
    }[boundary]


def radial_fe_modes(
    cylinder: HollowCylinder,
    n_modes: int,
    boundary: Boundary = "free-free",
    *,
    n_elements: int = 200,
    degree: int = 2,
    grading: float | None = None,
) -> RadialFEModes:
    """Shear modes from the radial FE model, solved with ``scipy.linalg.eigh(K, M)``.

    Parameters
    ----------
    cylinder : HollowCylinder
    n_modes : int
        Number of lowest modes returned.
    boundary : {"free-free", "free-pinned", "pinned-free"}
    n_elements, degree, grading
        Mesh size, element degree and grading (see :func:`radial_mesh`). By default the mesh is graded
        (0.5) when the bore is pinned, where the lowest mode varies like 1/r, and uniform otherwise
        (measured in docs/VALIDATION.md: each choice is 20 to 60 times more accurate in its own case).

    Returns
    -------
    RadialFEModes
    """
    require(cylinder, HollowCylinder, "cylinder", "a HollowCylinder")
    boundary = check_boundary(boundary)
    if grading is None:
        grading = 0.5 if boundary == "pinned-free" else 0.0
    mesh = radial_mesh(cylinder, n_elements, degree, grading)
    free = np.setdiff1d(np.arange(mesh.nodes.size), pinned_nodes(mesh, boundary))
    if not 1 <= n_modes <= free.size:
        raise InputError("modes", f"must lie in [1, {free.size}] for this mesh; got {n_modes!r}")
    k = mesh.stiffness[np.ix_(free, free)]
    m = mesh.mass[np.ix_(free, free)]
    omega2, vectors = linalg.eigh(k, m, subset_by_index=[0, n_modes - 1])
    shapes = np.zeros((n_modes, mesh.nodes.size))
    shapes[:, free] = vectors.T
    norm_node = int(np.argmin(np.abs(mesh.nodes - normalization_radius(cylinder, boundary))))
    shapes /= shapes[:, [norm_node]]
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    gen_mass = np.einsum("ni,ij,nj->n", shapes, mesh.mass, shapes)
    return RadialFEModes(mesh.nodes, omega / cylinder.shear_wave_speed, omega, shapes, gen_mass)
