"""The lowest modes of a large grain by a shift-invert block Lanczos iteration.

K x = ω² M x with K factored once (:func:`modal_model.grain.continuum.factorized`) and M possibly singular
(the solid's saddle point: no mass on the pressure). The Krylov space of K⁻¹M is built a block of columns
at a time, M-orthonormal with full reorthogonalization (two classical Gram–Schmidt passes), and the
wanted pairs are the Ritz pairs of the projected operator T = Qᵀ M K⁻¹ M Q, μ = 1/ω².

Why not ARPACK (`scipy.sparse.linalg.eigsh`), which the smaller meshes keep: on the 3-D star's 35 455
unknowns most of the grain's time was ARPACK's 105 single-vector triangular solves with a 34-million-entry
factor, each bound by reading the factor from memory (46 ms). A block of 12 columns reads it once (14 ms a
column), and two halves on the two cores take 10 ms a column (SuperLU's solve releases the GIL): the
block iteration needs about twice the columns (204) and takes 0.6-0.7 times ARPACK's time, eigenvalues
equal to 3e-13 (docs/VALIDATION.md section 17).

Every column of Q is K⁻¹M of a vector, so it satisfies the saddle point's constraint rows (its pressure is
the one its displacement implies) and the M-norm is a norm on the space spanned.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from scipy import sparse

#: Columns per block (measured on the star, twice: 8, 12, 16, 24 took 2.4-2.7, 2.2, 2.3-2.4, 3.3-3.4 s).
BLOCK = 12
#: The Ritz pairs' relative residual ‖K⁻¹M x − μ x‖_M / μ: eigenvalues to about its square (a symmetric
#: pencil), the shapes to about it over the relative gap; the Craig–Bampton reduction's Rayleigh–Ritz on
#: the shapes with the residual vectors recovers the rest.
TOLERANCE = 1e-6
#: The Krylov columns the modes take (measured: 204 for the star's 24, blocks of 12).
COLUMNS_PER_MODE = 9
#: From this many unknowns the block iteration (below it the two were equal: 0.9 s for the circle's 12 456;
#: 0.88 of ARPACK's time at 32 406, 0.6-0.7 at the star's 35 455).
MIN_UNKNOWNS = 20_000


def _m_orthonormal(w: np.ndarray, m: sparse.spmatrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An M-orthonormal basis X of the columns of w, M X, and B = Xᵀ M w (w = X B on M's range); columns
    that M cannot tell from zero (relative to the largest) are dropped."""
    mw = m @ w
    gram = w.T @ mw
    lam, v = np.linalg.eigh((gram + gram.T) / 2)
    keep = lam > 1e-20 * lam.max()
    s = v[:, keep] / np.sqrt(lam[keep])
    return w @ s, mw @ s, (v[:, keep] * np.sqrt(lam[keep])).T


def lowest_modes(
    m: sparse.spmatrix, n_modes: int, solve, *, block: int = BLOCK, tolerance: float = TOLERANCE
) -> tuple[np.ndarray, np.ndarray]:
    """The `n_modes` lowest eigenvalues ω² of (K, M), ascending, and their shapes as columns (not
    normalized), given `solve` (b ↦ K⁻¹ b, for a block of columns at once), which is called from two
    threads at once: SuperLU's (:func:`~modal_model.grain.continuum.factorized`) is safe so (tested bit for
    bit), scipy's dense `lu_solve` is not (OpenBLAS 0.3.30's getrs corrupted the heap).

    Raises RuntimeError where the Krylov space stops growing before the modes converge (a pencil with
    fewer than `n_modes` finite eigenvalues)."""
    n = m.shape[0]
    threads = min(2, os.cpu_count() or 1)
    rng = np.random.default_rng(0)
    with ThreadPoolExecutor(max_workers=threads) as pool:

        def solve_block(b: np.ndarray) -> np.ndarray:
            return np.hstack(list(pool.map(solve, np.array_split(b, threads, axis=1))))

        x, mx, _ = _m_orthonormal(solve_block(m @ rng.standard_normal((n, block))), m)
        # Q in place (stacking copies it at every block: 0.2 GB on the star), sized for the columns the
        # star's modes took, grown by half where a pencil needs more; M Q is not kept (M is cheap to
        # apply: 4 ms a block on the star) but would double the basis' memory
        basis = np.empty((n, min(n, COLUMNS_PER_MODE * n_modes + block)))
        t = np.zeros((0, 0))
        used = 0
        while True:
            if used + x.shape[1] > basis.shape[1]:
                wider = min(n, 3 * basis.shape[1] // 2)
                basis = np.hstack([basis[:, :used], np.empty((n, wider - used))])
            last = x.shape[1]
            basis[:, used : used + last] = x
            used += last
            q = basis[:, :used]
            w = solve_block(mx)
            h = q.T @ (m @ w)
            w -= q @ h
            again = q.T @ (m @ w)  # the second pass: full reorthogonalization
            w -= q @ again
            h += again
            grown = np.zeros((used, used))
            grown[: t.shape[0], : t.shape[0]] = t
            grown[:, -last:] = h
            grown[-last:, :] = h.T
            t = grown
            x, mx, coupling = _m_orthonormal(w, m)
            mu, s = np.linalg.eigh(t)
            mu, s = mu[::-1][:n_modes], s[:, ::-1][:, :n_modes]
            # the Lanczos relation K⁻¹M Q = Q T + X B E_lastᵀ: a Ritz pair's residual is ‖B s_last‖
            residual = np.linalg.norm(coupling @ s[-last:], axis=0) / np.abs(mu)
            if mu.size == n_modes and residual.max() < tolerance:
                return 1.0 / mu, q @ s
            if x.shape[1] == 0 or used + x.shape[1] >= n:
                raise RuntimeError(
                    f"block Lanczos: {used} columns span the operator's range before {n_modes} modes "
                    f"converged (largest residual {residual.max():.1e})"
                )
