"""The laws' seam: a propellant law of a test's own (a standard linear solid, G*(iω) = G∞ + g iωτ/(1 + iωτ))
registered with `laws.register`, with no other change, goes through the state space, matches the exact
mode-free reference (the Bessel dynamic stiffness of each slice at its complex modulus), builds an FMU that
runs, and is gone again after `laws.unregister`."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.coupled.damping import UNDAMPED
from modal_model.propellant.laws import PropellantLaw, law_names, register, unregister
from modal_model.statespace.dynamic_stiffness import exact_response
from tests.helpers import CHAIN, full_model

TAU = 2e-3  # s: the relaxation near the chain's first shear modes


@dataclass(frozen=True)
class StandardLinearSolid(PropellantLaw):
    """G(t) = G∞ + g e^(−t/τ) with G∞ = G0 (the static modulus) and g = G0: twice as stiff when glassy."""

    name = "sls_test"
    rank = 50
    own_loss = True

    @classmethod
    def from_materials(cls, materials):
        return cls()

    def branches(self, g0):
        return ((TAU, 1.0),)

    def complex_modulus(self, omega, g0):
        s = 1j * np.asarray(omega, dtype=float)
        return g0 + g0 * s * TAU / (1.0 + s * TAU)


@pytest.fixture
def sls():
    register(StandardLinearSolid)
    try:
        yield StandardLinearSolid
    finally:
        unregister(StandardLinearSolid.name)


def test_a_registered_law_matches_the_exact_reference_through_the_state_space(sls):
    case = load_case(CHAIN)
    assert "sls_test" in case.assumptions() and "sls_test" in law_names()
    model = full_model(case, "sls_test", undamped=True)
    assert model.law.name == "sls_test" and model.nstates > full_model(case, "elastic", undamped=True).nstates
    f = np.geomspace(5.0, 300.0, 120)
    g0 = case.propellant.shear_modulus
    exact = exact_response(case.system, case.signals, f, lambda w: sls().complex_modulus(w, g0), UNDAMPED)
    h = np.asarray(control.frequency_response(model.ss, 2 * np.pi * f).complex)
    outputs = list(model.output_units)
    for name in ("attach_accel", "propellant_twist_b", "propellant_twist_c", "propellant_interface_torque_c"):
        value = h[outputs.index(name), 0]
        error = np.abs(value - exact[name]) / np.abs(exact[name]).max()
        assert error.max() < 2e-3, (name, error.max())
    # the law's loss is in its poles: every elastic pole damped
    lam = np.linalg.eigvals(np.asarray(model.ss.A))
    assert lam[np.abs(lam) > 1].real.max() < 0


def test_a_registered_law_builds_an_fmu_that_runs(sls, tmp_path):
    from fmu_build.builder import build_fmu
    from modal_model.models import torsion_model
    from response.run import run_fmu, run_statespace
    from response.signals import Chug

    model = torsion_model(load_case(CHAIN), "sls_test")
    path = build_fmu(model, tmp_path / "sls.fmu", backend="native")
    t = np.arange(0.0, 0.3, 5e-4)
    torque = Chug(frequency=40.0, amplitude=100.0, onset=0.01, hold=0.1).torque(t)
    ran = run_fmu(path, t, torque, next(iter(model.input_units)), list(model.output_units))
    exact = run_statespace(model, t, torque)
    for name, values in exact.outputs.items():
        scale = np.abs(values).max()
        assert np.abs(ran.outputs[name] - values).max() <= 1e-9 * scale, name


def test_after_unregister_the_law_is_unknown():
    assert "sls_test" not in law_names()
    with pytest.raises(InputError):
        full_model(load_case(CHAIN), "sls_test")
