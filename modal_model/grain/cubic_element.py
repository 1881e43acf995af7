"""The cubic Lagrange tetrahedron (P3, 20 nodes) as a scikit-fem element, which scikit-fem does not have.

Nodes: the four vertices, two on each edge (at a third and two thirds), one at each face's centroid. In
barycentric coordinates λ (λ_0 = 1 − x − y − z, λ_k the k-th reference coordinate) the shape functions are

    vertex a:           ½ λ_a (3λ_a − 1)(3λ_a − 2),
    edge a–b, near a:   9/2 λ_a λ_b (3λ_a − 1),
    face a, b, c:       27 λ_a λ_b λ_c.

An edge carries two nodes, and scikit-fem numbers an edge's unknowns in the order of the element's local
edge: the mesh's tetrahedra must list their vertices in increasing order (``np.sort(t, axis=0)``) so that
both elements sharing an edge see its near-a node at the same end. scikit-fem integrates with |det J|, so
the orientation this gives up costs nothing (tested: cubic fields are reproduced exactly and the mass is
the grain's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem.element import Element
from skfem.element.element_h1 import ElementH1
from skfem.mesh import MeshTet1
from skfem.refdom import RefTet

#: The reference tetrahedron's vertices and the gradients of the barycentric coordinates (constant).
VERTICES = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
GRADIENTS = np.array([[-1.0, -1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
#: scikit-fem's local edges and faces of a tetrahedron (``RefTet``), in its order.
EDGES = [tuple(e) for e in RefTet.edges]
FACES = [tuple(f) for f in RefTet.facets]
#: Each node's (kind, vertices): the vertex, the edge's near end first, the face.
NODES = (
    [("vertex", (a,)) for a in range(4)]
    + [("edge", pair) for a, b in EDGES for pair in ((a, b), (b, a))]
    + [("face", f) for f in FACES]
)


def _location(kind: str, vertices: tuple[int, ...]) -> np.ndarray:
    if kind == "edge":
        a, b = vertices
        return (2.0 * VERTICES[a] + VERTICES[b]) / 3.0
    return VERTICES[list(vertices)].mean(axis=0)


class ElementTetP3(ElementH1):
    """Piecewise cubic tetrahedron (module docstring); the tetrahedra must be sorted."""

    nodal_dofs = 1
    edge_dofs = 2
    facet_dofs = 1
    maxdeg = 3
    dofnames = ["u"] * 4
    doflocs = np.array([_location(kind, v) for kind, v in NODES])
    refdom = RefTet

    def lbasis(self, X, i):
        lam = np.concatenate([1.0 - X.sum(axis=0, keepdims=True), X])  # (4, ...) barycentric
        kind, v = NODES[i]
        slope = np.zeros_like(lam)  # ∂φ/∂λ_k
        if kind == "vertex":
            (a,) = v
            la = lam[a]
            phi = 0.5 * la * (3.0 * la - 1.0) * (3.0 * la - 2.0)
            slope[a] = 0.5 * (27.0 * la**2 - 18.0 * la + 2.0)
        elif kind == "edge":
            a, b = v
            la, lb = lam[a], lam[b]
            phi = 4.5 * la * lb * (3.0 * la - 1.0)
            slope[a] = 4.5 * lb * (6.0 * la - 1.0)
            slope[b] = 4.5 * la * (3.0 * la - 1.0)
        else:
            a, b, c = v
            phi = 27.0 * lam[a] * lam[b] * lam[c]
            slope[a] = 27.0 * lam[b] * lam[c]
            slope[b] = 27.0 * lam[a] * lam[c]
            slope[c] = 27.0 * lam[a] * lam[b]
        return phi, np.tensordot(GRADIENTS.T, slope, axes=1)


@dataclass(repr=False)
class MeshTet3(MeshTet1):
    """A tetrahedral mesh of cubic geometry: its doflocs are the P3 nodes in scikit-fem's numbering
    (vertices, then two per edge in ``mesh.edges`` order, the near-the-first-vertex one first, then one per
    facet), so the mapping is isoparametric with :class:`ElementTetP3`; the tetrahedra must be sorted."""

    elem: type[Element] = ElementTetP3
    affine: bool = False
