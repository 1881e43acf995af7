"""Coupled system: primal vs Lagrange, FE reference, closed forms, report tables, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize

from modal_model import HollowCylinder, InputError, ViscoelasticModulus, load_case
from modal_model.coupled.coupling import StressConstraintWarning, couple
from modal_model.coupled.system import Attachment, PropellantVehicle
from modal_model.propellant.laws import Materials
from modal_model.propellant.shear_modes import bessel_jy
from modal_model.vehicle import Station, TorsionVehicle


@pytest.fixture(scope="module")
def atlas():
    return load_case("atlas-fire").system


@pytest.fixture(scope="module")
def neoprene():
    return load_case("disc-shaft-neoprene").system


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic"])
def test_primal_and_lagrange_agree_on_atlas(atlas, assumption):
    p = couple(atlas, assumption, basis="free-free")
    lg = couple(atlas, assumption, basis="free-free", method="lagrange")
    assert p.rigid.sum() == lg.rigid.sum() == 1
    np.testing.assert_allclose(lg.omega[1:], p.omega[1:], rtol=1e-8)
    # Same shapes (normalization and sign are fixed the same way).
    np.testing.assert_allclose(lg.vehicle_shapes[1:10], p.vehicle_shapes[1:10], atol=1e-6)


def test_primal_and_lagrange_agree_on_the_inner_radius_rig(neoprene):
    p = couple(neoprene, "elastic", basis="free-free", propellant_modes=20)
    lg = couple(neoprene, "elastic", basis="free-free", method="lagrange", propellant_modes=20)
    np.testing.assert_allclose(lg.omega[1:], p.omega[1:], rtol=1e-8)


def ring_system(inertia: float, n_modes: int = 6):
    """A propellant bonded at R0 to a rigid ring (a one-station vehicle)."""
    cyl = HollowCylinder(0.4, 0.12, 1.0, 1750.0, 1.4e6)
    vehicle = TorsionVehicle((Station("ring", 0.0, inertia),), ())
    return cyl, PropellantVehicle(propellant=cyl, vehicle=vehicle, attachments=(Attachment("ring", 1.0),))


def ring_frequencies(cyl: HollowCylinder, inertia: float, n: int) -> np.ndarray:
    """Exact: J ω² θ = 2π R0² l τ(R0) with p = C1, p' − p/r = −λ C2, ω² = λ² G/δ:
    λ J C1(λR0) / (δ R0) + 2π R0² l C2(λR0) = 0, C_k = J2(λRi) Y_k − Y2(λRi) J_k."""

    def f(lam):
        j2, y2 = bessel_jy(2, lam * cyl.inner_radius)
        x = lam * cyl.outer_radius
        c1 = j2 * bessel_jy(1, x)[1] - y2 * bessel_jy(1, x)[0]
        c2 = j2 * bessel_jy(2, x)[1] - y2 * bessel_jy(2, x)[0]
        return (
            lam * inertia * c1 / (cyl.density * cyl.outer_radius)
            + 2 * np.pi * cyl.outer_radius**2 * cyl.length * c2
        )

    grid = np.linspace(0.5, 200.0, 40000)
    values = np.array([f(x) for x in grid])
    roots = [
        optimize.brentq(f, a, b, xtol=1e-14)
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True)
        if fa * fb < 0
    ]
    return np.array(roots[:n]) * cyl.shear_wave_speed


def test_propellant_on_a_rigid_ring_matches_the_exact_bessel_solution():
    """Closed form for the coupled system: the FE reference converges to it, the synthesis from above."""
    cyl, system = ring_system(inertia=30.0)
    exact = ring_frequencies(cyl, 30.0, 5)
    fe = couple(system, "elastic", method="fe", fe_elements=60)
    np.testing.assert_allclose(fe.omega[1:6], exact, rtol=1e-8)
    previous = None
    for n in (10, 20, 40, 80):
        synth = couple(system, "elastic", basis="free-free", propellant_modes=n).omega[1:6]
        error = synth / exact - 1
        assert np.all(error > -1e-12), "the synthesis is a Ritz method: it converges from above"
        if previous is not None:
            assert np.all(error < previous)
        previous = error
    assert previous.max() < 5e-3


def test_synthesis_converges_to_the_fe_reference_from_above(atlas):
    fe = couple(atlas, "elastic", method="fe", fe_elements=40)
    fe_finer = couple(atlas, "elastic", method="fe", fe_elements=60)
    np.testing.assert_allclose(fe.omega[1:9], fe_finer.omega[1:9], rtol=1e-9)  # mesh-converged
    errors = []
    for n in (10, 20, 40):
        e = couple(atlas, "elastic", basis="free-free", propellant_modes=n).omega[1:9] / fe_finer.omega[1:9]
        assert np.all(e - 1 > 0)
        errors.append((e - 1).max())
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 5e-3  # the free-free default, 40 modes per slice


def test_stiff_elastic_propellant_tends_to_rigid(atlas):
    """G0 → ∞: the elastic system's frequencies become the rigid assumption's (vehicle + inertia)."""
    c = atlas.propellant
    stiff = HollowCylinder(c.outer_radius, c.inner_radius, c.length, c.density, c.shear_modulus * 1e6)
    system = PropellantVehicle(propellant=stiff, vehicle=atlas.vehicle, attachments=atlas.attachments)
    np.testing.assert_allclose(
        couple(system, "elastic", propellant_modes=10).omega[1:8],
        couple(atlas, "rigid").omega[1:8],
        rtol=1e-5,
    )


def test_rigid_assumption_is_the_vehicle_with_the_slices_inertia(atlas):
    rigid = couple(atlas, "rigid")
    added = {a.station: s.polar_inertia for a, s in zip(atlas.attachments, atlas.slices, strict=True)}
    assert sum(added.values()) == pytest.approx(atlas.propellant.polar_inertia, rel=1e-12)
    from modal_model.vehicle import vehicle_modes

    np.testing.assert_allclose(rigid.omega, vehicle_modes(atlas.vehicle.with_added_inertia(added)).omega)


def test_constant_storage_modulus_equals_a_stiffer_elastic_propellant(atlas):
    """κ = 0 makes G1 = K1 constant: viscoelastic = elastic with G0 + K1 (FE reference)."""
    c = atlas.propellant
    visco = PropellantVehicle(
        propellant=c,
        vehicle=atlas.vehicle,
        attachments=atlas.attachments,
        materials=Materials(viscoelastic=ViscoelasticModulus(0.5 * c.shear_modulus, 0.0)),
    )
    stiffer = HollowCylinder(c.outer_radius, c.inner_radius, c.length, c.density, 1.5 * c.shear_modulus)
    elastic = PropellantVehicle(propellant=stiffer, vehicle=atlas.vehicle, attachments=atlas.attachments)
    np.testing.assert_allclose(
        couple(visco, "viscoelastic").omega, couple(elastic, "elastic").omega, rtol=1e-9
    )


def test_stress_constraint_warns_and_pins_the_vehicle(atlas):
    with pytest.warns(StressConstraintWarning):
        pinned = couple(atlas, "elastic", basis="free-free", propellant_modes=10, stress_constraint=True)
    index = atlas.vehicle.index
    stations = [index[a.station] for a in atlas.attachments]
    assert pinned.omega[0] == 0.0
    assert np.abs(pinned.vehicle_shapes[1:, stations]).max() < 1e-8
    with pytest.warns(StressConstraintWarning):
        fe = couple(atlas, "elastic", method="fe", fe_elements=20, stress_constraint=True)
        finer = couple(atlas, "elastic", basis="free-free", propellant_modes=40, stress_constraint=True)
    # The pinned system, too, is approached from above by the synthesis.
    coarse_error = pinned.omega[1:5] / fe.omega[1:5] - 1
    fine_error = finer.omega[1:5] / fe.omega[1:5] - 1
    # (mode 1 is the nose branch 39-40 on its soft spring, no propellant in it: exact in both)
    assert np.all(fine_error > -1e-10) and np.all(fine_error[1:] < coarse_error[1:])


# Reproductions: tolerances are what we can honestly claim (docs/VALIDATION.md section 2 and 3).
TABLE_V = {
    "viscoelastic": [252, 382, 511, 696, 742, 886],
    "rigid": [252, 383, 511, 696, 742, 886],
}


@pytest.mark.parametrize("assumption", ["rigid", "viscoelastic"])
def test_table_v_rigid_and_viscoelastic_columns_within_3_percent(atlas, assumption):
    """In the report's free-free basis (the rigid assumption has no propellant basis)."""
    omega = couple(atlas, assumption, basis="free-free").omega[1:7]
    assert np.abs(omega / np.array(TABLE_V[assumption]) - 1).max() < 0.03


