"""State-space model: eigenvalues, frequency response against a direct solve, limits, damping, bad input."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.coupled.coupling import couple
from modal_model.coupled.damping import UNDAMPED, Coefficients, Damping, KelvinVoigt, LossModulus, ModalRatio
from modal_model.statespace.model import modal_statespace, second_order_model, to_statespace
from tests.helpers import ATLAS_SLICES, CONTRACT_OUTPUTS, direct_response, full_model

ATLAS = load_case("atlas-fire")
NEOPRENE = load_case("disc-shaft-neoprene")
OUTPUTS = CONTRACT_OUTPUTS


def test_signal_names_and_units():
    m = full_model(ATLAS, "elastic")
    assert m.ss.input_labels == ["booster_torque"] and m.ss.output_labels == OUTPUTS
    assert m.output_units["attach_accel"] == "rad/s²" and m.input_units == {"booster_torque": "N·m"}
    disc = full_model(NEOPRENE, "elastic")
    assert disc.ss.input_labels == ["shaker_torque"] and "shaker_angle" in disc.ss.output_labels
    assert m.ss.nstates == 2 * m.omega.size


@pytest.mark.parametrize(
    ("case", "assumption"),
    [(ATLAS, "elastic"), (ATLAS, "viscoelastic"), (ATLAS, "rigid"), (NEOPRENE, "elastic")],
)
def test_undamped_eigenvalues_are_the_system_frequencies(case, assumption):
    m = full_model(case, assumption, undamped=True)
    eig = np.linalg.eigvals(np.asarray(m.ss.A))
    assert np.abs(eig.real).max() < 1e-9 * np.abs(eig).max()
    assert np.sort(np.abs(eig))[:2].max() == 0.0  # the rigid-roll double integrator
    w = np.sort(np.abs(eig.imag))[2::2]
    np.testing.assert_allclose(w, couple(case.system, assumption).omega[1:], rtol=1e-8)


MODELS = [
    (a, b) for a in ("elastic", "viscoelastic", "prony", "rigid") for b in ("fixed-interface", "free-free")
]
# The free-free prony model has 1952 states (40 modes x 4 slices x 10 terms): its own lighter test below.
MODELS.remove(("prony", "free-free"))


@pytest.mark.parametrize(("assumption", "basis"), MODELS)
@pytest.mark.parametrize(
    "output",
    [
        "attach_angle",
        "attach_rate",
        "attach_accel",
        "twist",
        "propellant_interface_torque",
        "propellant_twist_36",
        "propellant_interface_shear_stress_29",
    ],
)
def test_frequency_response_equals_direct_solve(assumption, output, basis):
    m = full_model(ATLAS, assumption, basis=basis)
    omega = 2 * np.pi * np.geomspace(5.0, 300.0, 40)
    h = np.asarray(control.frequency_response(m.ss[OUTPUTS.index(output), 0], omega).complex).reshape(-1)
    ref = direct_response(m.second_order, omega, output)
    scale = np.abs(ref).max()
    if scale == 0.0:  # propellant twist of the rigid propellant
        assert np.abs(h).max() == 0.0
        return
    # Viscoelastic free-free: 5e-8, the limit of a dense double-precision eigensolver for stiffnesses that
    # span eight decades (shear modes up to 2e6 rad/s); tried and measured in docs/VALIDATION.md.
    tolerance = 5e-8 if (assumption, basis) == ("viscoelastic", "free-free") else 1e-8
    assert np.abs(h - ref).max() / scale < tolerance


def test_free_free_prony_frequency_response_equals_direct_solve():
    m = full_model(ATLAS, "prony", basis="free-free")
    omega = 2 * np.pi * np.geomspace(5.0, 300.0, 8)
    outputs = ("attach_accel", "propellant_twist_36")
    rows = [OUTPUTS.index(o) for o in outputs]
    both = np.asarray(control.frequency_response(m.ss[rows, 0], omega).complex)  # one solve per frequency
    for k, output in enumerate(outputs):
        h = both[k].reshape(-1)
        ref = direct_response(m.second_order, omega, output)
        assert np.abs(h - ref).max() / np.abs(ref).max() < 1e-8


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
def test_low_frequency_limit_is_the_whole_vehicle_rigid_body(assumption):
    """Angle per torque → −1/(J_total ω²); the interface torque per torque → J_propellant / J_total."""
    system = ATLAS.system
    j_total = system.vehicle.total_inertia + system.propellant.polar_inertia
    m = full_model(ATLAS, assumption)
    w = np.array([2 * np.pi * 0.01])
    angle = np.asarray(control.frequency_response(m.ss[0, 0], w).complex).reshape(-1)[0]
    assert angle.real * -(w[0] ** 2) * j_total == pytest.approx(1.0, rel=1e-4)
    torque = np.asarray(
        control.frequency_response(m.ss[OUTPUTS.index("propellant_interface_torque"), 0], w).complex
    ).reshape(-1)[0]
    assert torque.real == pytest.approx(system.propellant.polar_inertia / j_total, rel=1e-4)


def test_rigid_assumption_is_the_with_propellant_vehicle_alone():
    m = full_model(ATLAS, "rigid", undamped=True)
    from modal_model.vehicle import vehicle_modes

    np.testing.assert_allclose(
        m.omega, vehicle_modes(ATLAS.system.rigid_vehicle()).omega, rtol=1e-12, atol=1e-9
    )
    for station in ATLAS_SLICES:
        assert not np.asarray(m.ss.C)[OUTPUTS.index(f"propellant_twist_{station}")].any()


def test_light_rayleigh_damping_gives_minus_zeta_omega():
    """C = βK (component coordinates, carried through the bond): poles at −ζω ± iω√(1−ζ²), ζ = βω/2."""
    beta = 2e-6
    model = second_order_model(ATLAS.system, "elastic", ATLAS.signals, UNDAMPED, propellant_modes=10)
    model = dataclasses.replace(model, damping=beta * model.stiffness)
    m = modal_statespace(model, ATLAS.signals, UNDAMPED, {})
    eig = np.linalg.eigvals(np.asarray(m.ss.A))
    eig = eig[eig.imag > 1.0]
    eig = eig[np.argsort(eig.imag)][:20]
    wn = np.abs(eig)
    np.testing.assert_allclose(-eig.real, 0.5 * beta * wn**2, rtol=1e-6)


def test_vehicle_damping_is_the_bare_vehicles_modal_ratio():
    """The vehicle damping matrix gives every elastic mode of the bare vehicle exactly ζ; the rigid
    assumption (propellant inertia added, same structural damping) stays stable and damped."""
    from modal_model.coupled.damping import vehicle_damping_matrix
    from modal_model.vehicle import vehicle_modes

    vehicle = ATLAS.system.vehicle
    c = vehicle_damping_matrix(vehicle, Damping(vehicle_ratio=0.03, discrete_dampers=False))
    modes = vehicle_modes(vehicle)
    modal = modes.shapes @ c @ modes.shapes.T
    np.testing.assert_allclose(
        np.diag(modal)[1:], 2 * 0.03 * modes.omega[1:] * modes.generalized_inertia[1:], rtol=1e-9
    )
    off = modal - np.diag(np.diag(modal))
    assert np.abs(off).max() < 1e-9 * np.abs(modal).max()
    m = to_statespace(ATLAS.system, "rigid", ATLAS.signals, Damping(vehicle_ratio=0.03))
    eig = np.linalg.eigvals(np.asarray(m.ss.A))
    eig = eig[eig.imag > 1.0]
    zeta = -eig.real / np.abs(eig)
    assert np.all(zeta > 0.0) and np.median(zeta) == pytest.approx(0.03, rel=0.2)


def test_damping_options_change_the_poles():
    base = full_model(ATLAS, "elastic", undamped=True)
    system = ATLAS.system
    visco = dataclasses.replace(system.materials.viscoelastic, loss_coefficient=1e3, loss_exponent=1.0)
    with_loss = dataclasses.replace(
        system, materials=dataclasses.replace(system.materials, viscoelastic=visco)
    )
    for damping, sys in (
        (Damping(propellant=ModalRatio(0.05)), system),
        (Damping(propellant=LossModulus()), with_loss),
        (Damping(propellant=KelvinVoigt(300.0)), system),
        (Damping(vehicle_ratio=0.02), system),
    ):
        m = to_statespace(sys, "elastic", ATLAS.signals, damping)
        eig = np.linalg.eigvals(np.asarray(m.ss.A))
        assert eig.real.max() <= 1e-9  # stable (rigid pair at 0)
        assert eig.real.min() < -1.0  # and damped
        assert m.omega.size == base.omega.size
    with pytest.raises(InputError, match="loss_coefficient"):
        to_statespace(system, "elastic", ATLAS.signals, Damping(propellant=LossModulus()))
    coefficients = Damping(propellant=Coefficients((0.0, 3e4, 3e4)))
    m = to_statespace(system, "elastic", ATLAS.signals, coefficients, basis="free-free")
    assert np.linalg.eigvals(np.asarray(m.ss.A)).real.min() < -1.0
    with pytest.raises(InputError, match="free-free basis only"):  # the report's k_n belong to its basis
        to_statespace(system, "elastic", ATLAS.signals, coefficients)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"vehicle_ratio": -0.1}, ">= 0"),
        ({"vehicle_ratio": 1.5}, r"\[0, 1\)"),
        ({"propellant": "lots"}, "must be one of"),
    ],
)
def test_bad_damping(kwargs, fragment):
    with pytest.raises(InputError, match=fragment):
        Damping(**kwargs)
    with pytest.raises(InputError, match=">= 0"):
        Coefficients((-1.0,))


@pytest.mark.parametrize("assumption", ["elastic", "prony", "rigid"])
def test_excluding_the_rigid_roll_leaves_loads_and_removes_exactly_the_rigid_body_motion(assumption):
    """Full model = elastic part + rigid roll: per unit torque the rigid roll turns every station by
    1 / (J s²), J the whole vehicle's roll inertia with the propellant (ρ π L (R0⁴ − Ri⁴) / 2, closed
    form), and twists by nothing; bond torques and stresses are the same physical loads in both forms."""
    full = full_model(ATLAS, assumption)
    elastic = full_model(ATLAS, assumption, rigid_roll="exclude")
    assert elastic.ss.nstates == full.ss.nstates - 2 and elastic.settings["rigid_roll"] == "exclude"
    assert elastic.omega[0] == 0.0 and np.array_equal(elastic.omega, full.omega)
    p = ATLAS.propellant
    propellant = p.density * np.pi * p.length * (p.outer_radius**4 - p.inner_radius**4) / 2
    inertia = ATLAS.vehicle.total_inertia + propellant
    omega = np.geomspace(5.0, 2000.0, 40)
    s = 1j * omega
    h_full = np.asarray(control.frequency_response(full.ss, omega).complex)[:, 0]
    h_elastic = np.asarray(control.frequency_response(elastic.ss, omega).complex)[:, 0]
    stations = {"attach_angle": 2, "attach_rate": 1, "attach_accel": 0, "booster_angle": 2}
    for i, (name, unit) in enumerate(full.output_units.items()):
        difference = h_full[i] - h_elastic[i]
        scale = np.abs(h_full[i]).max()
        if unit in ("N·m", "Pa"):
            assert np.abs(difference).max() <= 1e-9 * scale, name
        elif name in stations:
            rigid = difference * s ** stations[name]
            # 1e-8: python-control's dense solve per frequency of the 704-state prony model (eigenvalues
            # to 1.8e5 rad/s) keeps about 8 digits at 5 rad/s (3.4e-9 measured with one BLAS thread).
            np.testing.assert_allclose(rigid, 1.0 / inertia, rtol=1e-8, err_msg=name)
        else:  # twists: differences of rotations. 1e-8: the full model zeroes the round-off (up to 1e-9)
            # in the rigid roll's couplings to the prony branches, measured 2.9e-9 at 5 rad/s
            assert np.abs(difference).max() <= 1e-8 * scale, name


def test_bad_rigid_roll_option():
    with pytest.raises(InputError, match="rigid_roll"):
        full_model(ATLAS, "elastic", rigid_roll="drop")


def test_the_prony_state_space_is_affine_in_the_inverse_shift_factor():
    """Temperature moves only the Maxwell branches' relaxation times (τ_i a_T): the full state space is
    A0 + A_p / a_T with B, C, D unchanged, exactly (what a model tunable in temperature can rely on)."""
    from modal_model import load_case
    from modal_model.models import full_torsion_model

    case = load_case("atlas-fire")
    wlf = case.materials.prony.wlf
    temperatures = (233.15, 333.15, 271.0)
    systems = [full_torsion_model(case.with_temperature(t), "prony").ss for t in temperatures]
    p = [1.0 / wlf.shift(t) for t in temperatures]
    a = [np.asarray(s.A) for s in systems]
    slope = (a[0] - a[1]) / (p[0] - p[1])
    predicted = a[0] + (p[2] - p[0]) * slope
    assert np.abs(predicted - a[2]).max() <= 1e-12 * np.abs(a[2]).max()
    assert np.abs(slope).max() > 0
    for name in ("B", "C", "D"):
        assert np.array_equal(np.asarray(getattr(systems[0], name)), np.asarray(getattr(systems[2], name)))


def test_the_state_space_is_affine_in_the_damping_ratios_with_no_cross_terms():
    """A damping ratio (the vehicle's, the propellant's) enters the damping matrix, hence A and the rows
    of C that hold accelerations and damper torques, linearly; B and D not at all; and with the
    temperature or the other ratio there is no cross term (what a model tunable in several parameters can
    rely on)."""
    import dataclasses

    from modal_model import load_case
    from modal_model.coupled.damping import ModalRatio
    from modal_model.models import full_torsion_model

    case = load_case("atlas-fire")

    def matrices(law, temperature=None, vehicle=0.02, propellant=0.05):
        damping = dataclasses.replace(case.damping, vehicle_ratio=vehicle, propellant=ModalRatio(propellant))
        sample = case.with_section("damping", damping)
        if temperature is not None:
            sample = sample.with_temperature(temperature)
        ss = full_torsion_model(sample, law).ss
        return {k: np.asarray(getattr(ss, k)) for k in "ABCD"}

    def second_difference(corners):
        (m00, m01), (m10, m11) = corners
        return {k: np.abs(m11[k] - m10[k] - m01[k] + m00[k]).max() / np.abs(m00[k]).max() for k in "AC"}

    for law, first, second in (
        ("elastic", {"vehicle": 0.01}, {"vehicle": 0.04}),
        ("elastic", {"propellant": 0.01}, {"propellant": 0.1}),
    ):  # linear: the midpoint is the mean
        low, high = matrices(law, **first), matrices(law, **second)
        middle = matrices(law, **{k: 0.5 * (first[k] + second[k]) for k in first})
        for k in "ABCD":
            assert np.abs(middle[k] - 0.5 * (low[k] + high[k])).max() <= 1e-12 * np.abs(middle[k]).max()
        assert np.abs(high["A"] - low["A"]).max() > 0 and np.abs(high["C"] - low["C"]).max() > 0
        assert np.array_equal(high["B"], low["B"]) and np.array_equal(high["D"], low["D"])
    corners = [[matrices("elastic", vehicle=v, propellant=p) for p in (0.01, 0.1)] for v in (0.01, 0.04)]
    assert max(second_difference(corners).values()) <= 1e-12
    corners = [[matrices("prony", temperature=t, vehicle=v) for v in (0.01, 0.04)] for t in (250.0, 320.0)]
    assert max(second_difference(corners).values()) <= 1e-12
