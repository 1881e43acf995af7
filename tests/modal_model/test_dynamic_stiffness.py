"""The exact frequency-domain reference (closed-form Bessel dynamic stiffness, no modes) and the modal
models' frequency responses against it."""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np
import pytest

from modal_model import HollowCylinder, load_case, shear_modes
from modal_model.coupled.coupling import couple
from modal_model.coupled.damping import UNDAMPED, Damping, KelvinVoigt
from modal_model.statespace.dynamic_stiffness import bonded_slice, exact_response
from tests.helpers import atlas_with_input_at, full_model

CHAIN = Path(__file__).parents[1] / "cases" / "chain.toml"
CYLINDER = HollowCylinder(0.4, 0.12, 0.8, 1750.0, 1.4e6)


@pytest.mark.parametrize("bond", ["outer", "inner"])
def test_stiff_slice_is_a_rigid_inertia(bond):
    """Z → −ω² J_p as G → ∞, the gap falling like 1/G (it is (ω/ω_1)² times a constant)."""
    omega = np.array([10.0, 100.0, 1000.0])

    def gap(factor):
        z, twist = bonded_slice(CYLINDER, bond, omega, np.full(3, factor * CYLINDER.shear_modulus))
        return np.abs(z / (-(omega**2) * CYLINDER.polar_inertia) - 1), np.abs(twist)

    (gap_4, twist_4), (gap_6, twist_6) = gap(1e4), gap(1e6)
    assert gap_6.max() < 1e-3 and twist_6.max() < 1e-3
    np.testing.assert_allclose(gap_4 / gap_6, 100.0, rtol=0.03)  # (ω/ω_1)⁴ terms at 1e4, 1000 rad/s
    np.testing.assert_allclose(twist_4 / twist_6, 100.0, rtol=0.03)


@pytest.mark.parametrize(("bond", "pinned"), [("outer", "free-pinned"), ("inner", "pinned-free")])
def test_poles_at_fixed_interface_and_zeros_at_free_free_frequencies(bond, pinned):
    """Z = ∞ where the slice with its bond held resonates; Z = 0 where the free-free slice does (a torque-
    free motion of the bond face)."""
    g = np.array([CYLINDER.shear_modulus] * 5)
    poles = shear_modes(CYLINDER, 5, pinned).omega
    zeros = shear_modes(CYLINDER, 6, "free-free").omega[1:]
    z_near_pole, _ = bonded_slice(CYLINDER, bond, poles * (1 + 1e-9), g)
    z_off, _ = bonded_slice(CYLINDER, bond, poles * 1.05, g)
    assert np.all(np.abs(z_near_pole) > 1e6 * np.abs(z_off))
    z_zero, _ = bonded_slice(CYLINDER, bond, zeros, g)
    scale = zeros**2 * CYLINDER.polar_inertia
    assert np.abs(z_zero).max() < 1e-9 * scale.max()


def test_static_limit_and_passivity_with_loss():
    """ω → 0: the slice is a rigid inertia; with a loss modulus the slice absorbs power, Im(Z) > 0 … i.e.
    the torque leads the rotation (ω Im Z >= 0 for a passive element)."""
    omega = np.geomspace(1.0, 3000.0, 50)
    z, _ = bonded_slice(CYLINDER, "outer", omega[:1] * 1e-3, np.array([CYLINDER.shear_modulus]))
    assert z[0] / -((omega[0] * 1e-3) ** 2) == pytest.approx(CYLINDER.polar_inertia, rel=1e-8)
    lossy = CYLINDER.shear_modulus * (1 + 0.2j) * np.ones(omega.size)
    z, _ = bonded_slice(CYLINDER, "outer", omega, lossy)
    assert np.all(z.imag > 0.0)


def _response(model, frequency_hz):
    h = np.asarray(control.frequency_response(model.ss, 2 * np.pi * frequency_hz).complex)
    return {name: h[i, 0] for i, name in enumerate(model.output_units)}


def _clear_of(frequency_hz, marks, band=0.01):
    """Grid points more than `band` (relative) from every mark."""
    if marks.size == 0:
        return np.ones(frequency_hz.size, dtype=bool)
    return np.all(np.abs(frequency_hz[:, None] / marks[None, :] - 1) > band, axis=1)


def _minima(values):
    a = np.abs(values)
    return np.flatnonzero((a[1:-1] < a[:-2]) & (a[1:-1] < a[2:])) + 1


