"""The grain as a continuum (axisymmetric FE, Craig–Bampton) against closed forms; in the coupled model."""

from __future__ import annotations

import copy
import dataclasses
import itertools

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.linalg import splu

from modal_model import InputError, load_case
from modal_model.case import case_from_document, read_document
from modal_model.coupled.assembly import assemble, undamped_modes
from modal_model.coupled.system import Attachment, PropellantVehicle
from modal_model.grain.continuum import BoreProfile, Grain, craig_bampton, fixed_face_modes, grain_mesh
from modal_model.propellant.shear_modes import HollowCylinder, shear_modes
from modal_model.statespace.dynamic_stiffness import bonded_slice
from modal_model.vehicle import Spring, Station, TorsionVehicle
from tests.helpers import direct_response, full_model

ATLAS = load_case("atlas-fire")
CYL = ATLAS.propellant


def uniform(axial_stiffness: float = 1.0) -> Grain:
    return Grain(
        CYL.outer_radius, BoreProfile.uniform(CYL.inner_radius, CYL.length), CYL.density, CYL.shear_modulus,
        axial_stiffness,
    )  # fmt: skip


def closed_form(n: int) -> np.ndarray:
    """ω² = (G/δ)(λ_n² + (mπ/L)²), λ_n the exact free-pinned Bessel roots: the lowest n."""
    c2 = CYL.shear_modulus / CYL.density
    lam = shear_modes(CYL, 6, "free-pinned").omega / np.sqrt(c2)
    w = [np.sqrt(c2 * (ln**2 + (m * np.pi / CYL.length) ** 2)) for ln in lam for m in range(40)]
    return np.sort(w)[:n]


