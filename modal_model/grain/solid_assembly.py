"""The solid grain's element matrices, vectorized over elements (:mod:`modal_model.grain.solid`).

scikit-fem's generic forms evaluate a form once per pair of basis functions (900 Python calls for a P2 vector
tetrahedron) and were 95 % of the mesh's cost. Here each element's gradient products are formed once,

    D_ab^ij = ∫ ∂_i φ_a ∂_j φ_b dV,        (batched matrix products over the elements)

and the forms are read off them for u = φ_a e_k, v = φ_b e_l (δ the Kronecker delta):

    2G dev ε(u) : dev ε(v)  =  2G (½ δ_kl Σ_i D_ab^ii + ½ D_ab^lk − ⅓ D_ab^kl),
    δ u · v = δ δ_kl ∫ φ_a φ_b,   G div u q = G ∫ ∂_k φ_a ψ_q,   (G²/K) p q = (G²/K) ∫ ψ_p ψ_q,

on the same quadrature as scikit-fem's bases (tested equal to its forms). The vector unknowns are numbered
as scikit-fem's ``ElementVector`` numbers them: component k of scalar node n is 3n + k.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

#: Entries of a batch's element matrices (elements × (3 · functions)²): bounds each work array to about
#: 150 MB (20 000 P2 elements, 5 000 P3).
BATCH_ENTRIES = 18_000_000


def _sparse(
    values: np.ndarray, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]
) -> sparse.csr_matrix:
    """Sum the element matrices (elements, n_rows, n_cols) into the global matrix."""
    r = np.broadcast_to(rows[:, :, None], values.shape)
    c = np.broadcast_to(cols[:, None, :], values.shape)
    return sparse.csr_matrix((values.ravel(), (r.ravel(), c.ravel())), shape=shape)


def _blocks(values: np.ndarray, dofs: np.ndarray, n_nodes: int) -> sparse.csr_matrix:
    """Sum the vector element matrices (elements, nb, 3, nb, 3) into the global matrix as 3 × 3 blocks
    over the scalar nodes' pattern: a ninth of the index work of summing every entry."""
    key = (dofs[:, :, None].astype(np.int64) * n_nodes + dofs[:, None, :]).ravel()
    pattern, position = np.unique(key, return_inverse=True)
    data = np.empty((pattern.size, 3, 3))
    blocks = values.transpose(0, 1, 3, 2, 4).reshape(-1, 3, 3)  # (e·a·b, k, l)
    for k in range(3):
        for m in range(3):
            data[:, k, m] = np.bincount(position, weights=blocks[:, k, m], minlength=pattern.size)
    rows, cols = np.divmod(pattern, n_nodes)
    indptr = np.searchsorted(rows, np.arange(n_nodes + 1))
    return sparse.bsr_matrix((data, cols, indptr), shape=(3 * n_nodes, 3 * n_nodes)).tocsr()


def solid_matrices(
    scalar, pressure=None, *, g: float, bulk: float, rho: float
) -> dict[str, sparse.csr_matrix]:
    """The deviatoric stiffness ``a`` and mass ``m``; with a pressure basis the divergence ``b`` (pressure
    rows) and compliance ``c`` of the mixed solid, without one the volumetric ``v`` (K div u div v).

    Parameters
    ----------
    scalar : skfem.CellBasis
        The scalar quadratic basis (its dofs are the vector basis's nodes).
    pressure : skfem.CellBasis, optional
        The scalar pressure basis on the same mesh and quadrature (None: displacement elements only).
    g, bulk, rho : float
        Shear modulus G [Pa], bulk modulus K [Pa], density δ [kg/m³].
    """
    n_nodes, nb = scalar.N, scalar.Nbfun
    dofs = scalar.element_dofs.T  # (elements, nb)
    vector_dofs = (3 * dofs[:, :, None] + np.arange(3)).reshape(dofs.shape[0], 3 * nb)
    parts: dict[str, list] = {"a": [], "m": []} | ({"v": []} if pressure is None else {"b": [], "c": []})
    eye = np.eye(3)
    batch = max(1, BATCH_ENTRIES // (3 * nb) ** 2)
    for start in range(0, dofs.shape[0], batch):
        cut = slice(start, start + batch)
        dx = scalar.dx[cut]  # (e, q)
        grad = np.stack([scalar.basis[a][0].grad[:, cut] for a in range(nb)], axis=1)  # (3, nb, e, q)
        grad = grad.transpose(2, 1, 0, 3).reshape(dx.shape[0], 3 * nb, -1)  # (e, a·i, q)
        d = np.matmul(grad * dx[:, None, :], grad.transpose(0, 2, 1)).reshape(-1, nb, 3, nb, 3)
        trace = np.einsum("eaibi->eab", d)
        local = 0.5 * trace[:, :, None, :, None] * eye[None, None, :, None, :]
        local = local + 0.5 * d.transpose(0, 1, 4, 3, 2) - d / 3.0
        parts["a"].append(2.0 * g * local)
        value = np.stack([np.asarray(scalar.basis[a][0])[cut] for a in range(nb)], axis=1)  # (e, nb, q)
        parts["m"].append(rho * np.matmul(value * dx[:, None, :], value.transpose(0, 2, 1)))  # (e, nb, nb)
        if pressure is None:
            parts["v"].append(bulk * d)
            continue
        p_dofs = pressure.element_dofs.T
        psi = np.stack(
            [np.asarray(pressure.basis[q][0])[cut] for q in range(pressure.Nbfun)], axis=1
        )  # (e, npb, q)
        b = g * np.matmul(psi * dx[:, None, :], grad.transpose(0, 2, 1))  # (e, npb, nb·3)
        parts["b"].append((b, p_dofs[cut], vector_dofs[cut]))
        c = (g * g / bulk) * np.matmul(psi * dx[:, None, :], psi.transpose(0, 2, 1))
        parts["c"].append((c, p_dofs[cut], p_dofs[cut]))
    out = {
        "a": _blocks(np.concatenate(parts["a"]), dofs, n_nodes),
        # the mass is the scalar one on each component: its Kronecker product with I₃ in the 3n + k order
        "m": sparse.kron(_sparse(np.concatenate(parts["m"]), dofs, dofs, (n_nodes, n_nodes)), eye).tocsr(),
    }
    if pressure is None:
        return out | {"v": _blocks(np.concatenate(parts["v"]), dofs, n_nodes)}
    n_u, n_p = 3 * n_nodes, pressure.N
    shapes = {"b": (n_p, n_u), "c": (n_p, n_p)}
    return out | {
        name: _sparse(*(np.concatenate(column) for column in zip(*parts[name], strict=True)), shapes[name])
        for name in ("b", "c")
    }
