"""The native FMU's matrix exponential (fmu_build/native/expm.c), compiled alone and called with ctypes:
against closed forms and against scipy's expm (another implementation) on the matrices it meets."""

from __future__ import annotations

import ctypes
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import linalg

from fmu_build.native import NATIVE


@pytest.fixture(scope="module")
def expm_c(tmp_path_factory):
    library = tmp_path_factory.mktemp("expm") / "libexpm.so"
    command = ["cc", "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror"]
    done = subprocess.run([*command, str(NATIVE / "expm.c"), "-o", str(library), "-lm"], capture_output=True)
    assert done.returncode == 0, done.stderr.decode()
    lib = ctypes.CDLL(str(library))
    lib.expm_workspace.restype = ctypes.c_size_t
    lib.expm.restype = ctypes.c_int
    pointer = ctypes.POINTER(ctypes.c_double)

    def expm(a: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a, dtype=float)
        n = a.shape[0]
        out = np.zeros_like(a)
        work = np.zeros(lib.expm_workspace(n) + 1)
        status = lib.expm(
            n, a.ctypes.data_as(pointer), out.ctypes.data_as(pointer), work.ctypes.data_as(pointer)
        )
        assert status == 1
        return out

    return expm


def test_closed_forms(expm_c):
    """A double integrator (the rigid roll) and a lightly damped oscillator over a long step."""
    h = 0.37
    assert np.array_equal(expm_c(np.array([[0.0, h], [0.0, 0.0]])), [[1.0, h], [0.0, 1.0]])
    zeta, w = 0.02, 2 * np.pi * 40.0
    a = np.array([[0.0, 1.0], [-(w**2), -2 * zeta * w]]) * h
    wd, s = w * np.sqrt(1 - zeta**2), zeta * w
    decay = np.exp(-s * h)
    exact = decay * np.array(
        [
            [np.cos(wd * h) + s / wd * np.sin(wd * h), np.sin(wd * h) / wd],
            [-(w**2) / wd * np.sin(wd * h), np.cos(wd * h) - s / wd * np.sin(wd * h)],
        ]
    )
    assert np.abs(expm_c(a) - exact).max() <= 1e-12 * np.abs(exact).max()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), size=st.integers(1, 30), spread=st.floats(0.0, 6.0))
def test_against_scipy_on_badly_scaled_non_normal_matrices(expm_c, seed, size, spread):
    """Random stable-ish matrices with rows and columns scaled over `spread` decades (what balancing is for)
    and norms up to 1e4: within 1e-10 of scipy's expm, relative to its largest entry."""
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(-spread / 2, spread / 2, size)
    a = (rng.standard_normal((size, size)) - 2.0 * np.eye(size)) * rng.uniform(0.1, 30.0)
    a = a * scale[:, None] / scale[None, :]
    expected = linalg.expm(a)
    assert np.abs(expm_c(a) - expected).max() <= 1e-10 * np.abs(expected).max() + 1e-300


def test_a_tunable_model_s_step_against_scipy(expm_c):
    """The augmented matrix of a prony model's step at 60 degC (1-norm 5e4 before balancing)."""
    from modal_model import load_case
    from modal_model.tunable import parametric_model

    model = parametric_model(
        load_case("atlas-fire"), "prony", {"temperature": (293.15, 333.15)}, training=2, held_out=1
    )
    a, _ = model.tunable.matrices({"temperature": 333.15})
    b = np.asarray(model.tunable.model.ss.B)
    n, h = a.shape[0], 5e-4
    augmented = np.zeros((n + 2, n + 2))
    augmented[:n, :n], augmented[:n, n], augmented[n, n + 1] = a * h, b[:, 0] * h, h
    expected = linalg.expm(augmented)
    assert np.abs(expm_c(augmented) - expected).max() <= 1e-11 * np.abs(expected).max()