def test_the_quasi_elastic_law_depends_on_the_basis(atlas):
    """Eq 2-39 freezes G at each component mode's own frequency, so the answer depends on which modes.

    The elastic propellant (a material law) gives the same system in both bases; the quasi-elastic one does
    not: the first fixed-interface mode (294 rad/s at G0) gets its modulus at 1141 rad/s, the first
    free-free one (407 rad/s) at 2124 rad/s, and the sixth Atlas system frequency falls by 8 %.
    """
    elastic = [
        couple(atlas, "elastic", basis=b, propellant_modes=60).omega[1:7]
        for b in ("fixed-interface", "free-free")
    ]
    np.testing.assert_allclose(elastic[0], elastic[1], rtol=3e-3)  # free-free still converging
    fixed = couple(atlas, "viscoelastic", basis="fixed-interface").omega[1:7]
    free = couple(atlas, "viscoelastic", basis="free-free").omega[1:7]
    np.testing.assert_allclose(fixed[:5], free[:5], rtol=0.03)
    assert fixed[5] < 0.95 * free[5]


def test_table_ii_disc_shaft(neoprene):
    steel = load_case("disc-shaft-steel").system
    f_steel = couple(steel, "elastic").frequency_hz[1:3]
    assert f_steel[0] == pytest.approx(266.0, rel=2e-3)  # the fit that places the disc
    assert f_steel[1] == pytest.approx(741.7, rel=0.08)  # prediction; 7 % gap, see VALIDATION
    f_neo = couple(neoprene, "elastic").frequency_hz
    # Our mode 1 (28-30 Hz, bore region and shaft against the rim) is not in Table II.
    assert f_neo[1] < 40.0
    np.testing.assert_allclose(f_neo[2:8], [100, 162, 224, 286, 348, 399], rtol=0.04)


def test_unknown_assumption_and_missing_constants(neoprene):
    with pytest.raises(InputError, match="unknown assumption"):
        couple(neoprene, "plastic")
    with pytest.raises(InputError, match="viscoelastic needs"):
        couple(neoprene, "viscoelastic")
    with pytest.raises(InputError, match="elastic propellant only"):
        couple(load_case("atlas-fire").system, "viscoelastic", method="fe")


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"attachments": (Attachment("nowhere", 1.0),)}, "unknown vehicle station"),
        ({"attachments": (Attachment("ring", 0.5),)}, "add up to 1"),
        ({"attachment_radius": "middle"}, "'outer' or 'inner'"),
        ({"attachments": ()}, "at least one"),
    ],
)
def test_bad_system_is_rejected(kwargs, fragment):
    cyl, system = ring_system(10.0)
    args = {"propellant": cyl, "vehicle": system.vehicle, "attachments": system.attachments}
    args.update(kwargs)
    with pytest.raises(InputError, match=fragment):
        PropellantVehicle(**args)
