"""What is read off a solution of the solid grain (:mod:`modal_model.grain.solid`): each mode's character
(torsional, radial, axial) by where its kinetic energy is, and the bond shear stress over the bonded face
from the bonded nodes' reactions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .solid import SolidMesh

#: A mode's character: the share of its kinetic energy in one displacement direction that names it. 0.9:
#: on the star's converged shapes (docs/VALIDATION.md section 17) its first ten torsional modes hold 0.97 or
#: more in e_θ, and a mode holding 0.89 has a tenth of its energy in warping and breathing: "other".
CHARACTER_SHARE = 0.9
#: The directions of :func:`energy_shares`, and the character each names.
DIRECTIONS = {"circumferential": "torsional", "radial": "radial/breathing", "axial": "axial"}


def energy_shares(fe: SolidMesh, shapes: np.ndarray) -> np.ndarray:
    """(modes, 3): each mode's (columns of `shapes`, over w) kinetic energy in u·e_θ, u·e_r and u_x, as
    shares of its total (the mass matrix is block diagonal by component, so the three add up to 1)."""
    index = fe.displacement.split_indices()
    nodes = fe._nodes
    theta = np.arctan2(nodes[2], nodes[1])
    c, s = np.cos(theta), np.sin(theta)
    m = fe.displacement_mass
    u = fe.expand @ shapes  # (full displacement dofs, modes)
    uy, uz = u[index[1]], u[index[2]]
    out = []
    for amplitude, cy, cz in (
        (-s[:, None] * uy + c[:, None] * uz, -s, c),
        (c[:, None] * uy + s[:, None] * uz, c, s),
    ):
        v = np.zeros_like(u)
        v[index[1]], v[index[2]] = amplitude * cy[:, None], amplitude * cz[:, None]
        out.append(np.einsum("ij,ij->j", v, m @ v))
    v = np.zeros_like(u)
    v[index[0]] = u[index[0]]
    out.append(np.einsum("ij,ij->j", v, m @ v))
    energy = np.stack(out, axis=1)
    return energy / energy.sum(axis=1, keepdims=True)


def mode_characters(fe: SolidMesh, shapes: np.ndarray, share: float = CHARACTER_SHARE) -> list[str]:
    """ "torsional", "radial/breathing", "axial" or "other" for each mode (columns of `shapes`, over w):
    the direction (e_θ, e_r, e_x) holding at least `share` of its kinetic energy (:func:`energy_shares`)."""
    names = list(DIRECTIONS.values())
    return [
        names[int(np.argmax(row))] if row.max() >= share else "other" for row in energy_shares(fe, shapes)
    ]


@dataclass(frozen=True, eq=False)
class BondStress:
    """The bond shear stress τ_rθ over the bonded face (result object): at the face's nodes, x [m] from the
    grain's aft end, θ [rad], and the amplitude [Pa] (complex for a harmonic response)."""

    x: np.ndarray
    theta: np.ndarray
    stress: np.ndarray
    area: np.ndarray
    radius: float

    @property
    def torque(self) -> complex:
        """∫ τ_rθ R0 dA over the face [N·m] (each node's share of the area: the P1 face mass's row sums)."""
        return complex(np.sum(self.area * self.stress) * self.radius)

    def peak(self, away_from_ends: float = 0.0) -> tuple[float, float, float]:
        """(|τ| [Pa], x [m], θ [rad]) where the amplitude is largest, leaving out `away_from_ends` [m] at
        each end of the grain (where the bonded face meets a free end the stress is singular: its peak
        there grows with every refinement)."""
        keep = (self.x >= self.x.min() + away_from_ends) & (self.x <= self.x.max() - away_from_ends)
        k = np.flatnonzero(keep)[int(np.argmax(np.abs(self.stress[keep])))]
        return float(np.abs(self.stress[k])), float(self.x[k]), float(self.theta[k])


def bond_stress(fe: SolidMesh, w: np.ndarray, omega: float = 0.0, modulus_ratio: complex = 1.0) -> BondStress:
    """τ_rθ on the bonded face for the unknowns `w` (real or complex) of a harmonic response at ω [rad/s]
    (0: static) of a propellant whose shear modulus is `modulus_ratio` times G (a Prony law's G*(iω)/G0;
    the bulk part stays), recovered from the bonded nodes' reactions (K − ω²M) w, not from derivatives: the
    traction t_θ whose work on every linear face field equals the reactions' (M₁ t = Iᵀ f_θ, M₁ the face's
    P1 mass matrix, I the P1-in-P_k interpolation), so its integral over the face is exactly the bond
    torque. (Derivatives of P2 at the face converge as h and miss the torque by per cent; the P2 traction
    M₂⁻¹ f_θ oscillates between corner and edge nodes.) The half-sector's values are mirrored around the
    circumference (τ_rθ of the antisymmetric field is even under the reflections). Values at the face's
    corner nodes."""
    from scipy.sparse.linalg import splu
    from skfem import ElementTetP1, FacetBasis

    from . import fe_forms

    mesh = fe.mesh
    n_vertices = int(mesh.t.max()) + 1
    corners = mesh.doflocs[:, :n_vertices]
    on = np.isclose(np.hypot(corners[1], corners[2]), fe.grain.outer_radius, rtol=1e-9)
    facets = np.flatnonzero(on[mesh.facets].all(axis=0))
    face = FacetBasis(mesh, ElementTetP1(), facets=facets, intorder=4)

    vertices = np.unique(mesh.facets[:, facets])
    m_face = fe_forms.face_mass.assemble(face).tocsc()[vertices][:, vertices]
    stiffness = fe.stiffness + (modulus_ratio - 1.0) * fe.shear if modulus_ratio != 1.0 else fe.stiffness
    reaction = ((stiffness - omega**2 * fe.mass) @ np.asarray(w)) / fe.sectors  # the mesh's own share
    forces = fe.expand @ reaction  # on the full displacement dofs (e_θ for a cut-plane node)
    index = fe.displacement.split_indices()
    points = fe._nodes
    theta_all = np.arctan2(points[2], points[1])
    f_theta = -np.sin(theta_all) * forces[index[1]] + np.cos(theta_all) * forces[index[2]]  # per node
    # onto the corners (Iᵀ): a P2 edge's middle node gives half its force to each end, a cubic edge's
    # nodes two thirds to the nearer, a cubic face's node a third to each corner
    f_corner = fe.corner_weights.T @ f_theta
    solve = splu(m_face).solve
    rhs = f_corner[vertices]
    stress = solve(rhs.real) + 1j * solve(rhs.imag) if np.iscomplexobj(rhs) else solve(rhs)
    x, theta = corners[0, vertices], np.arctan2(corners[2, vertices], corners[1, vertices])
    area = np.asarray(m_face.sum(axis=1)).ravel()
    if fe.sectors > 1:  # mirror the half-sector around the circumference
        copies = [(x, (k * fe.half_angle + (theta if k % 2 == 0 else fe.half_angle - theta)), stress, area)
                  for k in range(fe.sectors)]  # fmt: skip
        x, theta, stress, area = (np.concatenate(c) for c in zip(*copies, strict=True))
    return BondStress(x, np.mod(theta, 2 * np.pi), stress, area, fe.grain.outer_radius)
