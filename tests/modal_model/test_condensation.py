"""The condensed dynamic stiffness solve: equal to a dense solve of the assembled D(s) = s² M + s C + K +
Σ K_i sτ_i/(1 + sτ_i) (numpy's, of the full component matrices), on the Atlas models and on random models
of the same structure; which coordinates it condenses; the models it leaves to the modal solve."""

from __future__ import annotations

import types

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import load_case
from modal_model.coupled.condensation import MAX_COUPLED, condensation
from tests.helpers import full_model

ATLAS = load_case("atlas-fire")
POINTS = np.array([2j * np.pi * 0.2, 2j * np.pi * 40.0, -3.0 + 2j * np.pi * 250.0, 2j * np.pi * 2000.0])


def _dense(model, s: complex) -> np.ndarray:
    d = s * s * model.mass + s * model.damping + model.stiffness
    for tau, k in model.relaxation:
        d = d + (np.diag(k) if k.ndim == 1 else k) * (s * tau / (1.0 + s * tau))
    return np.linalg.solve(d, model.force.astype(complex))


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony"])
def test_it_equals_a_dense_solve_on_the_atlas_models(assumption):
    model = full_model(ATLAS, assumption).second_order
    split = condensation(model)
    # the 52 shear-mode coordinates (4 slices, 12 modes and a residual vector each), the 40 stations kept,
    # of which the 4 attachment stations are coupled to them
    assert (split.condensed.size, split.kept.size, split.coupled.size) == (52, 40, 4)
    for s, z in zip(POINTS, split.solve(POINTS, model.force), strict=True):
        dense = _dense(model, s)
        assert np.abs(z - dense).max() <= 1e-10 * np.abs(dense).max(), s


def test_the_continuum_grain_and_the_free_free_basis_are_left_to_the_modal_solve():
    continuum = full_model(ATLAS.with_coupling_model("continuum"), "prony").second_order
    free_free = full_model(ATLAS, "elastic", basis="free-free").second_order
    assert condensation(continuum) is None  # its grain modes coupled to each other by the branch stiffness
    assert condensation(free_free) is None  # the bond is a constraint
    assert full_model(ATLAS.with_coupling_model("continuum"), "prony").modal._condensation is None


@given(
    kept=st.integers(2, 8),
    per_station=st.integers(1, 3),
    branches=st.integers(0, 3),
    seed=st.integers(0, 2**16),
)
@settings(max_examples=30, deadline=None)
def test_it_equals_a_dense_solve_on_random_models_of_that_structure(kept, per_station, branches, seed):
    """Stations with dense M, C, K blocks; each station carries `per_station` coordinates coupled to it
    alone, on which every matrix is diagonal; Maxwell branches on those coordinates."""
    rng = np.random.default_rng(seed)
    n = kept * (1 + per_station)
    owner = np.repeat(np.arange(kept), per_station)  # the station each extra coordinate is coupled to
    extra = kept + np.arange(kept * per_station)

    def symmetric(scale):
        x = np.zeros((n, n))
        block = rng.standard_normal((kept, kept))
        x[:kept, :kept] = block @ block.T + kept * np.eye(kept)
        x[extra, extra] = scale + rng.random(extra.size)
        coupling = 0.3 * rng.standard_normal(extra.size)
        x[owner, extra] = x[extra, owner] = coupling
        return x

    relax = tuple((10.0 ** rng.uniform(-3, 0), np.concatenate([np.zeros(kept), rng.random(extra.size)]))
                  for _ in range(branches))  # fmt: skip
    force = rng.standard_normal((n, 2))
    model = types.SimpleNamespace(mass=symmetric(4.0), damping=symmetric(1.0), stiffness=symmetric(9.0),
                                  relaxation=relax, force=force, constraint=np.zeros((0, n)))  # fmt: skip
    split = condensation(model)
    assert set(split.condensed) == set(extra) and per_station <= MAX_COUPLED
    for s, z in zip(POINTS, split.solve(POINTS, force), strict=True):
        dense = _dense(model, s)
        assert np.abs(z - dense).max() <= 1e-9 * np.abs(dense).max()


def test_a_term_that_is_not_symmetric_is_left_to_the_modal_solve():
    """The Schur complement reads the p × r block as the transposed r × p one: a damping matrix that is not
    symmetric (beyond round-off) must not be condensed."""
    model = full_model(ATLAS, "elastic").second_order
    damping = model.damping.copy()
    damping[0, 45] += 1e-6 * np.abs(damping).max()
    kept = ("mass", "stiffness", "relaxation", "force", "constraint")
    skewed = types.SimpleNamespace(**{k: getattr(model, k) for k in kept}, damping=damping)
    assert condensation(model) is not None and condensation(skewed) is None
