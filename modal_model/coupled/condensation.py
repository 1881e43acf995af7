"""The coupled model's dynamic stiffness solved by static condensation of the coordinates where it is
diagonal.

A study's reduced route (:mod:`modal_model.statespace.projection`) solves D(s) z = F T at a few dozen points s
per law and sample, with D(s) = s² M + s C + K + Σ_i K_i sτ_i/(1 + sτ_i) the coupled model's dynamic stiffness
in component coordinates (:mod:`modal_model.coupled.assembly`; the Maxwell branches of the prony law as the
complex stiffness of eq 2-39's series). In the fixed-interface basis each slice's shear-mode coordinate is
coupled to its attachment station only (the mass coupling L_n), and M, C, K and every K_i are diagonal on
those coordinates: 52 of Atlas's 92. Eliminating them is exact (a Schur complement, the dynamic form of
Guyan's static condensation) and leaves one dense solve over the vehicle's 40 stations, a twelfth of the flops
of the 91 × 91 solve in the modal coordinates.

Which coordinates are condensed is read from the matrices' sparsity, so no model type is assumed: a
coordinate coupled to at most :data:`MAX_COUPLED` others, none of them condensed. Models without any (the
continuum grain couples its modes to each other through the grain's branch stiffness; a free-free model has
the bond constraint) are solved in the modal coordinates instead (:meth:`ModalPieces.elastic_resolvent
<modal_model.statespace.modal_pieces.ModalPieces.elastic_resolvent>`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

#: A coordinate coupled to more others than this is kept (a shear mode couples to one station).
MAX_COUPLED = 4


@dataclass(frozen=True, eq=False)
class Condensation:
    """D(s)'s terms split by coordinate (result object): condensed p, kept r, and the kept ones coupled to p.

    Attributes
    ----------
    condensed, kept : numpy.ndarray
        Coordinate indices p and r.
    coupled : numpy.ndarray
        Positions within `kept` of the coordinates any condensed one is coupled to.
    taus : numpy.ndarray
        The Maxwell branches' relaxation times τ_i [s].
    kept_block, coupling_block, condensed_diagonal : numpy.ndarray
        Each term's (M, C, K, then every K_i) r × r block, (coupled r) × p block and p diagonal.
    """

    condensed: np.ndarray
    kept: np.ndarray
    coupled: np.ndarray
    taus: np.ndarray
    kept_block: np.ndarray
    coupling_block: np.ndarray
    condensed_diagonal: np.ndarray

    def coefficients(self, s: np.ndarray) -> np.ndarray:
        """Each term's factor at every point: s², s, 1, then sτ_i/(1 + sτ_i); (points, terms)."""
        relax = s[:, None] * self.taus / (1.0 + s[:, None] * self.taus)
        return np.hstack([(s * s)[:, None], s[:, None], np.ones((s.size, 1)), relax])

    def solve(self, s: np.ndarray, force: np.ndarray) -> np.ndarray:
        """z = D(s)⁻¹ F at every point of `s` (none of them 0, where K is singular with the rigid roll) for
        the loads F (coordinates × inputs): (points, coordinates, inputs). D is symmetric (every term is, to
        round-off: :func:`condensation` checks), so its p × r block is the transposed r × p one."""
        s = np.asarray(s, dtype=complex)
        factor = self.coefficients(s)
        d_rr, d_tp, d_pp = (_combine(factor, block) for block in
                            (self.kept_block, self.coupling_block, self.condensed_diagonal))  # fmt: skip
        scaled = d_tp / d_pp[:, None, :]
        t = self.coupled
        d_rr[:, t[:, None], t[None, :]] -= scaled @ np.swapaxes(d_tp, 1, 2)
        f_r, f_p = force[self.kept], force[self.condensed]
        rhs = np.repeat(f_r.astype(complex)[None], s.size, axis=0)
        rhs[:, t] -= scaled @ f_p
        z_r = np.linalg.solve(d_rr, rhs)
        z = np.empty((s.size, *force.shape), dtype=complex)
        z[:, self.kept] = z_r
        z[:, self.condensed] = (f_p - np.swapaxes(d_tp, 1, 2) @ z_r[:, t]) / d_pp[:, :, None]
        return z


def _combine(factor: np.ndarray, terms: np.ndarray) -> np.ndarray:
    """Σ_k factor[:, k] terms[k] for complex factors and real terms, without casting the terms."""
    flat = terms.reshape(terms.shape[0], -1)
    out = np.empty((factor.shape[0], flat.shape[1]), dtype=complex)
    out.real = factor.real @ flat
    out.imag = factor.imag @ flat
    return out.reshape(factor.shape[0], *terms.shape[1:])


@functools.lru_cache(maxsize=8)
def _split(pattern: bytes, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(p, r, coupled) for a sparsity pattern (packed n × n links), or None: the same for every sample of a
    study, so chosen once."""
    links = np.unpackbits(np.frombuffer(pattern, dtype=np.uint8), count=n * n).reshape(n, n).astype(bool)
    degree = links.sum(axis=1)
    chosen = np.zeros(n, dtype=bool)
    for k in np.argsort(degree, kind="stable"):
        if degree[k] <= MAX_COUPLED and not np.any(links[k] & chosen):
            chosen[k] = True
    if not chosen.any():
        return None
    p, r = np.flatnonzero(chosen), np.flatnonzero(~chosen)
    coupled = np.flatnonzero(links[np.ix_(r, p)].any(axis=1))
    for index in (p, r, coupled):
        index.flags.writeable = False
    return p, r, coupled


def condensation(model) -> Condensation | None:
    """The condensation of a :class:`~modal_model.statespace.model.SecondOrderModel`'s dynamic stiffness, or
    None where it has a constraint, a term that is not symmetric (to 1e-12) or no coordinate to condense
    (module docstring)."""
    if model.constraint.shape[0]:
        return None
    n = model.mass.shape[0]
    branches = [np.diag(k) if k.ndim == 1 else k for _, k in model.relaxation]
    terms = np.stack([model.mass, model.damping, model.stiffness, *branches])
    asymmetry = np.abs(terms - np.swapaxes(terms, 1, 2)).max(axis=(1, 2))
    if np.any(asymmetry > 1e-12 * np.abs(terms).max(axis=(1, 2))):
        return None  # the Schur complement assumes symmetric terms (up to their assembly's round-off)
    links = np.any(terms != 0.0, axis=0)
    np.fill_diagonal(links, False)
    split = _split(np.packbits(links).tobytes(), n)
    if split is None:
        return None
    p, r, coupled = split
    return Condensation(
        condensed=p,
        kept=r,
        coupled=coupled,
        taus=np.array([tau for tau, _ in model.relaxation], dtype=float),
        kept_block=terms[:, r[:, None], r[None, :]],
        coupling_block=terms[:, r[coupled][:, None], p[None, :]],
        condensed_diagonal=terms[:, p, p],
    )
