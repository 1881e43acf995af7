"""Compact models with a certified error: balanced reduction of the elastic part, the rigid roll exact.

A full torsion model has hundreds of states (704 for the Atlas prony model) with poles up to 1e5 rad/s,
far more than its input-output information: a stiff ODE for any Model Exchange host and a slow model per
study sample. Balanced reduction keeps the states that are both well reached by the inputs and well seen
by the outputs, with an H∞ error bound.

1. **Split.** The rigid roll (a double integrator: ω = 0, undamped) has infinite Gramians; it is taken
   out exactly (the inertia-relief split of ``rigid_roll="exclude"``) and added back unchanged, so the
   reduced model's 1/(J s²) part is the full model's, to the bit.
2. **A well-scaled realization.** The elastic part in its real modal form (each complex mode a 2×2 block
   [[a, −b], [b, a]], each real relaxation mode a scalar; from the exact stepper's eigendecomposition,
   :class:`modal_model.statespace.zoh.ZohStepper`), every output row divided by that output's peak gain over a
   dense frequency grid. In modal form the Lyapunov equations decouple mode by mode (Λ P + P Λᴴ + G Gᴴ = 0
   gives P_ij = −g_i g_jᴴ / (λ_i + λ̄_j)), so SLICOT's Hammarling solver on this already quasi-triangular A
   loses nothing to a Schur reduction of an ill-scaled matrix: the 704-state Gramians keep their small
   singular values. The output scaling makes every channel weigh alike: the Hankel singular values and the
   bound are then relative to each output's own peak gain.
3. **Balanced reduction** with slycot (SLICOT AB09AD for truncation, the default, which keeps the full
   model's feedthrough D; AB09ND for singular perturbation, which matches the DC gain exactly but gives
   every output, angles and rates too, a small direct feedthrough); the Hankel singular values σ_k come
   with the reduced model. SLICOT because it is the control
   community's reference implementation of these routines, maintained, and behind python-control, which
   the project already uses; it is checked against an independent square-root implementation on scipy's
   Lyapunov solvers in the tests.
4. **A certified error.** The a-priori bound 2 Σ_{k>r} σ_k (relative, by the scaling) holds for every
   channel; the error actually reached is measured per output on a dense grid against the full model's
   modal frequency response (exact, O(n) per frequency), relative to the output's peak gain. With a
   tolerance, the order is the smallest whose measured error is at most the tolerance on every output
   (bisection between one state and the order the bound guarantees).
5. **A band.** Modes far above any input are not dynamics a simulation needs, but kept as states they
   set a Model Exchange integrator's pace (the elastic Atlas model keeps vehicle modes to 2.3e4 rad/s).
   With a bandwidth ω_b (by default :data:`BANDWIDTH_FACTOR` times the larger of the chug's frequency and
   the sweep's top, :func:`auto_bandwidth`), the elastic modes above ω_b that cost the band least leave
   before the balanced reduction, fastest first, while their cost inside the band adds up to at most
   :data:`RESIDUAL_SHARE` of the tolerance. As the method says: ``truncate`` drops them (the feedthrough
   stays the physical one: no algebraic loop with a controller that feeds through; their DC contribution
   is within the budget, measured), ``matchdc`` residualizes them statically (their DC contribution
   −C_f A_f⁻¹ B_f joins the feedthrough: every DC gain exact, angles and rates gain a direct term). The
   order is then chosen on the error inside the band (DC to ω_b) against the full model; the error above
   it is measured and recorded, not bounded (the fast modes' dynamics, by design).
"""

from __future__ import annotations

import collections
import dataclasses
import hashlib
import json
import numbers
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # python-control (and through it matplotlib) loads where a model is first used
    import control

from ..errors import InputError, require
from ..units import parse_quantity, quantity_in

