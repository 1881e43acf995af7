"""The study's exact route: the modal transient equals the FMU runtime's ZOH stepper to 1e-12, for every
law of the Atlas case (the prony model's 704 states) and the chain, one history or several."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model import load_case
from response.transient import modal_transient
from tests.helpers import CHAIN, chug, full_model

T = np.arange(0.0, 1.0 + 2.5e-4, 5e-4)


@pytest.mark.parametrize(
    ("case", "assumption"),
    [("atlas-fire", a) for a in ("elastic", "viscoelastic", "prony", "rigid")] + [(CHAIN, "elastic")],
)
def test_equals_the_stepper(case, assumption):
    model = full_model(load_case(case), assumption)
    u = chug(T, f=38.0, amplitude=1e4)
    y_stepper = model.stepper().simulate(u, 5e-4)
    y = modal_transient(model).simulate(u, 5e-4)
    scale = np.abs(y_stepper).max(axis=0)
    assert (scale > 0).sum() >= 5  # (the rigid propellant's own twist is zero: so must the transient's be)
    assert (np.abs(y - y_stepper) <= 1e-12 * scale).all()


def test_several_histories_at_once_are_each_one_alone():
    model = full_model(load_case("atlas-fire"), "prony")
    transient = modal_transient(model)
    u = np.stack([chug(T, f=f, amplitude=1e4) for f in (30.0, 45.0)], axis=1)
    both = transient.simulate(u, 5e-4)
    for k in range(2):
        np.testing.assert_array_equal(both[:, :, k], transient.simulate(u[:, k], 5e-4))
    assert not np.allclose(both[:, :, 0], both[:, :, 1])
