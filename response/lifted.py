"""Exact zero-order-hold transients of small models from rest, the recursion lifted to blocks of steps (a
study's reduced route; equal to :class:`modal_model.statespace.zoh.ZohStepper` to 1e-12, tested).

The ZOH recursion x_{k+1} = Φ x_k + Γ u_k, y_k = C x_k + D u_k, with Φ = e^{Ah} and Γ = ∫₀ʰ e^{As} ds B from
one matrix exponential of the augmented h [[A, B], [0, 0]] (exact for any A, the rigid roll's double
integrator included). Over blocks of L steps, the state at each block's start,

    X_{q+1} = Φ^L X_q + Σ_{j<L} Φ^{L−1−j} Γ u_{qL+j},

is the only sequential part (125 products of an n-vector for a 4000-step history), and within the blocks

    y_{qL+i} = C Φ^i X_q + Σ_{j<i} C Φ^{i−1−j} Γ u_{qL+j} + D u_{qL+i}

is two matrix products over all blocks at once: with the rows C Φ^i (i < L) and the block's Toeplitz matrix
of Markov parameters C Φ^m Γ, both made by doubling (log₂ L products). No eigendecomposition, so no modal
conditioning to check either. On the four nominal Atlas reduced models (44 to 86 states) it took 4.1 ms
against 13.7 ms for the modal transient with its eigendecomposition (:mod:`response.transient`; one run
repeated three times), and agrees with it to 1e-13 (docs/VALIDATION.md section 8). Its cost grows as
n² L + n³ log L with the states: the full models' exact route (704 states for prony) keeps the modal
transient.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from modal_model.statespace.zoh import histories

#: Steps per block: the sequential recursion takes N / L steps, the products grow with L (on the nominal
#: Atlas reduced models, one run: 32 took 4.2 ms for the four laws, 16 4.4 ms, 64 5.3 ms, 128 9.5 ms).
BLOCK = 32


class LiftedTransient:
    """A state-space model's lifted ZOH recursion (module docstring), built for each step and input the
    first time they are asked for; :meth:`simulate` starts from rest every call, so it is reusable."""

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray):
        self.a, self.b, self.c, self.d = (np.asarray(x, dtype=float) for x in (a, b, c, d))
        self._lifted: dict[tuple[float, int], tuple[np.ndarray, ...]] = {}

    def _blocks(self, h: float, input: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(Φ^L, the rows Φ^{L−1−j} Γ reversed as Φ^m Γ, the rows C Φ^i stacked (L outputs × n), the
        Toeplitz matrix (L outputs × L) with D on its diagonal)."""
        key = (float(h), int(input))
        if key not in self._lifted:
            n, p = self.a.shape[0], self.c.shape[0]
            augmented = np.zeros((n + 1, n + 1))
            augmented[:n, :n] = self.a * h
            augmented[:n, n] = self.b[:, input] * h
            exponential = linalg.expm(augmented)
            phi, gamma = exponential[:n, :n], exponential[:n, n]
            observe = np.empty((BLOCK * p, n))  # rows C Φ^i, i < L
            drive = np.empty((BLOCK, n))  # rows (Φ^m Γ)ᵀ, m < L
            observe[:p], drive[0], power, done = self.c, gamma, phi, 1
            while done < BLOCK:  # doubling: the next `done` rows from the first ones and Φ^done
                observe[done * p : 2 * done * p] = observe[: done * p] @ power
                drive[done : 2 * done] = drive[:done] @ power.T
                power, done = power @ power, 2 * done
            markov = (observe @ gamma).reshape(BLOCK, p)  # C Φ^m Γ
            lag = np.arange(BLOCK)[:, None] - 1 - np.arange(BLOCK)[None, :]  # i − 1 − j
            toeplitz = np.where((lag >= 0)[:, :, None], markov[np.clip(lag, 0, None)], 0.0)  # (i, j, p)
            toeplitz[np.arange(BLOCK), np.arange(BLOCK)] = self.d[:, input]
            toeplitz = toeplitz.transpose(0, 2, 1).reshape(BLOCK * p, BLOCK)
            self._lifted[key] = (power, drive[::-1].copy(), observe, toeplitz)
        return self._lifted[key]

    def simulate(self, u: np.ndarray, h: float, input: int = 0) -> np.ndarray:
        """Outputs on a uniform grid from rest, u[k] held over step k: (N, outputs), or (N, outputs, k) for
        several histories u (N, k) at once (as :meth:`ZohStepper.simulate`)."""
        u2, single = histories(u)
        n_t, n_u = u2.shape
        advance, drive, observe, toeplitz = self._blocks(h, input)
        blocks = -(-n_t // BLOCK)
        y = np.empty((n_t, self.c.shape[0], n_u))
        for k in range(n_u):
            padded = np.zeros(blocks * BLOCK)
            padded[:n_t] = u2[:, k]
            history = padded.reshape(blocks, BLOCK)
            inject = history @ drive  # (blocks, n): Σ_j Φ^{L−1−j} Γ u_{qL+j}
            starts = np.empty_like(inject)
            state = np.zeros(inject.shape[1])
            for q in range(blocks):
                starts[q] = state
                state = advance @ state + inject[q]
            lifted = starts @ observe.T + history @ toeplitz.T  # (blocks, L outputs)
            y[:, :, k] = lifted.reshape(blocks * BLOCK, -1)[:n_t]
        return y[:, :, 0] if single else y