#: The default tolerance: every output within 1e-6 of its peak gain.
DEFAULT_TOLERANCE = 1e-6
#: Method name -> (what it is, the SLICOT routine behind it).
METHODS = {
    "matchdc": ("singular perturbation (DC gain matched)", "AB09ND"),
    "truncate": ("balanced truncation", "AB09AD"),
}
#: Points of the error-measuring grid, log-spaced over the poles' span (plus each pole's own frequency).
GRID_POINTS = 1500
#: The automatic bandwidth: this times the larger of the chug's frequency and the sweep's top.
BANDWIDTH_FACTOR = 10.0
#: The sweep's top (the comparison's default sweep band, :func:`response.sweep.sweep_band`, takes these
#: too): this times the sixth lightly damped elastic system frequency (ζ below :data:`LIGHTLY_DAMPED`: a
#: resonance the chug can tune to; a nearly critically damped Prony pole is a relaxation).
SWEEP_TOP = 1.15
SWEEP_MODES = 6
LIGHTLY_DAMPED = 0.3
#: The share of the tolerance the modes taken out above the band may spend inside it (the rest: the
#: balanced truncation's).
RESIDUAL_SHARE = 0.5


def read_bandwidth(value: object, field: str) -> float | str | None:
    """A bandwidth as a case file, the command line or a script gives it: "auto", "none" (None), or a
    frequency with units (``"500 Hz"``, ``"3000 rad/s"``, a pint quantity), returned in rad/s; a bare
    number string is refused (Hz or rad/s?)."""
    if isinstance(value, str) and value.strip().lower() in ("auto", "none"):
        return None if value.strip().lower() == "none" else "auto"
    if hasattr(value, "units"):
        return quantity_in(value, "rad/s", field)
    return parse_quantity(value, "rad/s", field)


@dataclass(frozen=True)
class Reduction:
    """How to reduce a model: to a tolerance (relative, every output) or to a number of states, or not.

    Attributes
    ----------
    tolerance : float or None
        In (0, 1): the smallest order whose measured error is at most this on every output.
    states : int or None
        A fixed number of states (the rigid roll's two included), in place of the default tolerance;
        refused with any other.
    method : {"truncate", "matchdc"}
        Balanced truncation (the default: the full model's feedthrough D is kept exactly, zero where the
        physics has none) or singular perturbation (DC gain exact, but every output, angles and rates too,
        gets a small direct feedthrough from the residualized fast states: an algebraic loop with any
        controller that feeds through).
    bandwidth : float, str, "auto" or None
        [rad/s], or with units (``"500 Hz"``, ``"3000 rad/s"``; "none" is None): modes above it that cost
        the band little leave the model (dropped by ``truncate``, residualized statically by ``matchdc``)
        and the error is measured up to it (module docstring, 5); "auto": :func:`auto_bandwidth`; None:
        the whole response, every mode a candidate.
    """

    tolerance: float | None = DEFAULT_TOLERANCE
    states: int | None = None
    method: str = "truncate"
    bandwidth: float | str | None = "auto"

    def __post_init__(self) -> None:
        b = self.bandwidth
        if isinstance(b, str) or hasattr(b, "units"):
            object.__setattr__(self, "bandwidth", read_bandwidth(b, "reduction.bandwidth"))
        elif b is not None and (
            isinstance(b, bool) or not isinstance(b, numbers.Real) or not (np.isfinite(b) and b > 0)
        ):
            raise InputError("reduction.bandwidth", f'must be a frequency > 0, "auto" or "none"; got {b!r}')
        if self.states is not None and self.tolerance == DEFAULT_TOLERANCE:
            object.__setattr__(self, "tolerance", None)  # ``Reduction(states=40)``: the states replace it
        if self.tolerance is not None and self.states is not None:
            raise InputError("reduction", "give a tolerance or a number of states, not both")
        if self.tolerance is not None:
            t = self.tolerance
            if isinstance(t, bool) or not isinstance(t, int | float) or not (0.0 < t < 1.0):
                raise InputError("reduction.tolerance", f"must lie in (0, 1), e.g. 1e-6; got {t!r}")
        if self.states is not None:
            n = self.states
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise InputError("reduction.states", f"must be an integer >= 1; got {n!r}")
        if self.method not in METHODS:
            raise InputError("reduction.method", f"must be one of {', '.join(METHODS)}; got {self.method!r}")

    @property
    def active(self) -> bool:
        return self.tolerance is not None or self.states is not None

    def describe(self) -> dict:
        if not self.active:
            return {"reduction": "none"}
        out = {"method": self.method}
        band = {"bandwidth_rad_s": "none" if self.bandwidth is None else self.bandwidth}
        return (
            out
            | ({"tolerance": self.tolerance} if self.tolerance is not None else {"states": self.states})
            | band
        )


