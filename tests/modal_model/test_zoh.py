"""The exact ZOH stepper the FMU runtime uses (modal_model.statespace.zoh): its matrix exponential against
scipy's, its ZOH of every atlas-fire model against scipy's, its modal and dense forms against control's c2d,
and its fallback for a defective matrix."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg

from modal_model.statespace.zoh import expm, zoh
from response.run import run_statespace
from tests.helpers import CONTRACT_OUTPUTS, chug

OUTPUTS = CONTRACT_OUTPUTS


@pytest.mark.parametrize("size", [5, 40, 120])
def test_numpy_expm_equals_scipy(size):
    """Random matrices of moderate norm, and a stable, lightly damped oscillator-like one of large norm
    (what the FMU sees). Random large-norm non-normal matrices are left out: their exponential is so
    ill-conditioned that no two implementations agree to 1e-13."""
    rng = np.random.default_rng(size)
    for a in (1e-3 * rng.standard_normal((size, size)), rng.standard_normal((size, size)) / np.sqrt(size)):
        ref = linalg.expm(a)
        assert np.abs(expm(a) - ref).max() / np.abs(ref).max() < 1e-13
    w = np.diag(rng.uniform(1.0, 300.0, size))
    q, _ = np.linalg.qr(rng.standard_normal((size, size)))
    a = np.block([[np.zeros((size, size)), w], [-w, -0.02 * q @ w @ q.T]])
    ref = linalg.expm(a)
    # ~1e-13: six squarings at norm 300 leave both implementations a few 1e-14 apart (measured 1.3e-13).
    assert np.abs(expm(a) - ref).max() / np.abs(ref).max() < 5e-13


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
@pytest.mark.parametrize("h", [1e-3, 7.3e-4, 0.0021])
def test_zoh_of_the_models_equals_scipy(atlas_models, assumption, h):
    model = atlas_models[assumption]
    a, b = np.asarray(model.ss.A), np.asarray(model.ss.B)
    phi, gamma = zoh(a, b, h)
    n = a.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = a * h, b * h
    ref = linalg.expm(block)
    # Measured 2e-16 .. 7e-13, growing with the number of squarings (the viscoelastic model's ‖A h‖ reaches
    # 5e3 at 2.1 ms: 10 squarings); neither implementation is the reference at that level (VALIDATION). The
    # prony model (704 states, relaxation poles to 5.8e4 rad/s) measured 3e-12 .. 1.5e-11.
    tolerance = 5e-11 if assumption == "prony" else 1e-12
    assert np.abs(phi - ref[:n, :n]).max() / np.abs(ref[:n, :n]).max() < tolerance
    assert np.abs(gamma - ref[:n, n:]).max() / np.abs(ref[:n, n:]).max() < tolerance


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
def test_modal_and_dense_stepping_agree_and_match_c2d(atlas_models, assumption):
    """The modal form (rigid roll in closed form, the rest diagonalized) and the dense expm form are the
    same exact ZOH; both match control's c2d reference."""
    from modal_model.statespace.zoh import ZohStepper

    model = atlas_models[assumption]
    a, b, c, d = (np.asarray(x) for x in (model.ss.A, model.ss.B, model.ss.C, model.ss.D))
    modal = ZohStepper(a, b, c, d)
    dense = ZohStepper(a, b, c, d)
    dense.modal = False
    dense.reset()
    assert modal.modal and modal.rigid == [(0, model.omega.size)]  # (ω u_0, u̇_0) of the rigid roll
    h = 7.3e-4
    t = np.arange(0.0, 0.2 + 1e-12, h)
    u = chug(t)
    ys = {"modal": [], "dense": []}
    for stepper, key in ((modal, "modal"), (dense, "dense")):
        ys[key].append(stepper.outputs(u[0]))
        for k in range(t.size - 1):
            stepper.step(u[k], h)
            ys[key].append(stepper.outputs(u[k]))
    ref = run_statespace(model, t, u)
    for key, values in ys.items():
        values = np.array(values)
        for i, name in enumerate(OUTPUTS):
            scale = np.abs(ref.outputs[name]).max()
            err = np.abs(values[:, i] - ref.outputs[name]).max()
            assert (err == 0.0) if scale == 0.0 else err / scale < 1e-9, (key, name)


def test_stepper_falls_back_to_dense_for_a_defective_matrix():
    """A critically damped oscillator (a Jordan block) is not diagonalizable: the dense form is used."""
    from modal_model.statespace.zoh import ZohStepper

    a = np.array([[0.0, 1.0], [-1.0, -2.0]])
    stepper = ZohStepper(a, np.array([[0.0], [1.0]]), np.eye(2), np.zeros((2, 1)))
    assert not stepper.modal
    stepper.step(1.0, 0.1)
    exact = linalg.expm(np.block([[a * 0.1, np.array([[0.0], [0.1]])], [np.zeros((1, 3))]]))[:2, 2]
    np.testing.assert_allclose(stepper.outputs(1.0), exact, rtol=1e-13)