def test_fixed_face_modes_converge_to_the_closed_form_at_the_p2_rate():
    """Uniform grain, bonded face held, free bore and ends: the first 8 modes (radial order 0 with axial
    orders 0-7 here) against the Bessel closed form, halving h four times: the error falls 11-15x per
    halving (h⁴ for quadratic elements), to 7e-6."""
    exact = closed_form(8)
    errors = []
    for radial in (2, 4, 8, 16):
        fe = grain_mesh(uniform(), radial_elements=radial)
        omega, shapes = fixed_face_modes(fe, 8)
        errors.append(np.abs(omega / exact - 1).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-5 and np.all(rates > 3.4), (errors, rates)
    assert np.abs(shapes[fe.bonded]).max() == 0.0 and np.abs(shapes).max() > 0.0


def _condensed(mass, stiffness, omega):
    """The dynamic stiffness at coordinate 0 with the others free: Z = D00 − D0r Drr⁻¹ Dr0, D = K − ω²M
    (dense or sparse matrices)."""
    out = []
    for w in omega:
        d = stiffness - w**2 * mass
        if sparse.issparse(d):
            d = d.tocsc()
            column, row = d[1:, 0].toarray().ravel(), d[0, 1:].toarray().ravel()
            out.append(d[0, 0] - row @ splu(d[1:, 1:]).solve(column))
        else:
            out.append(d[0, 0] - d[0, 1:] @ np.linalg.solve(d[1:, 1:], d[1:, 0]))
    return np.array(out)


def test_one_rigid_ring_is_the_exact_slice():
    """A uniform grain bonded to one rigid ring along its whole length: the FE's dynamic stiffness at the
    ring (no modes: the whole FE condensed) against the exact Bessel one of one slice of the full length,
    away from its resonances: FE accuracy, h⁴ (4.5e-10 at 30 rad/s on the finest mesh)."""
    w = np.array([30.0, 120.0, 200.0, 420.0])
    exact, _ = bonded_slice(CYL, "outer", w, np.full(w.size, CYL.shear_modulus))
    errors = []
    for radial in (4, 8, 16):
        fe = grain_mesh(uniform(), radial_elements=radial)
        inner = np.setdiff1d(np.arange(fe.n_dofs), fe.bonded)
        rows = np.concatenate([fe.bonded, inner])
        columns = np.concatenate([np.zeros(fe.bonded.size, dtype=int), 1 + np.arange(inner.size)])
        tie = sparse.csr_matrix((np.ones(rows.size), (rows, columns)), shape=(fe.n_dofs, 1 + inner.size))
        k, m = (tie.T @ fe.stiffness @ tie).tocsc(), (tie.T @ fe.mass @ tie).tocsc()
        errors.append(np.abs(_condensed(m, k, w) / exact - 1))
    errors = np.array(errors)
    assert errors[-1].max() < 1e-4 and np.all(errors[1] / errors[2] > 10.0), errors


def test_craig_bampton_with_residual_vectors_converges_in_modes():
    """The same ring through the reduction: the residual vector gives the static flexibility of the
    dropped modes (FE accuracy at low frequency with 4 modes); more modes reach higher frequencies."""
    w = np.array([30.0, 120.0, 200.0])
    exact, _ = bonded_slice(CYL, "outer", w, np.full(w.size, CYL.shear_modulus))
    fe = grain_mesh(uniform())
    plain = craig_bampton(fe, ("ring",), np.array([0.0]), 4, residual=False)
    with_residual = craig_bampton(fe, ("ring",), np.array([0.0]), 4)
    e_plain = np.abs(_condensed(plain.mass, plain.stiffness, w) / exact - 1)
    e_res = np.abs(_condensed(with_residual.mass, with_residual.stiffness, w) / exact - 1)
    assert e_res.max() < 1e-4 and np.all(e_res < 0.01 * e_plain), (e_plain, e_res)


def test_constraint_modes_statics():
    """A unit rotation of one station, the others held: the grain's static station stiffness is symmetric
    (reciprocity), its rows sum to zero (a common rotation strains nothing), it is positive semi-definite
    with exactly one zero eigenvalue, and neighbours couple most; the station-block mass is the grain's
    polar inertia in total."""
    x = np.array([0.0, 0.5, 1.0, CYL.length])
    red = craig_bampton(grain_mesh(uniform(), breaks=x), ("a", "b", "c", "d"), x, 6)
    k = red.stiffness[:4, :4]
    scale = np.abs(k).max()
    np.testing.assert_allclose(k, k.T, atol=1e-12 * scale)
    assert np.abs(k.sum(axis=1)).max() < 1e-9 * scale
    lam = np.linalg.eigvalsh(k)
    assert abs(lam[0]) < 1e-9 * scale and lam[1] > 1e-3 * scale
    assert abs(k[0, 1]) > abs(k[0, 2]) > abs(k[0, 3])
    ones = np.concatenate([np.ones(4), np.zeros(red.n_modes)])
    assert ones @ red.mass @ ones == pytest.approx(uniform().polar_inertia(), rel=1e-9)


def test_tapered_bore_lowers_the_inertia_and_raises_the_first_mode():
    taper = Grain(
        CYL.outer_radius, BoreProfile((0.0, CYL.length), (CYL.inner_radius, 1.4 * CYL.inner_radius)),
        CYL.density, CYL.shear_modulus,
    )  # fmt: skip
    assert taper.polar_inertia() < uniform().polar_inertia()
    w_taper, _ = fixed_face_modes(grain_mesh(taper), 1)
    w_uniform, _ = fixed_face_modes(grain_mesh(uniform()), 1)
    assert w_taper[0] > w_uniform[0]  # a thinner wall is a stiffer free-pinned annulus


@pytest.mark.parametrize(
    ("bore", "fragment"),
    [
        (BoreProfile.uniform(0.4, CYL.length), "inside the bonded radius"),
    ],
)
def test_bad_grains(bore, fragment):
    with pytest.raises(InputError, match=fragment):
        Grain(CYL.outer_radius, bore, CYL.density, CYL.shear_modulus)


def _atlas_document(coupling: dict) -> dict:
    name, source, document = read_document("atlas-fire")
    document = copy.deepcopy(document)
    document["coupling"] |= coupling
    return name, source, document


BAD_CASES = [
    ({"model": "continuum", "bore": [{"x": "0 in", "radius": "4.5 in"}]}, "coupling.bore", "two"),
    (
        {
            "model": "continuum",
            "bore": [{"x": "0 in", "radius": "4.5 in"}, {"x": "56 in", "radius": "15 in"}],
        },
        "coupling.bore",
        "R0",
    ),
    (
        {
            "model": "continuum",
            "bore": [{"x": "10 in", "radius": "4.5 in"}, {"x": "56 in", "radius": "5 in"}],
        },
        "coupling.bore",
        "start at 0",
    ),
    (
        {"model": "continuum", "bore": [{"x": "0 in", "radius": "4.5 in"}, {"x": "0 in", "radius": "5 in"}]},
        "coupling.bore",
        "increase",
    ),
    (
        {"model": "continuum", "bore": [{"x": "0 in", "radius": "4.5 in"}, {"x": "50 in", "radius": "5 in"}]},
        "coupling.bore",
        "propellant length",
    ),
    ({"model": "continuum", "grain_start": "2000 in"}, "coupling.grain_start", "spans no attachment station"),
    ({"model": "slabs"}, "coupling.model", "slices, continuum"),
]


@pytest.mark.parametrize(("coupling", "field", "fragment"), BAD_CASES)
def test_bad_continuum_case_files_name_the_field(coupling, field, fragment):
    with pytest.raises(InputError) as info:
        case_from_document(*_atlas_document(coupling))
    assert info.value.field == field and fragment in info.value.message, str(info.value)


@pytest.fixture(scope="module")
def continuum():
    return ATLAS.with_coupling_model("continuum")


def test_one_station_continuum_equals_one_slice():
    """Bonded to one station only, the grain rotates with it along the whole bond: the axially uniform
    motion is the one-slice model's physics, so each of the slice model's first system frequencies is one
    of the continuum's to FE accuracy (1e-6 for the first two, 7e-5 for the third); the continuum also has
    the grain's axial modes, which a uniform ring does not excite (they are between these)."""
    c = case_from_document(*_atlas_document({"stations": ["36"]}))
    slices = undamped_modes(assemble(c.system, "elastic"))[0][1:4]
    system = dataclasses.replace(c.system, coupling_model="continuum")
    cont = undamped_modes(assemble(system, "elastic"))[0][1:]
    nearest = np.array([np.abs(cont / w - 1).min() for w in slices])
    assert np.all(nearest < [1e-5, 1e-5, 2e-4]), nearest


@pytest.mark.parametrize("assumption", ["elastic", "prony"])
def test_bond_torques_from_the_vehicle_add_up_to_the_grain_momentum_rate(continuum, assumption):
    """Two formulas for the same load: each station's bond torque from the vehicle's equilibrium there
    (applied − inertia − damping − springs) summed over the stations, against the rate of the whole grain's
    angular momentum ∫ δ r² ψ̈ dV: equal to 1e-9, damped, with the prony relaxation states."""
    model = full_model(continuum, assumption)
    so = model.second_order
    w = 2 * np.pi * np.array([5.0, 36.0, 47.0, 90.0])
    total = direct_response(so, w, "propellant_interface_torque")
    stations = sum(
        direct_response(so, w, f"propellant_interface_torque_{s}") for s in ("29", "36", "37", "38")
    )
    np.testing.assert_allclose(stations, total, rtol=1e-9)


@pytest.mark.parametrize("assumption", ["elastic", "viscoelastic", "prony"])
def test_continuum_state_space_equals_its_second_order_model(continuum, assumption):
    """The reduction of the continuum model (sum outputs, matrix Maxwell branches) against the direct
    solve of its component-coordinate model, every per-station output, 1e-7."""
    model = full_model(continuum, assumption)
    w = 2 * np.pi * np.array([10.0, 40.0, 120.0])
    import control

    h = np.asarray(control.frequency_response(model.ss, w).complex)[:, 0]
    for k, name in enumerate(model.output_units):
        if not name.startswith("propellant_"):
            continue
        ref = direct_response(model.second_order, w, name)
        assert np.abs(h[k] - ref).max() <= 1e-7 * np.abs(ref).max(), name


def test_the_slices_differ_from_the_continuum(continuum):
    """The continuum is not the slice model renamed: its first elastic frequencies and its per-station
    twists differ (the axial shear couples the slices), while the rigid roll and the total inertia agree."""
    w_s = undamped_modes(assemble(ATLAS.system, "elastic"))[0]
    w_c = undamped_modes(assemble(continuum.system, "elastic"))[0]
    assert w_s[0] == w_c[0] == 0.0
    assert abs(w_c[2] / w_s[2] - 1) > 0.01
    assert continuum.system.grain().polar_inertia() == pytest.approx(
        sum(s.polar_inertia for s in ATLAS.system.slices)
    )


@pytest.mark.parametrize(("assumption", "tolerance"), [("elastic", 3e-3), ("prony", 1e-6)])
def test_one_station_continuum_responds_like_one_slice(assumption, tolerance):
    """Bonded to station 36 only, damped, the causal material included: the continuum's Maxwell branches
    act on its full Craig–Bampton stiffness (constraint and fixed-interface modes), the slices' on each
    shear mode; two independent constructions of the same axially uniform physics. Frequency responses of
    the vehicle and of the bond torque per unit booster torque, 5 to 70 Hz: prony within 7e-8; elastic within
    1.7e-3 at 70 Hz (5e-4 with 48 grain modes): the 5 % modal damping ratio falls on different residual
    vectors in the two bases, the material has no loss of its own to fix it."""
    import control

    c = case_from_document(*_atlas_document({"stations": ["36"]}))
    w = 2 * np.pi * np.array([5.0, 30.0, 45.0, 70.0])
    responses = []
    for case in (c, c.with_coupling_model("continuum")):
        model = full_model(case, assumption)
        h = np.asarray(control.frequency_response(model.ss, w).complex)[:, 0]
        names = list(model.output_units)
        responses.append([h[names.index(n)] for n in ("attach_accel", "propellant_interface_torque_36")])
    for slice_h, continuum_h in zip(*responses, strict=True):
        assert np.abs(continuum_h / slice_h - 1).max() < tolerance, np.abs(continuum_h / slice_h - 1)


def _long_grain(n: int) -> PropellantVehicle:
    """A 2 m grain on n equally spaced stations (a shaft of its own, stiff enough to share the load), one
    slice per station of length 2 m / n: the station at the centre of the bond length its hat holds."""
    length = 2.0
    cylinder = HollowCylinder(0.3, 0.1, length, 1750.0, 1e6)
    stations = [Station("base", -0.5, 5.0)] + [
        Station(f"s{k}", (k + 0.5) * length / n, 2.0 / n) for k in range(n)
    ]
    names = [s.name for s in stations]
    springs = [Spring("base", "s0", 1e6)] + [Spring(a, b, 1e6 * n) for a, b in itertools.pairwise(names[1:])]
    vehicle = TorsionVehicle(tuple(stations), tuple(springs), ())
    attachments = tuple(Attachment(f"s{k}", 1.0 / n) for k in range(n))
    return PropellantVehicle(propellant=cylinder, vehicle=vehicle, attachments=attachments)


def test_without_axial_stiffness_the_continuum_tends_to_the_slices():
    """The slice model's assumption is no shear between neighbouring slices: the continuum with its axial
    stiffness set to zero tends to the slices as the stations crowd (its bond follows the case's rotation
    interpolated between stations, the slices' is held to one station each): the first five system
    frequencies differ by 3.7e-3, 9.4e-4, 2.5e-4 for 8, 16, 32 stations, second order in the spacing. With
    the grain's own axial stiffness they stay 16 % apart: the axial shear is not small."""
    differences, isotropic = [], []
    for n in (8, 16, 32):
        slices = _long_grain(n)
        w_s = undamped_modes(assemble(slices, "elastic"))[0][1:6]
        cont = dataclasses.replace(
            slices, coupling_model="continuum", grain_start=0.0, grain_axial_stiffness=0.0
        )
        w_c = undamped_modes(assemble(cont, "elastic"))[0][1:6]
        differences.append(np.abs(w_c / w_s - 1).max())
        w_1 = undamped_modes(assemble(dataclasses.replace(cont, grain_axial_stiffness=1.0), "elastic"))[0][
            1:6
        ]
        isotropic.append(np.abs(w_1 / w_s - 1).max())
    rates = np.log2(np.array(differences[:-1]) / np.array(differences[1:]))
    assert differences[-1] < 5e-4 and np.all(rates > 1.8), (differences, rates)
    assert min(isotropic) > 0.1, isotropic