def auto_bandwidth(poles: np.ndarray, chug_hz: float | None = None) -> float:
    """ω_b [rad/s]: :data:`BANDWIDTH_FACTOR` times the larger of the chug's frequency (if given) and the
    sweep's top, :data:`SWEEP_TOP` times the :data:`SWEEP_MODES`-th lightly damped elastic system
    frequency among `poles` (the oscillatory ones with ζ < :data:`LIGHTLY_DAMPED`, else the fastest)."""
    lam = np.asarray(poles)
    lam = lam[(lam.imag > 0) & (np.abs(lam) > 0)]
    light = np.sort(np.abs(lam[-lam.real < LIGHTLY_DAMPED * np.abs(lam)]))
    top = SWEEP_TOP * (light[min(SWEEP_MODES, light.size) - 1] if light.size else np.abs(lam).max())
    return float(BANDWIDTH_FACTOR * max(top, 0.0 if chug_hz is None else 2.0 * np.pi * chug_hz))


#: No reduction: the full model.
NONE = Reduction(tolerance=None)


@dataclass(frozen=True, eq=False)
class ModalRealization:
    """The elastic part of a model in real modal form, and its rigid pairs (result object).

    Attributes
    ----------
    a, b, c, d : numpy.ndarray
        The elastic part (block-diagonal a) and the full model's feedthrough.
    poles : numpy.ndarray
        Its eigenvalues, one of each conjugate pair.
    rigid_states : numpy.ndarray
        Indices of the full model's rigid-pair states (position, velocity, ...), in order.
    n_complex : int
        The complex modes (the first 2 n_complex states, a 2×2 block each; the rest real modes).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    poles: np.ndarray
    rigid_states: np.ndarray
    n_complex: int = 0

    def response(self, omega: np.ndarray) -> np.ndarray:
        """H(iω) of the elastic part, (frequencies, outputs, inputs), O(n) per frequency."""
        return _modal_response(self.a, self.b, self.c, self.d, omega)


def modal_realization(model) -> ModalRealization:
    """The elastic part of `model` (a TorsionStateSpace) in real modal form (module docstring, step 2).

    Raises
    ------
    InputError
        If the model has no diagonalizable elastic part or it is not asymptotically stable (an undamped
        model: balanced reduction needs finite Gramians).
    """
    stepper = model.stepper()
    if not stepper.modal:
        raise InputError("reduction", "the model has no modal form (ill-conditioned eigenvectors)")
    lam = stepper.lam
    if np.any(lam.real >= -1e-9 * np.maximum(np.abs(lam), 1.0)):
        raise InputError(
            "reduction",
            "balanced reduction needs a damped model (every elastic pole in the left half-plane); this "
            "one is undamped: use no reduction",
        )
    n_c = stepper.n_complex
    size = 2 * n_c + (lam.size - n_c)
    a = np.zeros((size, size))
    b = np.zeros((size, stepper.g.shape[1]))
    c = np.zeros((stepper.cv.shape[0], size))
    for k in range(
        n_c
    ):  # z = p + i q: ṗ = a p − b q + Re(g) u, q̇ = b p + a q + Im(g) u, y = Re cv p − Im cv q
        i = 2 * k
        a[i : i + 2, i : i + 2] = [[lam[k].real, -lam[k].imag], [lam[k].imag, lam[k].real]]
        b[i], b[i + 1] = stepper.g[k].real, stepper.g[k].imag
        c[:, i], c[:, i + 1] = stepper.cv[:, k].real, -stepper.cv[:, k].imag
    for k in range(n_c, lam.size):
        i = 2 * n_c + (k - n_c)
        a[i, i], b[i], c[:, i] = lam[k].real, stepper.g[k].real, stepper.cv[:, k].real
    rigid = np.array([s for pair in stepper.rigid for s in pair], dtype=int)
    return ModalRealization(a, b, c, np.asarray(stepper.d, dtype=float), lam, rigid, n_c)


def _modal_response(a, b, c, d, omega: np.ndarray) -> np.ndarray:
    """H(iω) = C (iω − A)⁻¹ B + D for any small dense A, through its eigendecomposition."""
    lam, v = np.linalg.eig(a)
    g = np.linalg.solve(v, b)
    cv = c @ v
    s = 1j * np.asarray(omega, dtype=float)
    resolvent = 1.0 / (s[:, None] - lam[None, :])  # (frequencies, modes)
    return np.einsum("ok,fk,ki->foi", cv, resolvent, g) + d[None]


def frequency_grid(poles: np.ndarray) -> np.ndarray:
    """Frequencies [rad/s] for measuring errors: DC, log-spaced from a tenth of the slowest to twice the
    fastest pole magnitude, and every pole's own frequency (where resonant errors peak)."""
    magnitude = np.abs(poles)
    low, high = 0.1 * magnitude.min(), 2.0 * magnitude.max()
    peaks = np.abs(poles.imag[poles.imag > 0])
    return np.unique(np.concatenate([[0.0], np.geomspace(low, high, GRID_POINTS), peaks]))


