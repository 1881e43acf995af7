"""Exact zero-order-hold stepping of a linear state-space model, for any step size, with numpy only.

Shared by the response code (transients, frequency responses), the native FMU builder (which writes the
modal decomposition into C) and the pythonfmu FMU runtime, which carries a copy of this very file under a
name unique to the FMU: FMUs loaded into one process share one interpreter, and scipy loaded inside a
pythonfmu FMU has crashed host processes at interpreter exit (PythonFMU issue 228). So this module imports
numpy and the standard library only, and nothing else of lvtorsion.

Each step advances by the exact discretization of ẋ = A x + B u with u held constant over the step: in the
eigenbasis of A, with the rigid roll's double integrator in closed form (:class:`ZohStepper`, O(n) per
step), or, if the eigenvectors are ill conditioned, by [Φ Γ; 0 I] = exp([A B; 0 0] h) with a numpy-only
matrix exponential (Padé 13 with scaling and squaring). The factors are cached per step size with a
relative tolerance: importers pass steps that differ in the last bits.
"""

from __future__ import annotations

import math

import numpy as np

STEP_TOLERANCE = 1e-12  # relative: steps closer than this share one discretization
CACHE_SIZE = 8

# Padé 13 coefficients and the scaling threshold θ13 (Higham, SIAM J. Matrix Anal. Appl. 26, 2005).
_PADE13 = (
    64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0, 129060195264000.0,
    10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0,
)  # fmt: skip
_THETA13 = 5.371920351148152


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring with the [13/13] Padé approximant (numpy only)."""
    n = a.shape[0]
    norm = np.abs(a).sum(axis=0).max()
    s = max(0, math.ceil(math.log2(norm / _THETA13))) if norm > _THETA13 else 0
    a = a / 2.0**s
    b = _PADE13
    ident = np.eye(n)
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a4 @ a2
    u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * ident)
    v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * ident
    r = np.linalg.solve(v - u, v + u)
    for _ in range(s):
        r = r @ r
    return r


def zoh(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization (Φ, Γ) of (A, B) for the step h > 0."""
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a * h
    block[:n, n:] = b * h
    e = expm(block)
    return e[:n, :n], e[:n, n:]


