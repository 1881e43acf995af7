"""The causal (Prony) propellant: the material, the fit, the temperature shift, the state-space model against
independent references (exact Bessel response, a hand-derived standard linear solid, relaxed and glassy
limits), passivity, bad input."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modal_model import InputError, load_case
from modal_model.coupled.damping import UNDAMPED, Damping, KelvinVoigt
from modal_model.coupled.system import Attachment, PropellantVehicle
from modal_model.propellant.laws import Materials
from modal_model.propellant.prony import WLF, PronyMaterial, PronySeries, fit_prony
from modal_model.propellant.shear_modes import HollowCylinder, shear_modes
from modal_model.statespace.dynamic_stiffness import exact_response
from modal_model.statespace.model import to_statespace
from modal_model.statespace.ports import Signals
from modal_model.vehicle import Station, TorsionVehicle

CHAIN = Path(__file__).parents[1] / "cases" / "chain.toml"
SERIES = PronySeries(2e5, (1e6, 3e6, 5e5), (1e-3, 2e-2, 0.3))


def with_series(system: PropellantVehicle, series: PronySeries) -> PropellantVehicle:
    """The system with its propellant's Prony series replaced (no temperature shift)."""
    return dataclasses.replace(system, materials=Materials(prony=PronyMaterial(series)))


def test_material_limits_and_relaxation():
    assert SERIES.glassy_modulus == pytest.approx(4.7e6)
    assert SERIES.complex_modulus(1e-9).real == pytest.approx(2e5, rel=1e-6)  # relaxed
    assert SERIES.complex_modulus(1e9).real == pytest.approx(4.7e6, rel=1e-5)  # glassy
    assert SERIES.relaxation(0.0) == pytest.approx(4.7e6) and SERIES.relaxation(1e3) == pytest.approx(2e5)
    w = np.geomspace(0.1, 1e5, 50)
    assert np.all(SERIES.complex_modulus(w).imag > 0)  # dissipates at every frequency
    shifted = SERIES.shifted(10.0)
    np.testing.assert_allclose(shifted.complex_modulus(w / 10.0), SERIES.complex_modulus(w), rtol=1e-12)


def test_fit_returns_known_terms():
    """Storage and loss data generated from terms on the fit's own time grid: the same G*(ω) to 1e-6."""
    band = (1.0, 1000.0)
    probe = fit_prony(np.geomspace(*band, 50), np.ones(50), band_hz=band, terms_per_decade=1.0)
    grid = np.geomspace(
        1 / (2 * np.pi * band[1] * 10**0.5), 1 / (2 * np.pi * band[0] / 10**0.5), round(1.0 * 4) + 1
    )
    truth = PronySeries(3e5, (2e6, 0.0, 7e5, 0.0, 1e5)[: grid.size], tuple(grid))
    f = np.geomspace(*band, 80)
    g = truth.complex_modulus(2 * np.pi * f)
    fit = fit_prony(f, g.real, g.imag, terms_per_decade=1.0, source="synthetic")
    assert probe.series.n_terms >= 1
    w = 2 * np.pi * f
    assert np.abs(fit.series.complex_modulus(w) / g - 1).max() < 1e-6
    assert fit.storage_error < 1e-6 and fit.loss_error < 1e-6


def test_the_reports_storage_law_implies_a_large_loss():
    """Fitted to G0 + K1 ω alone (atlas-fire), the causal material's tan δ is 2 to 3.3 in the chug band:
    the report's 'loss is small' and its storage law cannot both hold (Kramers–Kronig)."""
    material = load_case("atlas-fire").materials.prony
    fit = material.fit
    assert fit.loss is None and fit.storage_error < 1e-3  # the law is matched, the loss follows from it
    g = material.reference.complex_modulus(2 * np.pi * np.array([10.0, 40.0, 160.0]))
    assert np.all(g.imag / g.real > 1.5)


def test_wlf_shift():
    wlf = WLF(5.94, 151.6, 298.15, (233.15, 333.15))
    assert wlf.shift(298.15) == 1.0
    assert wlf.shift(253.15) > 100.0 > 1.0 > wlf.shift(323.15)  # colder: slower relaxation
    with pytest.raises(InputError, match="outside the WLF data range"):
        wlf.shift(373.15)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"moduli": (-1.0,), "times": (1.0,)}, "modulus"),
        ({"moduli": (1.0,), "times": (-1.0,)}, "time"),
        ({"moduli": (), "times": ()}, "at least one term"),
        ({"long_term_modulus": -5.0}, "long_term_modulus"),
    ],
)
def test_bad_series(kwargs, fragment):
    args = {"long_term_modulus": 1.0, "moduli": (1.0,), "times": (1.0,)} | kwargs
    with pytest.raises(InputError, match=fragment):
        PronySeries(**args)


def test_bad_fit_input():
    f = np.geomspace(1, 100, 10)
    with pytest.raises(InputError, match="low < high"):
        fit_prony(f, np.ones(10), band_hz=(50.0, 5.0))
    with pytest.raises(InputError, match="strictly increasing"):
        fit_prony(f[::-1], np.ones(10))


def _ring(series: PronySeries, inertia: float) -> tuple[PropellantVehicle, HollowCylinder]:
    cyl = HollowCylinder(0.4, 0.12, 1.0, 1750.0, 1.4e6)
    ring = TorsionVehicle((Station("ring", 0.0, inertia),), ())
    material = Materials(prony=PronyMaterial(series))
    return PropellantVehicle(
        propellant=cyl, vehicle=ring, attachments=(Attachment("ring", 1.0),), materials=material
    ), cyl