@dataclass(frozen=True, eq=False)
class Reduced:
    """A balanced reduction of an elastic part (result object).

    Attributes
    ----------
    system : control.StateSpace
        The reduced elastic part, unscaled.
    order : int
    hankel : numpy.ndarray
        Hankel singular values of the output-scaled elastic part (SLICOT's), relative to each output's peak.
    bound : float
        The a-priori bound 2 Σ_{k>order} σ_k, relative.
    errors : numpy.ndarray
        Measured error per output, relative to its peak gain (inside the band where there is one).
    bandwidth : float or None
        [rad/s]; None: the whole response.
    removed : int
        States of modes above the band taken out before the balanced reduction (:func:`band_limited`).
    errors_above : numpy.ndarray or None
        Measured error per output above the band (up to twice the fastest pole), relative to the same peak.
    """

    system: control.StateSpace
    order: int
    hankel: np.ndarray
    bound: float
    errors: np.ndarray
    bandwidth: float | None = None
    removed: int = 0
    errors_above: np.ndarray | None = None


def modal_gramians(realization: ModalRealization, output_scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The controllability and observability Gramians P, Q of the (output-scaled) real modal realization,
    in closed form: in the complex modal basis Λ P + P Λᴴ + G Gᴴ = 0 decouples into
    P_ij = −g_i g_jᴴ / (λ_i + λ̄_j) (likewise Q), O(n²) and as accurate as the eigendecomposition; then
    transformed to the real basis (z = p + i q per conjugate pair)."""
    a, b, c = realization.a, realization.b, realization.c * output_scale[:, None]
    n = a.shape[0]
    # The real basis's 2×2 blocks [[α, −β], [β, α]] and scalars back to complex modes: x = M ξ with
    # ξ = (z, z̄) per pair: p = (z + z̄)/2, q = (z − z̄)/(2i).
    lam = np.empty(n, dtype=complex)
    m_inv = np.zeros((n, n), dtype=complex)  # ξ = M⁻¹ x
    i = 0
    while i < n:
        if i + 1 < n and a[i, i + 1] != 0.0:
            lam[i], lam[i + 1] = complex(a[i, i], a[i + 1, i]), complex(a[i, i], -a[i + 1, i])
            m_inv[i : i + 2, i : i + 2] = [[1.0, 1j], [1.0, -1j]]
            i += 2
        else:
            lam[i], m_inv[i, i] = a[i, i], 1.0
            i += 1
    m = np.linalg.inv(m_inv)  # block diagonal, 2×2 inverses: exact to rounding
    g, cz = m_inv @ b, c @ m
    p = -(g @ g.conj().T) / (lam[:, None] + lam.conj()[None, :])
    q = -(cz.conj().T @ cz) / (lam.conj()[:, None] + lam[None, :])
    p_real, q_real = m @ p @ m.conj().T, m_inv.conj().T @ q @ m_inv
    return 0.5 * (p_real + p_real.T).real, 0.5 * (q_real + q_real.T).real


def _factor(gramian: np.ndarray) -> np.ndarray:
    """L with L Lᵀ = the (positive semidefinite) Gramian, from its eigendecomposition (a Cholesky
    factorization fails on the round-off-negative eigenvalues of the nearly singular part)."""
    s, u = np.linalg.eigh(gramian)
    return u * np.sqrt(np.clip(s, 0.0, None))[None, :]


def square_root_truncation(a, b, c, p, q) -> callable:
    """The square-root balanced truncation of (A, B, C) with Gramians P, Q: a function of the order r
    giving (A_r, B_r, C_r), and the Hankel singular values."""
    lp, lq = _factor(p), _factor(q)
    z, sigma, yt = np.linalg.svd(lq.T @ lp)
    y = yt.T

    def truncate(r: int):
        scale = 1.0 / np.sqrt(sigma[:r])
        t = lp @ y[:, :r] * scale[None, :]
        w = lq @ z[:, :r] * scale[None, :]
        return w.T @ a @ t, w.T @ b, c @ t

    return truncate, sigma


def _slicot(scaled: control.StateSpace, order: int, method: str) -> tuple[control.StateSpace, np.ndarray]:
    """SLICOT's square-root reduction to `order` and the Hankel singular values it computed: AB09AD's
    balancing square-root truncation, AB09ND's balancing-free singular perturbation. (AB09AD's
    balancing-free variant, JOB = 'N', writes past its integer workspace through slycot 0.7, seen under
    valgrind and as heap corruption at exit: not used.)"""
    import control
    from slycot import ab09ad, ab09nd

    a, b, c, d = (np.asarray(x, dtype=float) for x in (scaled.A, scaled.B, scaled.C, scaled.D))
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    if method == "matchdc":
        nr, ar, br, cr, dr, _, hankel = ab09nd("C", "N", "N", n, m, p, a, b, c, d, nr=order)
    else:
        nr, ar, br, cr, hankel = ab09ad("C", "B", "N", n, m, p, a, b, c, nr=order)
        dr = d
    return control.ss(ar[:nr, :nr], br[:nr], cr[:, :nr], dr), np.asarray(hankel, dtype=float)


def reduce_elastic(realization: ModalRealization, reduction: Reduction, *, states_offset: int = 0) -> Reduced:
    """Balanced reduction of `realization`'s elastic part as `reduction` asks (module docstring, 2-4).

    The order for a tolerance is searched (bisection) on the square-root balanced truncation of the
    closed-form modal Gramians (:func:`modal_gramians`), milliseconds per candidate; SLICOT then builds
    the model at that order, whose measured error is checked and the order raised until it meets the
    tolerance. `states_offset`: states the model keeps besides the elastic part (the rigid roll's), which
    ``reduction.states`` counts.
    """
    import control

    bandwidth = reduction.bandwidth
    if bandwidth == "auto":  # the realization alone: the sweep's top
        bandwidth = auto_bandwidth(realization.poles)
    grid = frequency_grid(realization.poles)
    inside = grid <= bandwidth if bandwidth is not None else np.ones(grid.size, dtype=bool)
    omega, above = grid[inside], grid[~inside]
    full = realization.response(omega)  # (frequencies, outputs, inputs)
    full_above = realization.response(above) if above.size else None
    peak = np.abs(full).max(axis=(0, 2))
    peak = np.where(peak > 0.0, peak, 1.0)  # an output the elastic part does not drive stays unscaled
    scale = 1.0 / peak
    removed = 0
    if bandwidth is not None:
        budget = RESIDUAL_SHARE * (reduction.tolerance or DEFAULT_TOLERANCE)
        kept = band_limited(realization, bandwidth, scale, budget, static=reduction.method == "matchdc")
        removed = realization.a.shape[0] - kept.a.shape[0]
        realization = kept
    target = full * scale[None, :, None]
    n = realization.a.shape[0]
    scaled = control.ss(
        realization.a, realization.b, realization.c * scale[:, None], realization.d * scale[:, None]
    )

    def measured(system, where=omega, reference=target) -> np.ndarray:
        arrays = (np.asarray(x, dtype=float) for x in (system.A, system.B, system.C, system.D))
        return np.abs(_modal_response(*arrays, where) - reference).max(axis=(0, 2))

    if reduction.states is not None:
        r = reduction.states - states_offset
        if not 1 <= r <= n:
            raise InputError(
                "reduction.states",
                f"must lie between {1 + states_offset} and the full model's {n + states_offset} states; "
                f"got {reduction.states}",
            )
    else:
        truncate, sigma = square_root_truncation(
            realization.a, realization.b, scaled.C, *modal_gramians(realization, scale)
        )
        tolerance = reduction.tolerance
        tail = 2.0 * np.concatenate([np.cumsum(sigma[::-1])[::-1], [0.0]])  # tail[r] = 2 Σ_{k>=r} σ_k
        lo, hi = 1, int(np.flatnonzero(tail <= tolerance)[0]) if np.any(tail[1:] <= tolerance) else n
        hi = max(1, min(hi, n))
        while lo < hi:
            mid = (lo + hi) // 2
            ar, br, cr = truncate(mid)
            if measured(control.ss(ar, br, cr, scaled.D)).max() <= tolerance:
                hi = mid
            else:
                lo = mid + 1
        r = hi
    while True:
        if r >= n:
            reduced, hankel, errors, r = scaled, None, np.zeros(scaled.noutputs), n
            break
        reduced, hankel = _slicot(scaled, r, reduction.method)
        errors = measured(reduced)
        if reduction.states is not None or errors.max() <= reduction.tolerance:
            break
        r += 1
    if hankel is None:
        hankel = np.asarray(control.hsvd(scaled)).real
    system = control.ss(
        reduced.A, reduced.B, np.asarray(reduced.C) * peak[:, None], np.asarray(reduced.D) * peak[:, None]
    )
    errors_above = (
        measured(reduced, above, full_above * scale[None, :, None]) if full_above is not None else None
    )
    return Reduced(system, r, hankel, float(2.0 * hankel[r:].sum()), errors, bandwidth, removed, errors_above)


def band_limited(
    realization: ModalRealization, bandwidth: float, scale: np.ndarray, budget: float, *, static: bool = True
) -> ModalRealization:
    """`realization` without the modes above `bandwidth` [rad/s] that cost the band least (module
    docstring, 5); the slowest mode always stays. With `static`, each is replaced by its DC contribution
    −C_k A_k⁻¹ B_k in the feedthrough (DC exact) and costs its error at the band's top |H_k(iω_b) −
    H_k(0)|; without, it is dropped and costs max(|H_k(iω_b)|, |H_k(0)|) (the feedthrough unchanged). For a
    mode above the band these are the largest inside it. Scaled by `scale` (relative to each output's
    peak), the fastest modes go first while the costs add up to at most `budget`."""
    a, b, c = realization.a, realization.b, realization.c * scale[:, None]
    n_c = realization.n_complex
    blocks = [[2 * k, 2 * k + 1] if k < n_c else [n_c + k] for k in range(realization.poles.size)]
    cost = np.full(len(blocks), np.inf)
    for k, states in enumerate(blocks):
        if abs(realization.poles[k]) <= bandwidth:
            continue
        ak, bk, ck = a[np.ix_(states, states)], b[states], c[:, states]
        dynamic = ck @ np.linalg.solve(1j * bandwidth * np.eye(len(states)) - ak, bk)
        dc = -ck @ np.linalg.solve(ak, bk)
        worst = np.abs(dynamic - dc) if static else np.maximum(np.abs(dynamic), np.abs(dc))
        cost[k] = float(worst.max())
    fast = np.zeros(a.shape[0], dtype=bool)
    spent = 0.0
    for k in np.argsort(-np.abs(realization.poles))[:-1]:  # the slowest mode always stays
        if not np.isfinite(cost[k]) or spent + cost[k] > budget:
            break
        spent += cost[k]
        fast[blocks[k]] = True
    slow = ~fast
    d = realization.d
    if static and fast.any():
        d = d - realization.c[:, fast] @ np.linalg.solve(a[np.ix_(fast, fast)], b[fast])
    keep = np.array([not fast[states[0]] for states in blocks], dtype=bool)
    return ModalRealization(
        a[np.ix_(slow, slow)], b[slow], realization.c[:, slow], d, realization.poles[keep],
        realization.rigid_states, int(keep[:n_c].sum()),
    )  # fmt: skip


#: The last reductions, per process, by the content of the full model (its matrices, names and settings)
#: and the request: a command that builds the same model again (compare's verification, a test suite, a
#: script) reduces it once. The models are immutable, so sharing them is safe.
_REDUCED: collections.OrderedDict[str, object] = collections.OrderedDict()
_REDUCED_SIZE = 16


def _model_digest(model, reduction: Reduction) -> str:
    digest = hashlib.blake2b(digest_size=20)
    for matrix in (model.ss.A, model.ss.B, model.ss.C, model.ss.D):
        digest.update(np.ascontiguousarray(matrix, dtype=float).tobytes())
    identity = [model.case, model.attach_station, list(model.state_units), list(model.output_units),
                list(model.input_units), model.settings, repr(reduction)]  # fmt: skip
    digest.update(json.dumps(identity, sort_keys=True, default=str).encode())
    return digest.hexdigest()


def reduce_model(model, reduction: Reduction, chug_hz: float | None = None):
    """The reduced TorsionStateSpace of `model` (full, modal) as `reduction` asks; `model` itself when
    `reduction` is :data:`NONE`. The rigid roll is kept exactly; settings["reduction"] records the method,
    the order, the bound and the measured error per output, the band's too. An automatic bandwidth is the
    chug's (`chug_hz`, if given) and the model's sweep top's (:func:`auto_bandwidth`). Cached by content
    (:data:`_REDUCED`).

    Parameters
    ----------
    model : TorsionStateSpace
        A full model (:func:`modal_model.models.full_torsion_model`).
    reduction : Reduction
    chug_hz : float, optional
        [Hz]; the automatic bandwidth covers it.

    Returns
    -------
    TorsionStateSpace
    """
    require(reduction, Reduction, "reduction", "a Reduction")
    if not reduction.active:
        return model
    key = _model_digest(model, reduction) + f"{chug_hz!r}"
    if key in _REDUCED:
        _REDUCED.move_to_end(key)
        return _REDUCED[key]
    reduced = _reduce(model, reduction, chug_hz)
    _REDUCED[key] = reduced
    while len(_REDUCED) > _REDUCED_SIZE:
        _REDUCED.popitem(last=False)
    return reduced


def _reduce(model, reduction: Reduction, chug_hz: float | None):
    import control

    realization = modal_realization(model)
    if reduction.bandwidth == "auto":
        reduction = dataclasses.replace(reduction, bandwidth=auto_bandwidth(realization.poles, chug_hz))
    rigid = realization.rigid_states
    result = reduce_elastic(realization, reduction, states_offset=rigid.size)
    a_full, b_full, c_full = (np.asarray(x, dtype=float) for x in (model.ss.A, model.ss.B, model.ss.C))
    r = result.order
    e = result.system
    n = rigid.size + r
    a = np.zeros((n, n))
    a[: rigid.size, : rigid.size] = a_full[np.ix_(rigid, rigid)]
    a[rigid.size :, rigid.size :] = np.asarray(e.A)
    b = np.vstack([b_full[rigid], np.asarray(e.B)])
    c = np.hstack([c_full[:, rigid], np.asarray(e.C)])
    d = np.asarray(e.D)
    names = list(model.state_units)
    state_units = {names[i]: model.state_units[names[i]] for i in rigid} | {
        f"balanced{k}": "kg^0.5·m·rad/s" for k in range(r)
    }
    ss = control.ss(
        a,
        b,
        c,
        d,
        inputs=list(model.input_units),
        outputs=list(model.output_units),
        states=list(state_units),
        name=model.ss.name,
    )
    description, routine = METHODS[reduction.method]
    record = {
        "method": f"{description}, SLICOT {routine} (slycot)",
        **({"tolerance": reduction.tolerance} if reduction.tolerance is not None else {}),
        "full_states": model.nstates,
        "states": n,
        "bound_relative": result.bound,
        "hankel_singular_values_kept": int(r),
        "measured_error_relative": {
            name: float(x) for name, x in zip(model.output_units, result.errors, strict=True)
        },
        "max_measured_error_relative": float(result.errors.max()),
    }
    if result.bandwidth is not None:
        record |= {
            "bandwidth_rad_s": result.bandwidth,
            "bandwidth_hz": result.bandwidth / (2.0 * np.pi),
            "states_removed_above_band": result.removed,
            "removed_how": "residualized statically (DC kept)"
            if reduction.method == "matchdc"
            else "dropped",
            "error_inside_band": "measured_error_relative (DC to the bandwidth, against the full model)",
            "bound_covers": "the balanced truncation of the modes inside the band only",
            "max_measured_error_above_band_relative": (
                None if result.errors_above is None else float(result.errors_above.max())
            ),
        }
    else:
        record["bandwidth_rad_s"] = "none (the whole response)"
    return dataclasses.replace(
        model,
        system=ss,
        state_units=state_units,
        settings=model.settings | {"reduction": record},
        coordinates=None,
        modal=None,
    )