@pytest.mark.parametrize("case", ["atlas-fire", "disc-shaft-neoprene", "disc-shaft-steel", str(CHAIN)])
def test_default_model_equals_the_exact_reference_within_1e_3(case):
    """Undamped, 1 to 300 Hz, on the points of a 600-point grid more than 1 % from every system resonance
    and from every anti-resonance of the output (where a relative error has no meaning)."""
    c = load_case(case)
    f = np.geomspace(1.0, 300.0, 600)
    g0 = c.propellant.shear_modulus
    exact = exact_response(c.system, c.signals, f, lambda w: np.full(w.shape, g0), UNDAMPED)
    model = _response(full_model(c, "elastic", undamped=True), f)
    resonances = couple(c.system, "elastic", propellant_modes=60).frequency_hz[1:]
    clear = _clear_of(f, resonances)
    checked = [k for k in exact if k == "attach_accel" or k.startswith("propellant_")]
    assert len(checked) == 2 + 3 * len(c.system.attachments)
    for name in checked:
        ok = clear & _clear_of(f, f[_minima(exact[name])])
        error = np.abs(model[name][ok] - exact[name][ok]) / np.abs(exact[name][ok])
        assert error.max() < 1e-3, (name, error.max(), f[ok][error.argmax()])


def test_chain_slices_differ_so_that_a_mix_up_would_fail():
    c = load_case(CHAIN)
    f = np.geomspace(5.0, 300.0, 50)
    g0 = c.propellant.shear_modulus
    exact = exact_response(c.system, c.signals, f, lambda w: np.full(w.shape, g0), UNDAMPED)
    ratio = np.abs(exact["propellant_twist_b"] / exact["propellant_twist_c"])
    assert ratio.max() > 2.0 and ratio.min() < 0.5


def test_damped_model_against_the_exact_reference():
    """A material law both can represent: Kelvin–Voigt propellant (G* = G0 + iω η_v), 5 % at the first
    fixed-interface mode, plus 2 % vehicle modal damping as one physical matrix. Measured 2.4e-3 at worst
    (the propellant twist at 300 Hz, next to the sixth shear mode of the slices); the vehicle response
    1.5e-6."""
    c = load_case("atlas-fire")
    g0 = c.propellant.shear_modulus
    first = shear_modes(c.system.slices[0], 1, "free-pinned").omega[0]
    eta = 0.1 * g0 / first
    damping = Damping(vehicle_ratio=0.02, propellant=KelvinVoigt(eta))
    f = np.geomspace(1.0, 300.0, 300)
    exact = exact_response(c.system, c.signals, f, lambda w: g0 + 1j * w * eta, damping)
    model = _response(full_model(c.with_section("damping", damping), "elastic"), f)
    for name, tolerance in (("attach_accel", 1e-5), ("propellant_interface_torque_36", 1e-4)):
        assert np.abs(model[name] / exact[name] - 1).max() < tolerance
    for station in ("29", "36", "37", "38"):
        name = f"propellant_twist_{station}"
        assert np.abs(model[name] / exact[name] - 1).max() < 3e-3


def test_bore_bond_stress_per_torque():
    """The disc rig bonds at Ri: stress = torque / (2π Ri² l), 196 times the case-bond formula's value."""
    c = load_case("disc-shaft-neoprene")
    f = np.array([20.0, 150.0])
    g0 = c.propellant.shear_modulus
    exact = exact_response(c.system, c.signals, f, lambda w: np.full(w.shape, g0), UNDAMPED)
    model = _response(full_model(c, "elastic", undamped=True), f)
    cyl = c.propellant
    # The model's two outputs come from separate C rows, each with its own round-off: 1e-9 there.
    for h, rtol in ((exact, 1e-12), (model, 1e-9)):
        ratio = h["propellant_interface_shear_stress_disc"] / h["propellant_interface_torque_disc"]
        np.testing.assert_allclose(ratio, 1 / (2 * np.pi * cyl.inner_radius**2 * cyl.length), rtol=rtol)
    assert (cyl.outer_radius / cyl.inner_radius) ** 2 == pytest.approx(196.0)


def test_exact_feedthrough_is_structural():
    """atlas-fire: the input acts at station 24, far from every slice: no output feeds through."""
    for assumption in ("elastic", "viscoelastic", "rigid"):
        for basis in ("fixed-interface", "free-free"):
            d = np.asarray(full_model(load_case("atlas-fire"), assumption, basis=basis).ss.D)
            assert not d.any()
    # An input at the attachment station itself feeds through to its acceleration and bond torque.
    model = full_model(atlas_with_input_at("29"), "elastic")
    d = dict(zip(model.output_units, np.asarray(model.ss.D)[:, 0], strict=True))
    assert d["attach_accel"] > 0 and d["propellant_interface_torque_29"] != 0
    assert d["propellant_interface_torque_36"] == 0.0 and d["attach_angle"] == 0.0