def _one_of_each_pair(lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which eigenvalues of a real matrix to keep: the real ones and one of each conjugate pair (the modal
    states of a real input are then conjugate too, so the other one adds nothing but its conjugate); and,
    among the kept, which stand for a pair. Keeps all if the spectrum is not exactly conjugate-symmetric."""
    upper, lower = lam.imag > 0, lam.imag < 0
    everything = np.ones(lam.size, dtype=bool)
    if upper.sum() != lower.sum() or not np.array_equal(
        np.sort_complex(lam[upper]), np.sort_complex(lam[lower].conj())
    ):
        return everything, np.zeros(lam.size, dtype=bool)
    keep = ~lower
    return keep, upper[keep]


def _output_scaled(lam: np.ndarray, g: np.ndarray, cv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The modes rescaled (z → z / s_k: g / s_k, cv · s_k) so that a unit error in any modal coordinate
    moves no output by more than its scale, the sum over the modes of each one's resonant peak
    |cv_k| max|g_k| / |Re λ_k|: an integrator's absolute tolerance on these coordinates is one on the
    outputs, whatever realization the model came in (LAPACK's unit eigenvectors of a balanced realization
    and of the physical one gave the same mode coordinates of different sizes, and a reduced model that
    integrated twice as slowly as its full model)."""
    damping = np.maximum(-lam.real, 1e-6 * np.abs(lam))
    influence = np.abs(cv)  # (outputs, modes)
    scale = (influence * (np.abs(g).max(axis=1) / damping)[None, :]).sum(axis=1)
    ratio = np.where(influence > 0, scale[:, None] / np.where(influence > 0, influence, 1.0), np.inf)
    s = ratio.min(axis=0)
    s = np.where(np.isfinite(s) & (s > 0), s, 1.0)
    return g / s[:, None], cv * s[None, :]


def histories(u: np.ndarray) -> tuple[np.ndarray, bool]:
    """Input histories u of shape (N,) or (N, k) as (N, k), and whether there was one (the transients'
    shared convention: one history in, (N, outputs) out; k of them, (N, outputs, k))."""
    u = np.asarray(u, dtype=float)
    return (u[:, None], True) if u.ndim == 1 else (u, False)


class ZohStepper:
    """Exact zero-order-hold stepping of ẋ = A x + B u, y = C x + D u for any step h > 0 (u: m inputs).

    Modal form (the default, O(n) per step): decoupled double integrators (a state that only integrates
    another state which only integrates the input: the rigid roll) are stepped in closed form, and the rest
    of A is diagonalized, A_e = V Λ V⁻¹, so that over a step with u held
    z ← e^{Λh} z + (e^{Λh} − 1) Λ⁻¹ (V⁻¹ B) u, exactly the ZOH discretization in other coordinates; of
    each conjugate pair of modes one is kept (its output weight doubled), which halves the work.
    Dense form (fallback when V is ill conditioned, cond > 1e8, or A has another structure):
    x ← Φ x + Γ u with [Φ Γ; 0 I] = exp([A B; 0 0] h). Both cache the step-size-dependent factors with a
    relative tolerance.
    """

    @staticmethod
    def rigid_pairs(a: np.ndarray) -> list[tuple[int, int]]:
        """(position, velocity) state pairs of decoupled double integrators: a state that only integrates
        another state, which only integrates the input."""
        rows, columns = np.count_nonzero(a, axis=1), np.count_nonzero(a, axis=0)
        rigid = []
        for i in np.flatnonzero((columns == 0) & (rows == 1)):
            j = int(np.flatnonzero(a[i])[0])
            if j != i and rows[j] == 0 and columns[j] == 1:
                rigid.append((int(i), j))
        return rigid

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray):
        self.a, self.b, self.c, self.d = a, b, c, d
        n = a.shape[0]
        rigid = self.rigid_pairs(a)
        self.rigid = rigid
        pairs = np.array([k for pair in rigid for k in pair], dtype=int)
        rest = np.setdiff1d(np.arange(n), pairs)
        self.rest = rest
        self.modal = False
        coupled = a[np.ix_(rest, pairs)].any() if rigid else False
        if rest.size and not coupled:
            lam, v = np.linalg.eig(a[np.ix_(rest, rest)])
            if np.linalg.cond(v) < 1e8:
                self.modal = True
                keep, pair = _one_of_each_pair(lam)
                g = np.linalg.solve(v, b[rest])[keep]  # (modes, inputs); an LU, no explicit inverse
                # y = Re(cv z) over the kept modes: a conjugate pair's two terms are 2 Re of one.
                cv = (c[:, rest] @ v)[:, keep] * np.where(pair, 2.0, 1.0)
                # Complex modes first, then the real ones (the relaxation modes of the prony models), which
                # one history steps in real arithmetic. A real eigenvalue has a real eigenvector (LAPACK's
                # are), so its input and output weights are real: their imaginary parts are round-off of the
                # complex inverse, dropped.
                real = lam[keep].imag == 0
                g[real] = g[real].real
                cv[:, real] = cv[:, real].real
                g, cv = _output_scaled(lam[keep], g, cv)
                order = np.argsort(real, kind="stable")
                self.lam, self.g, self.cv, self.pair = lam[keep][order], g[order], cv[:, order], pair[order]
                self.n_complex = int((~real).sum())
                self.c_rigid = c[:, pairs]  # outputs from the rigid pairs' (position, velocity) states
                self.rigid_rate = np.array([a[i, j] for i, j in rigid])
                self.rigid_gain = b[[j for _, j in rigid]]  # (pairs, inputs)
                # One history (the FMU's case) lives in one real buffer [complex modes as (re, im) pairs,
                # real modes, rigid pairs, u], so that y = C x + D u is a single real product: per-call
                # overhead, not arithmetic, is the cost at these sizes.
                nc, nr, p, m = self.n_complex, self.lam.size - self.n_complex, pairs.size, b.shape[1]
                self._buffer = np.zeros(2 * nc + nr + p + m)
                self._u = self._buffer[2 * nc + nr + p :]
                self._zc = self._buffer[: 2 * nc].view(np.complex128)
                self._zr = self._buffer[2 * nc : 2 * nc + nr]
                self.xr = self._buffer[2 * nc + nr : 2 * nc + nr + p]
                interleaved = np.empty((c.shape[0], 2 * nc))
                interleaved[:, 0::2] = self.cv[:, :nc].real  # Re(cv z) = Re cv Re z - Im cv Im z
                interleaved[:, 1::2] = -self.cv[:, :nc].imag
                self._c_buffer = np.hstack([interleaved, self.cv[:, nc:].real, self.c_rigid, d])
                self._rigid_rates = self.rigid_rate.tolist()
        self._cache: list[tuple[float, tuple]] = []
        self.reset()

    @property
    def modal_output_matrix(self) -> np.ndarray:
        """C of the real modal state vector :meth:`state` (complex modes as (Re, Im) pairs, then the real
        ones, then the rigid pairs' position and velocity): y = this · state + D u (modal form only)."""
        return self._c_buffer[:, : -self._u.size]

    def reset(self) -> None:
        if self.modal:
            self._buffer[:] = 0.0  # in place: the state arrays are views of it
        else:
            self.x = np.zeros(self.a.shape[0])

    def _factors(self, h: float) -> tuple:
        if self._cache and h == self._cache[0][0]:  # the usual case: the step of the last call
            return self._cache[0][1]
        for step, factors in self._cache:
            if abs(h - step) <= STEP_TOLERANCE * step:
                return factors
        if self.modal:
            lh = self.lam * h
            small = np.abs(lh) < 1e-8
            integral = np.where(small, h * (1.0 + 0.5 * lh), np.expm1(lh) / np.where(small, 1.0, self.lam))
            decay, drive, nc = np.exp(lh), integral[:, None] * self.g, self.n_complex
            # All modes (several histories), then the complex and the real ones apart (one history).
            factors = (decay, drive, decay[:nc], drive[:nc], decay[nc:].real.copy(), drive[nc:].real.copy())
        else:
            factors = zoh(self.a, self.b, h)
        self._cache = [(h, factors), *self._cache[: CACHE_SIZE - 1]]
        return factors

    def _step_rigid(self, xr: np.ndarray, gu, h: float) -> None:
        """ẋ_pos = rate x_vel, ẋ_vel = gain u, exactly, in place (xr rows: pos0, vel0, pos1, ...).

        `gu` is gain · u per pair: a list of floats (one history: plain float arithmetic, cheaper than numpy
        on a few numbers) or an array (pairs, histories) for several histories at once.
        """
        if xr.ndim == 1:
            for k, rate in enumerate(self._rigid_rates):
                pos, vel, drive = float(xr[2 * k]), float(xr[2 * k + 1]), gu[k] * h
                xr[2 * k] = pos + rate * h * (vel + 0.5 * drive)
                xr[2 * k + 1] = vel + drive
            return
        drive = gu * h
        xr[0::2] += (self.rigid_rate * h)[:, None] * (xr[1::2] + 0.5 * drive)
        xr[1::2] += drive

    def step(self, u, h: float) -> None:
        """Advance by h with the inputs u (m values; a float for one input) held."""
        if not isinstance(u, np.ndarray):
            u = np.atleast_1d(np.asarray(u, dtype=float))
        if self.modal:
            _, _, decay, drive, decay_real, drive_real = self._factors(h)
            self._zc *= decay
            self._zc += drive @ u
            if self._zr.size:
                self._zr *= decay_real
                self._zr += drive_real @ u
            if self.rigid:
                self._step_rigid(self.xr, (self.rigid_gain @ u).tolist(), h)
        else:
            phi, gamma = self._factors(h)
            self.x = phi @ self.x + gamma @ u

    def outputs(self, u) -> np.ndarray:
        """y = C x + D u at the current state (u: m values; a float for one input)."""
        if self.modal:
            self._u[:] = u
            return self._c_buffer @ self._buffer
        return self.c @ self.x + self.d @ np.atleast_1d(np.asarray(u, dtype=float))

    def simulate(self, u: np.ndarray, h: float, input: int = 0) -> np.ndarray:
        """Outputs y_k = C x_k + D u_k on a uniform grid from rest, for k histories of one input at once.

        Parameters
        ----------
        u : numpy.ndarray
            Inputs, shape (N,) or (N, k): u[i] is held over [t_i, t_i+1).
        h : float
            Step [s].
        input : int
            Which input the histories drive (the others stay zero).

        Returns
        -------
        numpy.ndarray
            Shape (N, n_outputs) or (N, n_outputs, k).
        """
        u2, single = histories(u)
        n_t, k = u2.shape
        y = np.empty((n_t, self.c.shape[0], k))
        d = self.d[:, input]
        if self.modal:
            decay, drive = self._factors(h)[:2]
            drive = drive[:, input]
            gain = self.rigid_gain[:, input, None] if self.rigid else None
            z = np.zeros((self.lam.size, k), dtype=complex)
            xr = np.zeros((2 * len(self.rigid), k))
            for i in range(n_t):
                ui = u2[i]
                y[i] = (self.cv @ z).real + self.c_rigid @ xr + np.outer(d, ui)
                z = decay[:, None] * z + drive[:, None] * ui
                if self.rigid:
                    self._step_rigid(xr, gain * ui, h)
        else:
            phi, gamma = self._factors(h)
            x = np.zeros((self.a.shape[0], k))
            for i in range(n_t):
                y[i] = self.c @ x + np.outer(d, u2[i])
                x = phi @ x + np.outer(gamma[:, input], u2[i])
        return y[:, :, 0] if single else y

    def state(self) -> list[float]:
        """The full internal state as plain floats (exact round trip)."""
        if self.modal:
            return self._buffer[: -self._u.size].tolist()
        return self.x.tolist()

    def set_state(self, values: list[float]) -> None:
        values = np.array(values, dtype=float)
        if self.modal:
            self._buffer[: -self._u.size] = values
        else:
            self.x = values.copy()
