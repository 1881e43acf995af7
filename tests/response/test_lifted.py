"""The reduced route's transient: the lifted ZOH recursion equals the FMU runtime's stepper to 1e-12, on
every law's reduced Atlas model and on full models (rigid roll and Maxwell branches), for histories whose
length is not a multiple of the block and for several histories at once."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import load_case
from modal_model.statespace.projection import interpolation_points, krylov_reduce
from modal_model.statespace.zoh import ZohStepper
from response.lifted import BLOCK, LiftedTransient
from tests.helpers import CHAIN, chug, full_model


def _arrays(model) -> list[np.ndarray]:
    return [np.asarray(x) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D)]


def _agrees(model, u, h=5e-4):
    y_stepper = ZohStepper(*_arrays(model)).simulate(u, h)
    y = LiftedTransient(*_arrays(model)).simulate(u, h)
    scale = np.abs(y_stepper).max(axis=0)
    assert (scale > 0).sum() >= 5
    assert (np.abs(y - y_stepper) <= 1e-12 * scale).all()


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
def test_equals_the_stepper_on_the_reduced_models(assumption):
    full = full_model(load_case("atlas-fire"), assumption)
    reduced = krylov_reduce(full, interpolation_points(full))
    t = np.arange(0.0, 1.0 + 2.5e-4, 5e-4)  # 2001 steps: the last block is partly padding
    assert t.size % BLOCK
    _agrees(reduced, chug(t, f=38.0, amplitude=1e4))


@pytest.mark.parametrize(("case", "assumption"), [(CHAIN, "elastic"), ("atlas-fire", "rigid")])
def test_equals_the_stepper_on_full_models(case, assumption):
    t = np.arange(0.0, 0.4, 2e-4)
    _agrees(full_model(load_case(case), assumption), chug(t, f=30.0, amplitude=1e4))


def test_several_histories_at_once_are_each_one_alone_and_a_step_change_rebuilds():
    full = full_model(load_case("atlas-fire"), "prony")
    transient = LiftedTransient(*_arrays(krylov_reduce(full, interpolation_points(full))))
    t = np.arange(0.0, 0.5, 5e-4)
    u = np.stack([chug(t, f=f, amplitude=1e4) for f in (30.0, 45.0)], axis=1)
    both = transient.simulate(u, 5e-4)
    for k in range(2):
        np.testing.assert_array_equal(both[:, :, k], transient.simulate(u[:, k], 5e-4))
    assert not np.allclose(both[:, :, 0], both[:, :, 1])
    coarse = transient.simulate(u[::2, 0], 1e-3)  # another step: its own lifted matrices, not the first's
    assert coarse.shape == (u[::2].shape[0], both.shape[1])
    assert not np.allclose(coarse, both[::2, :, 0], rtol=1e-3, atol=0.0)
