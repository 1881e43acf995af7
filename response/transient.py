"""Fast exact transients from rest (the study's exact route; equal to
:class:`modal_model.statespace.zoh.ZohStepper` to 1e-12, tested).

The FMU runtime's stepper (:mod:`modal_model.statespace.zoh`) stays numpy only and steps one history at a time
in Python. A study runs thousands of 4000-step transients from rest on models it builds once: here the modal
decomposition is made with an LU of the eigenvectors and LAPACK's condition estimate (no SVD, no explicit
inverse). Each mode's exact ZOH recursion z_{k+1} = e^{λh} z_k + (e^{λh} − 1)/λ g u_k from rest is the
convolution of u with its impulse response, so the outputs' elastic part is y_k = Σ_{j<k} r_{k−1−j} u_j with
r_n = Re Σ_m cv_m (e^{λ_m h} − 1)/λ_m g_m e^{nλ_m h}: the outputs' exact discrete impulse response, its powers
computed as products of two exponentials (e^{(qB+i)λh} = e^{qBλh} e^{iλh}, each correctly rounded: no error
grows along the history), then one FFT convolution per output. The rigid roll's double integrator is
cumulative sums; y_k adds it and D u_k. Against the previous code, a first-order recursive filter per mode
(scipy's lfilter), measured once: 2.0× faster on the 704-state prony model, 1.6× on the 184-state elastic one,
the two within 6e-14 of each output's peak (docs/VALIDATION.md section 8). The reduced route's small models
use the lifted recursion instead (:mod:`response.lifted`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft
from scipy.linalg import lapack

from modal_model.statespace.zoh import ZohStepper, histories

#: Above this condition estimate of the eigenvectors the modal form is not trusted (as the stepper's).
CONDITION_LIMIT = 1e8
#: The impulse response's powers: blocks of BLOCK steps, CHUNK steps at a time.
BLOCK = 64
CHUNK = 8192


@dataclass(frozen=True, eq=False)
class ModalTransient:
    """The modal data of a state-space model for responses from rest (result object)."""

    lam: np.ndarray  # one eigenvalue of each conjugate pair, and the real ones
    weight: np.ndarray  # (outputs, modes, inputs): cv_m g_m, the pairs' already doubled
    rigid_rate: np.ndarray
    rigid_gain: np.ndarray  # (pairs, inputs)
    c_rigid: np.ndarray  # (outputs, 2 per pair): the positions', then the velocities' columns
    d: np.ndarray

    def impulse_response(self, steps: int, h: float, input: int = 0) -> np.ndarray:
        """r_n, n = 0 … steps − 1, of the elastic modes (module docstring): (steps, outputs).

        Time-major throughout: the powers as (steps, modes) complex, read as (steps, 2 modes) reals, so
        Re Σ_m res_m e^{nλ_m h} is one real matrix product with contiguous operands."""
        lh = self.lam * h
        small = np.abs(lh) < 1e-8
        integral = np.where(small, h * (1.0 + 0.5 * lh), np.expm1(lh) / np.where(small, 1.0, self.lam))
        residue = self.weight[:, :, input] * integral[None, :]  # (outputs, modes)
        coefficients = np.empty((2 * lh.size, residue.shape[0]))  # Re(r p) = Re r Re p − Im r Im p
        coefficients[0::2] = residue.real.T
        coefficients[1::2] = -residue.imag.T
        within = np.exp(np.arange(BLOCK)[:, None] * lh[None, :])  # e^{iλh}, i < BLOCK: (BLOCK, modes)
        response = np.empty((steps, residue.shape[0]))
        for start in range(0, steps, CHUNK):  # memory bounded for long histories
            count = min(CHUNK, steps - start)
            blocks = -(-count // BLOCK)
            first = np.exp((start + BLOCK * np.arange(blocks))[:, None] * lh[None, :])  # e^{qBλh}
            power = (first[:, None, :] * within[None, :, :]).reshape(-1, lh.size)[:count]
            response[start : start + count] = power.view(float) @ coefficients
        return response

    def simulate(self, u: np.ndarray, h: float, input: int = 0) -> np.ndarray:
        """Outputs on a uniform grid from rest, u[k] held over step k: (N, outputs), or (N, outputs, k) for
        several histories u (N, k) at once (as :meth:`ZohStepper.simulate`)."""
        u2, single = histories(u)
        n_t, n_u = u2.shape
        y = np.zeros((n_u, n_t, self.d.shape[0]))  # per history, time-major
        if self.lam.size and n_t > 1:
            response = self.impulse_response(n_t - 1, h, input)
            size = fft.next_fast_len(2 * n_t - 2, real=True)
            spectrum = fft.rfft(response.T, size, axis=1)  # (outputs, frequencies): rows transform faster
            drive = fft.rfft(u2[:-1], size, axis=0)  # (frequencies, histories)
            for k in range(n_u):  # y_k = Σ_{j<k} r_{k−1−j} u_j
                y[k, 1:] = fft.irfft(spectrum * drive[None, :, k], size, axis=1)[:, : n_t - 1].T
        for k, (rate, gain) in enumerate(zip(self.rigid_rate, self.rigid_gain[:, input], strict=True)):
            velocity = np.zeros_like(u2)
            velocity[1:] = np.cumsum(gain * h * u2[:-1], axis=0)
            mean_velocity = np.zeros_like(u2)  # over each step: its start's plus half the step's gain
            mean_velocity[1:] = velocity[:-1] + 0.5 * gain * h * u2[:-1]
            position = np.cumsum(rate * h * mean_velocity, axis=0)
            y += position.T[:, :, None] * self.c_rigid[None, None, :, 2 * k]
            y += velocity.T[:, :, None] * self.c_rigid[None, None, :, 2 * k + 1]
        if self.d[:, input].any():
            y += u2.T[:, :, None] * self.d[None, None, :, input]
        return y[0] if single else np.moveaxis(y, 0, 2)


def modal_transient(model) -> ModalTransient:
    """The modal data of a TorsionStateSpace (its rigid pairs found as the stepper finds them).

    Raises
    ------
    numpy.linalg.LinAlgError
        Where the eigenvectors are too ill conditioned for a modal form (use the stepper, which falls back to
        the matrix exponential).
    """
    a, b, c, d = (np.asarray(x, dtype=float) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
    rigid = ZohStepper.rigid_pairs(a)
    pairs = np.array([k for pair in rigid for k in pair], dtype=int)
    rest = np.setdiff1d(np.arange(a.shape[0]), pairs)
    # numpy's eigensolver, as the stepper's: the same eigenvectors to the bit (scipy's LAPACK build rounds
    # differently, 1e-11 on the prony model)
    lam, v = np.linalg.eig(a[np.ix_(rest, rest)])
    lu, piv, info = lapack.zgetrf(v)
    rcond, _ = lapack.zgecon(lu, np.abs(v).sum(axis=0).max(), norm="1")
    if info != 0 or rcond * CONDITION_LIMIT < 1.0:
        raise np.linalg.LinAlgError("the eigenvectors are too ill conditioned for a modal transient")
    g, _ = lapack.zgetrs(lu, piv, b[rest].astype(complex))
    upper, lower = lam.imag > 0, lam.imag < 0
    keep = ~lower
    cv = c[:, rest] @ v
    pair = upper[keep]
    weight = (cv[:, keep] * np.where(pair, 2.0, 1.0))[:, :, None] * g[keep][None, :, :]
    return ModalTransient(
        lam=lam[keep],
        weight=weight,
        rigid_rate=np.array([a[i, j] for i, j in rigid]),
        rigid_gain=b[[j for _, j in rigid]].reshape(len(rigid), b.shape[1]),
        c_rigid=c[:, pairs],
        d=d,
    )
