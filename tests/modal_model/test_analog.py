"""The propellant's equivalent mechanical model against closed forms: the free-pinned Bessel roots, the
slice's polar inertia, the exact bonded-annulus dynamic stiffness (elastic and Prony), and a rigid vehicle
carrying the oscillators in python-control against the state space."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from scipy import optimize, special

from modal_model import load_case
from modal_model.coupled.analog import mechanical_analog
from modal_model.coupled.assembly import assemble
from modal_model.statespace.dynamic_stiffness import bonded_slice


def free_pinned_roots(inner: float, outer: float, count: int) -> np.ndarray:
    """k with J2(k Ri) Y1(k R0) − Y2(k Ri) J1(k R0) = 0: the face at Ri free, the bond at R0 held."""

    def f(k):
        return special.jv(2, k * inner) * special.yv(1, k * outer) - special.yv(2, k * inner) * special.jv(
            1, k * outer
        )

    grid = np.linspace(1e-3, 60.0 * count / outer, 40000)
    values = f(grid)
    brackets = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    roots = [optimize.brentq(f, grid[i], grid[i + 1], xtol=1e-15) for i in brackets]
    return np.array([r for r in roots if abs(f(r)) < 1e-6])[:count]


def test_oscillators_are_the_free_pinned_modes_and_sum_to_the_slice():
    case = load_case("atlas-fire")
    system = case.system
    cylinder = system.slices[0]
    analog = mechanical_analog(system, "elastic", propellant_modes=12)
    first = analog.slices()[0]
    k = free_pinned_roots(cylinder.inner_radius, cylinder.outer_radius, 12)
    exact = k * math.sqrt(cylinder.shear_modulus / cylinder.density)
    ours = np.array([2 * math.pi * m.frequency_hz for m in first.oscillators])
    np.testing.assert_allclose(ours, exact, rtol=1e-9)
    polar = (
        math.pi
        / 2
        * cylinder.density
        * cylinder.length
        * (cylinder.outer_radius**4 - cylinder.inner_radius**4)
    )
    assert first.slice_inertia == pytest.approx(polar, rel=1e-12)
    total = first.residual_inertia + sum(m.inertia for m in first.oscillators)
    assert total == pytest.approx(polar, rel=1e-9)
    assert all(m.inertia > 0 for m in first.oscillators) and first.residual_inertia > 0


def test_the_residual_vanishes_as_modes_grow():
    system = load_case("atlas-fire").system
    residual = [
        mechanical_analog(system, "elastic", propellant_modes=n).slices()[0].residual_inertia
        for n in (6, 12, 24)
    ]
    assert residual[0] > residual[1] > residual[2] > 0
    rate = math.log(residual[1] / residual[2]) / math.log(2)
    assert rate > 0.8  # m_n ~ n^-2, so the residual ~ 1/N (observed 0.996 from 12 to 24 modes)


@pytest.mark.parametrize("law", ["elastic", "prony"])
def test_dynamic_stiffness_converges_to_the_bonded_annulus(law):
    system = load_case("atlas-fire").system
    cylinder = system.slices[0]
    f = np.geomspace(2.0, 150.0, 60)
    omega = 2 * np.pi * f
    modulus = system.law(law).complex_modulus(omega, system.propellant.shear_modulus)
    exact, _ = bonded_slice(cylinder, system.attachment_radius, omega, modulus)
    errors = []
    for n in (6, 24):
        analog = mechanical_analog(system, law, propellant_modes=n).slices()[0]
        z = analog.dynamic_stiffness(omega, dashpots=False)
        errors.append(np.max(np.abs(z - exact) / np.abs(exact)))
    assert errors[1] < errors[0] / 10 and errors[1] < 5e-3, errors


def test_the_analog_equals_the_coupled_model_it_came_from():
    """Same modes, same system: the analog's driving-point stiffness against the condensed Craig–Bampton
    model of the slice to round-off."""
    system = load_case("atlas-fire").system
    model = assemble(system, "elastic", "fixed-interface", residual=False)
    analog = mechanical_analog(system, "elastic").slices()[0]
    n = len(system.vehicle.stations)
    station = system.vehicle.index[analog.station]
    block = [k for k in range(n, model.size) if model.mass[station, k] != 0.0]
    omega = 2 * np.pi * np.array([10.0, 40.0, 80.0])
    l_row = model.mass[station, block]
    mu, kk = np.diag(model.mass)[block], np.diag(model.stiffness)[block]
    modal = np.sum(l_row**2 / (kk - omega[:, None] ** 2 * mu), axis=1)
    cb = -(omega**2) * analog.slice_inertia - omega**4 * modal
    np.testing.assert_allclose(analog.dynamic_stiffness(omega, dashpots=False), cb, rtol=1e-12)


def test_a_rigid_vehicle_with_the_oscillators_in_python_control(tmp_path):
    """A one-station vehicle carrying the analog, built as a plain second-order system in python-control,
    has the roll response of lvtorsion's state space (the six-DOF simulation's view)."""
    text = (
        '[propellant]\nouter_radius = "0.5 m"\ninner_radius = "0.15 m"\nlength = "1.2 m"\n'
        'density = "1750 kg/m^3"\nshear_modulus = "1.4 MPa"\n[vehicle]\ninput_station = "case"\n'
        'stations = [{ name = "case", x = "0 m", inertia = "60 kg*m^2" }]\nsprings = []\n'
        '[coupling]\nstations = ["case"]\n[damping]\nvehicle_ratio = 0.02\npropellant = "ratio"\n'
        "propellant_ratio = 0.05\n"
    )
    (tmp_path / "rigid.toml").write_text(text)
    case = load_case(tmp_path / "rigid.toml")
    from tests.helpers import full_model

    model = full_model(case, "elastic")
    analog = mechanical_analog(case.system, "elastic", damping=case.damping, residual=True)
    m, k, c = analog.matrices()
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    b = np.zeros((2 * n, 1))
    b[n:, 0] = np.linalg.solve(m, np.eye(n)[:, 0])
    sys6 = control.ss(a, b, np.eye(n, 2 * n)[:1], 0)
    w = 2 * np.pi * np.array([5.0, 30.0, 46.0, 90.0])
    ours = control.frequency_response(sys6, w).complex.ravel()
    index = [o.name for o in model.outputs].index("booster_angle")
    theirs = control.frequency_response(model.ss[index, 0], w).complex.ravel()
    np.testing.assert_allclose(ours, theirs, rtol=1e-8)


def test_a_grain_gives_its_multi_station_form_equal_to_its_model():
    system = load_case("atlas-fire").with_coupling_model("continuum").system
    grain = mechanical_analog(system, "elastic")
    model = assemble(system, "elastic", "fixed-interface", residual=False)
    n = len(system.vehicle.stations)
    at = [system.vehicle.index[s] for s in grain.stations]
    w = 2 * np.pi * 30.0
    z = model.stiffness - w**2 * model.mass
    condensed = z[:n, :n] - z[:n, n:] @ np.linalg.solve(z[n:, n:], z[n:, :n])
    bare = system.vehicle.stiffness_matrix() - w**2 * system.vehicle.mass_matrix()
    np.testing.assert_allclose(
        grain.dynamic_stiffness(w),
        (condensed - bare)[np.ix_(at, at)],
        rtol=1e-8,
        atol=1e-6 * np.abs(condensed).max(),
    )
