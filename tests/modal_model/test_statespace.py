"""State-space model: eigenvalues, frequency response against a direct solve, limits, damping, bad input."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

from modal_model import InputError, load_case
from modal_model.coupling import couple
from modal_model.damping import UNDAMPED, Damping
from modal_model.statespace import reduce, second_order_model, to_statespace
from tests.conftest import ATLAS_SLICES, CONTRACT_OUTPUTS

ATLAS = load_case("atlas-fire")
NEOPRENE = load_case("disc-shaft-neoprene")
OUTPUTS = CONTRACT_OUTPUTS


def test_signal_names_and_units():
    m = ATLAS.statespace("elastic")
    assert m.ss.input_labels == ["booster_torque"] and m.ss.output_labels == OUTPUTS
    assert m.output_units["attach_accel"] == "rad/s^2" and m.input_units == {"booster_torque": "N*m"}
    disc = NEOPRENE.statespace("elastic")
    assert disc.ss.input_labels == ["shaker_torque"] and "shaker_angle" in disc.ss.output_labels
    assert m.ss.nstates == 2 * m.omega.size


@pytest.mark.parametrize(
    ("case", "assumption"),
    [(ATLAS, "elastic"), (ATLAS, "viscoelastic"), (ATLAS, "rigid"), (NEOPRENE, "elastic")],
)
def test_undamped_eigenvalues_are_the_system_frequencies(case, assumption):
    m = case.statespace(assumption, undamped=True)
    eig = np.linalg.eigvals(np.asarray(m.ss.A))
    assert np.abs(eig.real).max() < 1e-9 * np.abs(eig).max()
    assert np.sort(np.abs(eig))[:2].max() == 0.0  # the rigid-roll double integrator
    w = np.sort(np.abs(eig.imag))[2::2]
    np.testing.assert_allclose(w, couple(case.system, assumption).omega[1:], rtol=1e-8)


def direct_response(model, omega, output):
    """Solve [[K − ω²M + iωC + K_relax(ω), Gᵀ], [G, 0]] [z; μ] = [f; 0] in component coordinates (no null
    space, no modes, the prony branches as complex stiffness), symmetrically equilibrated: the viscoelastic
    stiffnesses span eight decades."""
    n, n_c = model.mass.shape[0], model.constraint.shape[0]
    spec = model.outputs[output]
    # ("sum", terms, input gains) or (kind, row): a sum of kinds plus the unit input's own share
    terms, gain = (spec[1], spec[2][0]) if spec[0] == "sum" else (((spec[0], spec[1]),), 0.0)
    out = []
    for w in omega:
        big = np.zeros((n + n_c, n + n_c), dtype=complex)
        big[:n, :n] = model.stiffness - w**2 * model.mass + 1j * w * model.damping
        for tau, k in model.relaxation:  # a Maxwell branch: k iωτ / (1 + iωτ) on its coordinates
            big[:n, :n] += (np.diag(k) if k.ndim == 1 else k) * 1j * w * tau / (1 + 1j * w * tau)
        big[:n, n:] = model.constraint.T
        big[n:, :n] = model.constraint
        d = np.ones(n + n_c)
        d[:n] = 1.0 / np.sqrt(np.abs(np.diag(big)[:n]))
        if n_c:
            d[n:] = 1.0 / np.abs(big[n:, :n] * d[:n]).max(axis=1)
        rhs = np.concatenate([model.force[:, 0], np.zeros(n_c)])
        z = d[:n] * np.linalg.solve(d[:, None] * big * d[None, :], d * rhs)[:n]
        factor = {"angle": 1.0, "rate": 1j * w, "accel": -(w**2)}
        out.append(sum(factor[kind] * (row @ z) for kind, row in terms) + gain)
    return np.array(out)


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
    m = ATLAS.statespace(assumption, basis=basis)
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
    m = ATLAS.statespace("prony", basis="free-free")
    omega = 2 * np.pi * np.geomspace(5.0, 300.0, 8)
    for output in ("attach_accel", "propellant_twist_36"):
        h = np.asarray(control.frequency_response(m.ss[OUTPUTS.index(output), 0], omega).complex).reshape(-1)
        ref = direct_response(m.second_order, omega, output)
        assert np.abs(h - ref).max() / np.abs(ref).max() < 1e-8


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony", "rigid"])
def test_low_frequency_limit_is_the_whole_vehicle_rigid_body(assumption):
    """Angle per torque → −1/(J_total ω²); the interface torque per torque → J_propellant / J_total."""
    system = ATLAS.system
    j_total = system.vehicle.total_inertia + system.propellant.polar_inertia
    m = ATLAS.statespace(assumption)
    w = np.array([2 * np.pi * 0.01])
    angle = np.asarray(control.frequency_response(m.ss[0, 0], w).complex).reshape(-1)[0]
    assert angle.real * -(w[0] ** 2) * j_total == pytest.approx(1.0, rel=1e-4)
    torque = np.asarray(
        control.frequency_response(m.ss[OUTPUTS.index("propellant_interface_torque"), 0], w).complex
    ).reshape(-1)[0]
    assert torque.real == pytest.approx(system.propellant.polar_inertia / j_total, rel=1e-4)


def test_rigid_assumption_is_the_with_propellant_vehicle_alone():
    m = ATLAS.statespace("rigid", undamped=True)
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
    m = reduce(model, ATLAS.signals, "elastic", UNDAMPED, {})
    eig = np.linalg.eigvals(np.asarray(m.ss.A))
    eig = eig[eig.imag > 1.0]
    eig = eig[np.argsort(eig.imag)][:20]
    wn = np.abs(eig)
    np.testing.assert_allclose(-eig.real, 0.5 * beta * wn**2, rtol=1e-6)


def test_vehicle_damping_is_the_bare_vehicles_modal_ratio():
    """The vehicle damping matrix gives every elastic mode of the bare vehicle exactly ζ; the rigid
    assumption (propellant inertia added, same structural damping) stays stable and damped."""
    from modal_model.damping import vehicle_damping_matrix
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
    base = ATLAS.statespace("elastic", undamped=True)
    system = ATLAS.system
    with_loss = dataclasses.replace(
        system, viscoelastic=dataclasses.replace(system.viscoelastic, loss_coefficient=1e3, loss_exponent=1.0)
    )
    for damping, sys in (
        (Damping(propellant="ratio", propellant_ratio=0.05), system),
        (Damping(propellant="loss-modulus"), with_loss),
        (Damping(propellant="kelvin-voigt", propellant_viscosity=300.0), system),
        (Damping(vehicle_ratio=0.02), system),
    ):
        m = to_statespace(sys, "elastic", ATLAS.signals, damping)
        eig = np.linalg.eigvals(np.asarray(m.ss.A))
        assert eig.real.max() <= 1e-9  # stable (rigid pair at 0)
        assert eig.real.min() < -1.0  # and damped
        assert m.omega.size == base.omega.size
    with pytest.raises(InputError, match="loss_coefficient"):
        to_statespace(system, "elastic", ATLAS.signals, Damping(propellant="loss-modulus"))
    coefficients = Damping(propellant="coefficients", propellant_coefficients=(0.0, 3e4, 3e4))
    m = to_statespace(system, "elastic", ATLAS.signals, coefficients, basis="free-free")
    assert np.linalg.eigvals(np.asarray(m.ss.A)).real.min() < -1.0
    with pytest.raises(InputError, match="free-free modes"):  # the report's k_n belong to its basis
        to_statespace(system, "elastic", ATLAS.signals, coefficients)


def test_truncation_keeps_the_lowest_modes_and_its_static_effect_is_small():
    full = ATLAS.statespace("elastic")
    cut = ATLAS.statespace("elastic", max_modes=20)
    assert cut.ss.nstates == 40
    np.testing.assert_allclose(cut.omega, full.omega[:20])
    w = np.array([2 * np.pi * 0.5])
    twist_full = np.asarray(control.frequency_response(full.ss[4, 0], w).complex).reshape(-1)[0]
    twist_cut = np.asarray(control.frequency_response(cut.ss[4, 0], w).complex).reshape(-1)[0]
    assert 0 < abs(twist_cut / twist_full - 1) < 0.05  # residual flexibility of the dropped modes
    by_cutoff = ATLAS.statespace("elastic", cutoff_hz=60.0)
    assert np.all(by_cutoff.omega[1:] / (2 * np.pi) <= 60.0) and by_cutoff.omega[0] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [({"max_modes": 0}, "at least 1 mode"), ({"cutoff_hz": -1.0}, "> 0 Hz")],
)
def test_bad_truncation(kwargs, fragment):
    with pytest.raises(InputError, match=fragment):
        ATLAS.statespace("rigid", **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"vehicle_ratio": -0.1}, ">= 0"),
        ({"vehicle_ratio": 1.5}, r"\[0, 1\)"),
        ({"propellant": "lots"}, "unknown"),
        ({"propellant_coefficients": (-1.0,)}, ">= 0"),
    ],
)
def test_bad_damping(kwargs, fragment):
    with pytest.raises(InputError, match=fragment):
        Damping(**kwargs)


@pytest.mark.parametrize("assumption", ["elastic", "prony", "rigid"])
def test_excluding_the_rigid_roll_leaves_loads_and_removes_exactly_the_rigid_body_motion(assumption):
    """Full model = elastic part + rigid roll: per unit torque the rigid roll turns every station by
    1 / (J s²), J the whole vehicle's roll inertia with the propellant (ρ π L (R0⁴ − Ri⁴) / 2, closed
    form), and twists by nothing; bond torques and stresses are the same physical loads in both forms."""
    full = ATLAS.statespace(assumption)
    elastic = ATLAS.statespace(assumption, rigid_roll="exclude")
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
        if unit in ("N*m", "Pa"):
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
    with pytest.raises(InputError, match="--rigid-roll"):
        ATLAS.statespace("elastic", rigid_roll="drop")
