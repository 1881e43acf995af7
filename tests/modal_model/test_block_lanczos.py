"""The shift-invert block Lanczos iteration against dense LAPACK on a condensed saddle point, against
ARPACK on a small solid grain, and a pencil with fewer finite modes than asked."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import linalg, sparse
from scipy.sparse import linalg as sparse_linalg

from modal_model.grain.block_lanczos import lowest_modes
from modal_model.grain.continuum import factorized
from modal_model.grain.solid import SolidGrain, solid_mesh
from tests.modal_model.test_solid import STAR, _grain


def _saddle(seed: int, n_u: int = 60, n_p: int = 15):
    """K = [A Bᵀ; B −C], M = [M_u 0; 0 0]: a mixed method's pencil, and its condensed stiffness A + Bᵀ C⁻¹ B
    (the pressure eliminated), with M_u, the reference pencil."""
    rng = np.random.default_rng(seed)
    f = rng.standard_normal((n_u, n_u))
    a = f @ f.T + n_u * np.eye(n_u)
    b = rng.standard_normal((n_p, n_u))
    c = np.diag(rng.uniform(0.01, 0.1, n_p))
    g = rng.standard_normal((n_u, n_u))
    m_u = g @ g.T / n_u + np.eye(n_u)
    k = np.block([[a, b.T], [b, -c]])
    m = sparse.csr_matrix(linalg.block_diag(m_u, np.zeros((n_p, n_p))))
    return k, m, a + b.T @ np.linalg.solve(c, b), m_u, b, c


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), block=st.integers(1, 6), n_modes=st.integers(1, 8))
def test_the_lowest_modes_of_a_saddle_point_are_the_condensed_pencils(seed, block, n_modes):
    """Eigenvalues equal LAPACK's on the condensed pencil to 1e-10; each shape's displacement is an
    eigenvector of it to the iteration's tolerance and its pressure the one the constraint row implies
    (B u = C p). The solver is the grain's own (SuperLU): the iteration calls it from two threads at once,
    which scipy's dense `lu_solve` does not survive (below)."""
    k, m, k_c, m_u, b, c = _saddle(seed)
    w2, v = lowest_modes(m, n_modes, factorized(sparse.csr_matrix(k)), block=block)
    exact = linalg.eigh(k_c, m_u, eigvals_only=True)[:n_modes]
    assert np.allclose(w2, exact, rtol=1e-10, atol=0.0)
    u, p = v[: m_u.shape[0]], v[m_u.shape[0] :]
    # the iteration's own measure, the operator's residual ‖K⁻¹M u − u/ω²‖_M ≤ 1e-6 ‖u‖_M / ω²
    residual = np.linalg.solve(k_c, m_u @ u) - u / w2
    size = np.sqrt(np.einsum("ij,ij->j", residual, m_u @ residual) / np.einsum("ij,ij->j", u, m_u @ u))
    assert (size * w2).max() <= 1e-6
    assert np.allclose(c @ p, b @ u, rtol=0.0, atol=1e-8 * np.abs(b @ u).max())


def test_on_a_solid_grain_it_finds_arpacks_modes():
    """A small star half-sector (its saddle point, the bonded face held): the 12 lowest eigenvalues equal
    ARPACK's (shift-invert about 0, single vectors) to 1e-10."""
    fe = solid_mesh(_grain(STAR, length=0.3), radial_elements=2, angular_elements=2, axial_elements=2)
    free = np.setdiff1d(np.arange(fe.n_dofs), fe.bonded)
    k, m = fe.stiffness[free][:, free], fe.mass[free][:, free]
    solve = factorized(k)
    w2, _ = lowest_modes(m, 12, solve)
    inverse = sparse_linalg.LinearOperator(k.shape, matvec=solve, dtype=float)
    arpack = sparse_linalg.eigsh(k.tocsc(), k=12, M=m.tocsc(), sigma=0.0, OPinv=inverse, tol=1e-12)[0]
    assert isinstance(fe.grain, SolidGrain)
    assert np.allclose(w2, np.sort(arpack), rtol=1e-10, atol=0.0)


def test_a_pencil_with_fewer_finite_modes_than_asked_is_refused():
    """M of rank 3 has three finite eigenvalues: asking for five stops when the space stops growing."""
    k = np.diag(np.arange(1.0, 11.0))
    m = sparse.diags(np.r_[np.ones(3), np.zeros(7)]).tocsr()
    with pytest.raises(RuntimeError, match="before 5 modes converged"):
        lowest_modes(m, 5, factorized(sparse.csr_matrix(k)), block=2)


def test_the_grain_s_solver_gives_the_same_bits_from_two_threads_at_once():
    """The iteration splits each block's solve over two threads, so the solver must be safe to call
    concurrently: SuperLU's solves of uneven column counts from two threads equal the same solves one
    after the other, bit for bit (a 3-D Laplacian). scipy's dense `lu_solve` (OpenBLAS 0.3.30's getrs)
    was not: two threads with 2 and 1 columns corrupted the heap (a CI run's segfault, reproduced)."""
    line = sparse.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(10, 10))
    eye = sparse.eye(10)
    k = sparse.kron(sparse.kron(line, eye), eye) + sparse.kron(eye, sparse.kron(line, eye))
    solve = factorized((k + sparse.kron(eye, sparse.kron(eye, line))).tocsr())
    rng = np.random.default_rng(0)
    with ThreadPoolExecutor(max_workers=2) as pool:
        for _ in range(200):
            parts = np.array_split(rng.standard_normal((1000, int(rng.integers(2, 13)))), 2, axis=1)
            together = list(pool.map(solve, parts))
            assert all(np.array_equal(a, solve(p)) for a, p in zip(together, parts, strict=True))
