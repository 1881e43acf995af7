"""A study sample's model reduced without its eigendecomposition: rational Krylov by structured solves.

A study builds thousands of models that differ from its nominal model by a few percent. Each sample's
exact reduction needs its eigendecomposition (704 states for the Atlas prony model, 184 for the elastic
one: most of a sample's cost). A global projection basis from the nominal model and a few training
samples was tried first: on the Atlas vehicle (40 stations, 70 lightly damped modes below 600 Hz) a
±25 % shear modulus and ±10 % stiffness scale move the modes out of any subspace much smaller than the
model (peak errors 2e-2 with the nominal's balanced subspace, no reduction left once the training
samples' were added). Each sample is reduced on its own instead, by moment matching:

1. The sample's full modal model is cheap to write down (its undamped modes come from an n × n symmetric
   eigenproblem, 92 for Atlas; only the first-order eigendecomposition is expensive).
2. Its elastic part's resolvent (s I − A_e)⁻¹ B_e at chosen points s_j = i ω_j is one solve of the
   second-order dynamic stiffness each, the Maxwell branches folded in as the complex stiffness
   Σ E_iᵀ E_i sτ_i/(1+sτ_i) (:meth:`modal_model.statespace.modal_pieces.ModalPieces.elastic_resolvent`): the
   branch structure solved, not stored. In component coordinates the propellant's shear modes are condensed
   out exactly (:mod:`modal_model.coupled.condensation`), leaving 40 × 40 solves over the vehicle's stations
   for Atlas instead of 91 × 91 ones in the modal coordinates (the fallback for models without that
   structure).
3. V = an orthonormal basis of those vectors (real and imaginary parts, and s = 0); the sample's reduced
   model is the projection A_r = (WᵀV)⁻¹ Wᵀ A_e V (A_e V from the blocks too), B_r = (WᵀV)⁻¹ Wᵀ B_e,
   C_r = C_e V with W of point 5, with its exact feedthrough D and its rigid roll's exact double
   integrator. Since the columns of V span the resolvent at every s_j, it interpolates the sample's
   transfer function there for every output (input-side moment matching, whatever W).
4. The points: the nominal model's lightly damped resonances in the band that drives the response (a
   sample's move a little; a point near each keeps them), and a log grid over the whole band.
5. The projection is in the elastic part's energy metric (:func:`energy_metric`), in which the model is
   passive, so the reduced model is stable whatever V; one Cholesky factorization certifies it up to
   round-off (:func:`certify_passive`), so that no eigendecomposition is needed to trust it. The error is
   measured, not assumed: a study runs some samples on both routes.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import linalg

from .model import TorsionStateSpace

#: The log grid of interpolation points [Hz], and how lightly damped a nominal pole must be to get its own.
#: BAND_HZ: the resonances that get their own point lie below it (the chug and its first harmonics; the
#: study's check measures whether it was enough). LOG_POINTS: 10 keeps every Atlas law's transfer function
#: within 1.2e-5 of its largest gain up to 200 Hz (24: 2e-8, but bigger models and 16 ms more a
#: README-study sample; 6: 1.2e-4; docs/VALIDATION.md section 8).
BAND_HZ = 300.0
LOG_BAND_HZ = (0.2, 2000.0)
LOG_POINTS = 10
RESONANCE_DAMPING = 0.2
#: The energy growth rate [1/s] a reduced model is certified below (:func:`certify_passive`): the energy of
#: a 2 s chug transient could then grow by 2e-6 at most, far below a study's tolerance.
GROWTH_LIMIT = 1e-6


def interpolation_points(nominal: TorsionStateSpace, band_hz: float = BAND_HZ) -> np.ndarray:
    """The frequencies ω_j [rad/s]: the nominal's oscillatory poles with ζ < 0.2 below `band_hz`, and the log
    grid (module docstring, point 4)."""
    lam = np.linalg.eigvals(np.asarray(nominal.ss.A))
    lam = lam[lam.imag > 0]
    light = lam[(np.abs(lam) < 2 * np.pi * band_hz) & (-lam.real < RESONANCE_DAMPING * np.abs(lam))]
    grid = 2 * np.pi * np.geomspace(*LOG_BAND_HZ, LOG_POINTS)
    return np.unique(np.concatenate([grid, np.abs(light)]))


def energy_metric(pieces, v: np.ndarray) -> np.ndarray:
    """Π V, Π the elastic part's energy: ½ |u̇|² + ½ [u; β]ᵀ [[Ω² + Σ E_iᵀE_i, −Eᵀ], [−E, I]] [u; β] in the
    states x = [Ω u; u̇; β]. Positive definite, and Π A + Aᵀ Π = −2 (damping + the branches' dissipation
    |E_i u − β_i|²/τ_i) ≤ 0, so the projection A_r = (Vᵀ Π V)⁻¹ Vᵀ Π A V is stable for any V: the Galerkin
    projection in the Euclidean product was unstable for one prony sample in ten."""
    first = 1 if pieces.rigid else 0
    u, rate, strains, force = pieces.elastic_parts(v)
    top = (pieces.omega[first:] ** 2)[:, None] * u + force
    return np.vstack([top / pieces.scale[first:, None], rate, *(-strain for strain in strains)])


def certify_passive(gram: np.ndarray, h_r: np.ndarray, rate: float = GROWTH_LIMIT) -> bool:
    """Whether the reduced elastic energy E = ½ xᵀ G x (G = Vᵀ Π V) grows no faster than `rate` [1/s] for
    ẋ = G⁻¹ H x (H = Vᵀ Π A V): dE/dt = ½ xᵀ (H + Hᵀ) x, so E(t) ≤ e^{rate t} E(0) wherever
    rate G − (H + Hᵀ) is positive definite, which one Cholesky factorization decides. In exact arithmetic
    H + Hᵀ = −2 Vᵀ R V ≤ 0 (the dissipation, :func:`energy_metric`): the reduced model is stable and any
    rate > 0 passes; round-off leaves its largest generalized eigenvalue near 1e-12/s on Atlas."""
    try:
        np.linalg.cholesky(rate * gram - (h_r + h_r.T))
    except np.linalg.LinAlgError:
        return False
    return True


def resolvent_columns(pieces, points: np.ndarray) -> list[np.ndarray]:
    """The real columns the basis spans: the elastic resolvent at s = 0 and at s = iω_j (`points`)."""
    n_u = pieces.force.shape[1]
    x = pieces.elastic_resolvent(np.concatenate([[0.0], 1j * np.asarray(points, dtype=float)]))
    x = np.moveaxis(x, 1, 0).reshape(x.shape[1], -1)
    return [x[:, :n_u].real, x[:, n_u:].real, x[:, n_u:].imag]


def orthonormal_basis(columns: list[np.ndarray]) -> np.ndarray:
    """An orthonormal basis of the columns' span: QR with column pivoting, |R_jj| revealing the rank (half
    the cost of an SVD here; the low log points repeat the static vector, so some columns drop)."""
    q, r, _ = linalg.qr(np.hstack(columns), mode="economic", pivoting=True, check_finite=False)
    size = np.abs(np.diag(r))
    return q[:, size > 1e-11 * size[0]]


@dataclasses.dataclass(frozen=True, eq=False)
class Projection:
    """The elastic part projected on V in the energy metric: G = Vᵀ Π V (its Cholesky factor), Vᵀ Π B_e,
    and C_e V; :meth:`reduced` applies G⁻¹ to Vᵀ Π A_e V for any model of the same metric."""

    v: np.ndarray
    w: np.ndarray
    lower: np.ndarray
    b: np.ndarray
    c: np.ndarray

    @classmethod
    def of(cls, pieces, v: np.ndarray) -> Projection:
        w = energy_metric(pieces, v)
        lower = np.linalg.cholesky(0.5 * (w.T @ v + v.T @ w))  # Vᵀ Π V, positive definite
        elastic = elastic_states(pieces)
        b = linalg.cho_solve((lower, True), w.T @ pieces.input_matrix()[elastic], check_finite=False)
        return cls(v, w, lower, b, pieces.c[:, elastic] @ v)

    def h(self, pieces) -> np.ndarray:
        """Vᵀ Π A_e V of `pieces` (a model with the same energy metric: the same modes and branches)."""
        return self.w.T @ pieces.elastic_times(self.v)

    def reduced(self, h: np.ndarray) -> np.ndarray:
        return linalg.cho_solve((self.lower, True), h, check_finite=False)

    def gram(self) -> np.ndarray:
        return self.lower @ self.lower.T


def elastic_states(pieces) -> np.ndarray:
    """The indices of the elastic states (all but the rigid roll's pair)."""
    n = pieces.scale.size
    rigid = [0, n] if pieces.rigid else []
    return np.setdiff1d(np.arange(pieces.input_matrix().shape[0]), rigid)


def with_elastic_part(
    full: TorsionStateSpace,
    projection: Projection,
    a_r: np.ndarray,
    record: dict,
    c: np.ndarray | None = None,
):
    """`full` with its elastic part replaced by the projected one (the rigid roll's exact double integrator
    and the feedthrough kept); `c`: the whole output matrix if not the projection's (a model whose C
    depends on a parameter)."""
    import control

    pieces = full.modal
    b, d = pieces.input_matrix(), pieces.d
    n = pieces.scale.size
    rigid = [0, n] if pieces.rigid else []
    k, r = len(rigid), a_r.shape[0]
    a_new = np.zeros((k + r, k + r))
    if k:
        a_new[0, 1] = pieces.scale[0]  # the rigid roll's exact double integrator (its scale is 1)
    a_new[k:, k:] = a_r
    names = list(full.state_units)
    state_units = {names[i]: full.state_units[names[i]] for i in rigid} | {
        f"krylov{j}": "kg^0.5·m·rad/s" for j in range(r)
    }
    ss = control.ss(
        a_new,
        np.vstack([b[rigid], projection.b]),
        np.hstack([pieces.c[:, rigid], projection.c]) if c is None else c,
        d,
        inputs=list(full.input_units),
        outputs=list(full.output_units),
        states=list(state_units),
    )
    return dataclasses.replace(
        full,
        system=ss,
        state_units=state_units,
        settings=full.settings | {"reduction": record | {"states": k + r, "full_states": b.shape[0]}},
        coordinates=None,
        modal=None,
    )


def krylov_reduce(full: TorsionStateSpace, points: np.ndarray) -> TorsionStateSpace:
    """The sample's reduced model (module docstring, points 2, 3 and 5).

    `full`: the sample's full modal model (:func:`modal_model.statespace.model.to_statespace`, whose modal
    blocks give the structured solves); `points`: ω_j [rad/s]. Stable by construction (the energy metric)
    up to round-off, which its record's certificate checks without an eigendecomposition (``passive``:
    its energy grows no faster than :data:`GROWTH_LIMIT`, :func:`certify_passive`); a study's runner falls
    back to the full model where it does not hold."""
    pieces = full.modal  # the blocks only: the full model's first-order matrix is never built
    projection = Projection.of(pieces, orthonormal_basis(resolvent_columns(pieces, points)))
    h_r = projection.h(pieces)
    record = {
        "method": "rational Krylov (structured solves)",
        "points": int(points.size),
        "passive": certify_passive(projection.gram(), h_r),
    }
    return with_elastic_part(full, projection, projection.reduced(h_r), record)