def test_one_term_is_a_standard_linear_solid():
    """With the bond held (a ring 1e9 times heavier) each fixed-interface mode is a mass on a standard linear
    solid: M s² + K∞ + K_g τ s / (1 + τ s) = 0, i.e. M τ s³ + M s² + (K∞ + K_g) τ s + K∞ = 0 by hand; the
    model's poles contain its roots for the first mode (K∞ = M ω_e² G∞/G0, K_g = M ω_e² g/G0)."""
    series = PronySeries(1.0e6, (2.8e6,), (2e-3,))
    system, cyl = _ring(series, 1e9)
    model = to_statespace(system, "prony", Signals("ring"), UNDAMPED)
    poles = np.linalg.eigvals(np.asarray(model.ss.A))
    first = shear_modes(cyl, 1, "free-pinned")
    m, w_e = first.generalized_mass[0], first.omega[0]
    k_inf, k_g, tau = m * w_e**2 * 1.0e6 / cyl.shear_modulus, m * w_e**2 * 2.8e6 / cyl.shear_modulus, 2e-3
    for root in np.roots([m * tau, m, (k_inf + k_g) * tau, k_inf]):
        assert np.min(np.abs(poles - root)) < 1e-6 * abs(root)


@settings(max_examples=10, deadline=None)
@given(
    long_term=st.floats(0.0, 3e6),
    moduli=st.lists(st.floats(0.0, 5e6), min_size=1, max_size=3),
    log_times=st.lists(st.floats(-4.0, 0.0), min_size=3, max_size=3),
)
def test_every_non_negative_series_is_passive(long_term, moduli, log_times):
    if long_term + sum(moduli) <= 1e3:
        return  # no material
    series = PronySeries(long_term, tuple(moduli), tuple(10.0**t for t in log_times[: len(moduli)]))
    case = load_case(CHAIN)
    system = with_series(case.system, series)
    model = to_statespace(system, "prony", case.signals, UNDAMPED, propellant_modes=4)
    poles = np.linalg.eigvals(np.asarray(model.ss.A))
    assert poles.real.max() <= 1e-9 * np.abs(poles).max()


@pytest.mark.parametrize("case", ["atlas-fire", str(CHAIN), "disc-shaft-neoprene"])
def test_prony_model_equals_the_exact_reference(case):
    """1 to 300 Hz, every point (the material's own loss keeps the resonances finite): within 1e-3 of the
    closed-form Bessel response with the same G*(ω), vehicle damping included."""
    c = load_case(case)
    system = c.system if c.system.materials.prony is not None else with_series(c.system, SERIES)
    f = np.geomspace(1.0, 300.0, 200)
    damping = Damping(vehicle_ratio=c.damping.vehicle_ratio)
    law = system.law("prony")
    exact = exact_response(
        system, c.signals, f, lambda w: law.complex_modulus(w, c.propellant.shear_modulus), damping
    )
    model = to_statespace(system, "prony", c.signals, damping)
    h = np.asarray(control.frequency_response(model.ss, 2 * np.pi * f).complex)
    for i, name in enumerate(model.output_units):
        if name == "attach_accel" or name.startswith("propellant_"):
            assert np.abs(h[i, 0] / exact[name] - 1).max() < 1e-3, name


def test_step_response_is_glassy_first_and_relaxed_at_last():
    """A torque step on the chain with one slow term (τ = 2 s): for t << τ the propellant twist follows the
    elastic model with the glassy modulus, for t >> τ the one with the relaxed modulus (both their own
    exact ZOH runs; vehicle damping lets the vibration die out)."""
    from modal_model.statespace.zoh import ZohStepper

    case = load_case(CHAIN)
    g0 = case.propellant.shear_modulus
    series = PronySeries(g0, (2.0 * g0,), (2.0,))
    damping = Damping(vehicle_ratio=0.05, propellant=KelvinVoigt(0.0))

    def run(system, assumption, h, n):
        m = to_statespace(system, assumption, case.signals, damping)
        stepper = ZohStepper(*(np.asarray(x, dtype=float) for x in (m.ss.A, m.ss.B, m.ss.C, m.ss.D)))
        return stepper.simulate(np.ones(n), h)[:, list(m.output_units).index("propellant_twist_c")]

    def elastic(modulus):
        cyl = dataclasses.replace(case.propellant, shear_modulus=modulus)
        return dataclasses.replace(case.system, propellant=cyl)

    prony = with_series(case.system, series)
    short = run(prony, "prony", 1e-4, 300)  # 30 ms
    glassy = run(elastic(3.0 * g0), "elastic", 1e-4, 300)
    assert np.abs(short - glassy).max() < 0.03 * np.abs(glassy).max()
    long = run(prony, "prony", 5e-2, 1000)  # 50 s = 25 τ
    relaxed = run(elastic(g0), "elastic", 5e-2, 1000)
    assert long[-1] == pytest.approx(relaxed[-1], rel=1e-3)
    stiff = run(elastic(3.0 * g0), "elastic", 5e-2, 1000)
    assert long[-1] / stiff[-1] == pytest.approx(3.0, rel=1e-3)  # twist under acceleration goes as 1/G
