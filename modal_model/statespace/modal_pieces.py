"""The blocks a full modal state space is made of, for structured solves without its first-order matrix
(704 × 704 for the Atlas prony model): A_e V from the blocks, the resolvent by condensed or modal solves
(:mod:`modal_model.statespace.model` builds them; the study's reduced route and the reduction use them)."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..coupled.condensation import Condensation, condensation

if TYPE_CHECKING:
    from .model import SecondOrderModel


@dataclass(frozen=True, eq=False)
class ModalPieces:
    """The blocks a modal state space is made of (result object), for structured solves: with
    x = [Ω u; u̇; β_i], ü = −Ω² u − C̃ u̇ − Σ E_iᵀ (E_i u − β_i) + f̃ T and τ_i β̇_i = E_i u − β_i.

    Attributes
    ----------
    omega, scale : numpy.ndarray
        The modes' undamped frequencies and state scaling (1 for the rigid roll).
    damping, force : numpy.ndarray
        C̃ and f̃ in the modal coordinates u.
    couplings : tuple of (float, numpy.ndarray)
        Each Maxwell branch's τ_i and E_i (rows: its internal states; columns: u).
    rigid : bool
        Whether u_0 is the rigid roll (state indices 0 and n its pair).
    c, d : numpy.ndarray
        The outputs' rows over the states x, and their feedthrough.
    model : SecondOrderModel, optional
        The component-coordinate model, and `shapes` all its mass-normalized undamped modes, the rigid roll
        first (whether kept or not): the resolvent's condensed solves
        (:mod:`modal_model.coupled.condensation`).
    """

    omega: np.ndarray
    scale: np.ndarray
    damping: np.ndarray
    force: np.ndarray
    couplings: tuple[tuple[float, np.ndarray], ...]
    rigid: bool
    c: np.ndarray
    d: np.ndarray
    model: SecondOrderModel | None = field(default=None, repr=False)
    shapes: np.ndarray | None = field(default=None, repr=False)

    def first_order(self) -> np.ndarray:
        """A of the full modal state space (module docstring, step 4) from the blocks: [[0, Ω', 0],
        [−Ω − Σ E_iᵀ E_i Ω⁻¹, −C̃, Eᵀ], [E_i Ω⁻¹ / τ_i, 0, −I / τ_i]]."""
        n = self.scale.size
        n_b = sum(e.shape[0] for _, e in self.couplings)
        a = np.zeros((2 * n + n_b, 2 * n + n_b))
        a[:n, n : 2 * n] = np.diag(self.scale)
        a[n : 2 * n, :n] = -np.diag(self.omega)
        if self.couplings:
            beta = np.vstack([e for _, e in self.couplings])
            a[n : 2 * n, :n] -= (beta.T @ beta) / self.scale[None, :]
        a[n : 2 * n, n : 2 * n] = -self.damping
        start = 2 * n
        for tau, e in self.couplings:
            rows = slice(start, start + e.shape[0])
            a[n : 2 * n, rows] = e.T
            a[rows, :n] = e / self.scale[None, :] / tau
            a[rows, rows] = -np.eye(e.shape[0]) / tau
            start += e.shape[0]
        return a

    def input_matrix(self) -> np.ndarray:
        """B = [0; f̃; 0] of the full modal state space."""
        n, n_u = self.scale.size, self.force.shape[1]
        n_b = sum(e.shape[0] for _, e in self.couplings)
        return np.vstack([np.zeros((n, n_u)), self.force, np.zeros((n_b, n_u))])

    @functools.cached_property
    def _condensation(self) -> Condensation | None:
        return None if self.model is None else condensation(self.model)

    @functools.cached_property
    def _branch_stiffness(self) -> np.ndarray:
        """Every branch's E_iᵀ E_i over the elastic coordinates, flattened: (branches, n²)."""
        e = slice(1 if self.rigid else 0, None)
        if not self.couplings:
            return np.zeros((0, (self.omega.size - e.start) ** 2))
        return np.stack([(c[:, e].T @ c[:, e]).ravel() for _, c in self.couplings])

    def elastic_parts(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], np.ndarray]:
        """The row blocks of elastic-state columns V = [Ω u; u̇; β_i] as (u, u̇, the branches' strains
        E_i u − β_i, their force Σ E_iᵀ (E_i u − β_i)): what A_e V and the energy metric are made of."""
        e = slice(1 if self.rigid else 0, None)
        n = self.scale.size - e.start
        u, rate, rest = v[:n] / self.scale[e, None], v[n : 2 * n], v[2 * n :]
        if not self.couplings:
            return u, rate, [], np.zeros_like(u)
        strain = self._elastic_coupling @ u - rest  # every branch at once
        return u, rate, np.split(strain, self._branch_ends), self._elastic_coupling.T @ strain

    @functools.cached_property
    def _elastic_coupling(self) -> np.ndarray:
        """Every branch's E_i over the elastic coordinates, stacked (contiguous: one product for all)."""
        e = slice(1 if self.rigid else 0, None)
        return np.vstack([c[:, e] for _, c in self.couplings])

    @functools.cached_property
    def _branch_ends(self) -> np.ndarray:
        """Where each branch's rows end in :attr:`_elastic_coupling` (all but the last)."""
        return np.cumsum([c.shape[0] for _, c in self.couplings])[:-1]

    def elastic_times(self, v: np.ndarray) -> np.ndarray:
        """A_e V for the elastic states (all but the rigid pair) from the blocks, without the first-order
        matrix (704 × 704 for the Atlas prony model): with V = [Ω u; u̇; β_i] row blocks, A_e V =
        [Ω u̇; −Ω² u − C̃ u̇ − Σ E_iᵀ (E_i u − β_i); (E_i u − β_i)/τ_i]."""
        e = slice(1 if self.rigid else 0, None)
        u, rate, strains, force = self.elastic_parts(v)
        accel = -(self.omega[e] ** 2)[:, None] * u - self.damping[e, e] @ rate - force
        branches = [strain / tau for strain, (tau, _) in zip(strains, self.couplings, strict=True)]
        return np.vstack([self.scale[e, None] * rate, accel, *branches])

    def elastic_resolvent(self, s: np.ndarray) -> np.ndarray:
        """(s I − A_e)⁻¹ B_e of the elastic states (all but the rigid pair) at every point of `s`, shape
        (points, states, inputs), by solves of the second-order system instead of the first-order size:
        (s² + s C̃ + Ω² + Σ E_iᵀ E_i sτ_i/(1 + sτ_i)) u = f̃, then x = [Ω u; s u; E_i u / (1 + sτ_i)].

        u comes from the component coordinates' condensed solve (:mod:`modal_model.coupled.condensation`)
        where the model allows it, else from the n × n modal solve. Condensed, u = t_eᵀ M D(s)⁻¹ (F − M φ₀ φ₀ᵀ
        F) with φ₀ the rigid roll: the load's self-equilibrated part, which leaves no rigid motion to cancel
        at low s. The two differ by the round-off the modal model drops (its rigid roll's damping and strain,
        1e-9 of the elastic ones). At s = 0, u = Ω⁻² f̃ (the branches relaxed, K singular)."""
        e = slice(1 if self.rigid else 0, None)
        s = np.asarray(s, dtype=complex)
        condensed = self._condensation
        if condensed is None:
            u = self._modal_solve(s)
        else:
            mass, rigid, elastic = self.model.mass, self.shapes[:, 0], self.shapes[:, 1:]
            balanced = self.model.force - np.outer(mass @ rigid, rigid @ self.model.force)
            u = np.empty((s.size, elastic.shape[1], self.force.shape[1]), dtype=complex)
            static = s == 0.0
            u[static] = self.force[e] / (self.omega[e] ** 2)[:, None]
            u[~static] = (elastic.T @ mass) @ condensed.solve(s[~static], balanced)
        parts = [self.scale[e, None] * u, s[:, None, None] * u]
        if self.couplings:  # E_i u / (1 + sτ_i), every branch in one real product
            strain = np.empty((s.size, self._elastic_coupling.shape[0], u.shape[2]), dtype=complex)
            strain.real = self._elastic_coupling @ u.real
            strain.imag = self._elastic_coupling @ u.imag
            blocks = np.split(strain, self._branch_ends, axis=1)
            for (tau, _), block in zip(self.couplings, blocks, strict=True):
                block /= (1.0 + s * tau)[:, None, None]
            parts.append(strain)
        return np.concatenate(parts, axis=1)

    def _modal_solve(self, s: np.ndarray) -> np.ndarray:
        """u at every point by n × n solves in the modal coordinates: (points, n, inputs)."""
        e = slice(1 if self.rigid else 0, None)
        n = self.omega.size - e.start
        matrix = s[:, None, None] * self.damping[e, e]
        diagonal = matrix.reshape(s.size, n * n)[:, :: n + 1]  # a view: the diagonal of every point's matrix
        diagonal += self.omega[e] ** 2 + (s * s)[:, None]
        if self.couplings:
            taus = np.array([tau for tau, _ in self.couplings])
            relax = s[:, None] * taus / (1.0 + s[:, None] * taus)  # (points, branches)
            flat = matrix.reshape(s.size, n * n)
            flat.real += relax.real @ self._branch_stiffness
            flat.imag += relax.imag @ self._branch_stiffness
        force = self.force[e].astype(complex)
        return np.linalg.solve(matrix, np.broadcast_to(force, (s.size, *force.shape)))
