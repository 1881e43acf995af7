"""The solid grain (3-D, nearly incompressible, Taylor-Hood): a circular bore against the exact free-pinned
Bessel modes at the elements' rate, the half-sector against the whole cross-section, no locking as ν → ½
where displacement elements lock, the statics of its reduction, the continuum in the coupled system, and
bad input."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse.linalg import spsolve

from modal_model import InputError, load_case
from modal_model.grain.bore import Bore, CircularBore, PolygonBore, StarBore
from modal_model.grain.continuum import (
    BoreProfile,
    Grain,
    closed_form_modes,
    craig_bampton,
    fixed_face_modes,
    grain_mesh,
)
from modal_model.grain.solid import SolidGrain, SolidSettings, mesh_density, solid_mesh
from modal_model.grain.solid_accuracy import converged_reduction
from modal_model.grain.solid_fields import bond_stress, mode_characters
from tests.helpers import CHAIN, full_model

MINIMAL = Path(__file__).parents[2] / "examples" / "minimal_vehicle.toml"

R0, RI, LENGTH, DENSITY, G = 0.377, 0.114, 1.42, 1757.0, 1.379e6
STAR = Bore(StarBore(6, 0.1564, 0.08, 0.01))


def _grain(bore: Bore, nu: float = 0.4995, length: float = LENGTH) -> SolidGrain:
    return SolidGrain(R0, length, bore, DENSITY, G, nu)


def test_a_circular_bore_converges_to_the_bessel_modes_at_the_elements_rate():
    """ω² = (G/δ)(λ_n² + (mπ/L)²), λ_n the exact free-pinned roots: the first three torsional modes on three
    meshes, errors falling as h³ or faster (P2 on a curved isoparametric mesh)."""
    grain = _grain(Bore(CircularBore(RI)))
    exact, _pairs = closed_form_modes(Grain(R0, BoreProfile.uniform(RI, LENGTH), DENSITY, G), 3, 3)
    errors = []
    for n in (2, 3, 4):
        fe = solid_mesh(grain, radial_elements=n, angular_elements=2)
        omega, shapes = fixed_face_modes(fe, 3)
        assert mode_characters(fe, shapes) == ["torsional"] * 3
        errors.append(np.abs(omega / exact[:3] - 1).max())
    assert errors[-1] < 3e-4
    rates = np.log(np.array(errors[:-1]) / np.array(errors[1:])) / np.log(np.array([3 / 2, 4 / 3]))
    assert (rates > 3.0).all(), (errors, rates)


@pytest.mark.parametrize(("elements", "radial", "angular"), [("taylor-hood", 2, 3), ("taylor-hood-3", 1, 2)])
def test_the_half_sector_is_the_whole_cross_section_s_torsion(elements, radial, angular):
    """A three-point star: every half-sector mode is a mode of the whole cross-section (same nodes), and the
    station-to-station static stiffness is the same, on either element (the cut planes' conditions on a
    cubic element's edge and face nodes too)."""
    grain = _grain(Bore(StarBore(3, 0.17, 0.09, 0.02)), length=0.6)
    stations = np.array([0.0, grain.length])
    half = solid_mesh(grain, radial_elements=radial, angular_elements=angular, elements=elements)
    whole = solid_mesh(grain, radial_elements=radial, angular_elements=angular, whole=True, elements=elements)
    assert half.sectors == 6 and whole.sectors == 1 and whole.n_dofs > 5 * half.n_dofs
    w_half, _ = fixed_face_modes(half, 4)
    w_whole, _ = fixed_face_modes(whole, 30)
    for w in w_half:
        assert np.abs(w_whole / w - 1).min() < 1e-9
    k_half = craig_bampton(half, ("a", "b"), stations, 0).stiffness
    k_whole = craig_bampton(whole, ("a", "b"), stations, 0).stiffness
    np.testing.assert_allclose(k_half, k_whole, rtol=1e-9, atol=1e-9 * np.abs(k_whole).max())


def test_no_locking_with_taylor_hood_where_displacement_elements_lock():
    """The star grain's first fixed-interface frequency and static torsional stiffness for ν = 0.49,
    0.499, 0.4999 on one mesh: Taylor-Hood moves by less than 1e-4; P1 displacement elements stiffen
    several times over (locking), P2 by several per cent."""
    results = {}
    for elements in ("taylor-hood", "p1", "p2"):
        for nu in (0.49, 0.499, 0.4999):
            fe = solid_mesh(_grain(STAR, nu), radial_elements=2, angular_elements=3, elements=elements)
            omega, _ = fixed_face_modes(fe, 1)
            k = craig_bampton(fe, ("a", "b"), np.array([0.0, LENGTH]), 0).stiffness[1, 1]
            results[elements, nu] = (omega[0], k)
    for elements, bound in (("taylor-hood", 1e-4),):
        w = np.array([results[elements, nu][0] for nu in (0.49, 0.499, 0.4999)])
        k = np.array([results[elements, nu][1] for nu in (0.49, 0.499, 0.4999)])
        assert np.ptp(w) / w[0] < bound and np.ptp(k) / k[0] < bound
    assert results["p1", 0.4999][1] > 5 * results["p1", 0.49][1]
    assert results["p2", 0.4999][1] > 1.05 * results["p2", 0.49][1]
    # and the locked P1 is far above the mixed answer
    assert results["p1", 0.4999][0] > 1.2 * results["taylor-hood", 0.4999][0]


@pytest.fixture(scope="module")
def star_reduction():
    grain = _grain(STAR)
    stations = np.array([0.1, 0.7, 1.3])
    fe = solid_mesh(grain, radial_elements=2, angular_elements=3, breaks=stations)
    return fe, craig_bampton(fe, ("a", "b", "c"), stations, 8)


def test_the_station_stiffness_is_reciprocal_and_a_common_rotation_strains_nothing(star_reduction):
    _, red = star_reduction
    k = red.stiffness[:3, :3]
    assert np.abs(k - k.T).max() < 1e-10 * np.abs(k).max()
    assert np.abs(k.sum(axis=1)).max() < 1e-8 * np.abs(k).max()
    assert np.linalg.eigvalsh(k)[1:].min() > 0  # two stiff directions: the two relative rotations
    # the constraint modes' mass of a common rotation is the grain's polar inertia
    inertia = np.ones(3) @ red.mass[:3, :3] @ np.ones(3)
    assert inertia == pytest.approx(red.fe.grain.polar_inertia(), rel=2e-3)


def test_the_reduced_grain_equals_the_direct_solve_and_its_torques_the_momentum_rate(star_reduction):
    """At half the first fixed-interface frequency, the bond torques for a station rotation pattern: the
    reduced matrices against (K − ω²M) solved on every FE unknown, and their sum against −ω² times the
    grain's angular momentum."""
    fe, red = star_reduction
    omega = 0.5 * red.omega[0]
    theta = np.array([0.2, -0.5, 1.0])
    n_s = 3
    k_red = red.stiffness - omega**2 * red.mass
    eta = np.linalg.solve(k_red[n_s:, n_s:], -k_red[n_s:, :n_s] @ theta)
    torques_reduced = k_red[:n_s, :n_s] @ theta + k_red[:n_s, n_s:] @ eta
    dynamic = (fe.stiffness - omega**2 * fe.mass).tocsc()
    b = fe.bonded
    i = np.setdiff1d(np.arange(fe.n_dofs), b)
    t = fe.interface(red.station_x)
    w = np.zeros(fe.n_dofs)
    w[b] = t @ theta
    from scipy.sparse.linalg import spsolve

    w[i] = spsolve(dynamic[i][:, i], -(dynamic[i][:, b] @ w[b]))
    reaction = dynamic @ w
    torques = t.T @ reaction[b]
    assert np.abs(torques_reduced - torques).max() < 1e-3 * np.abs(torques).max()
    momentum = fe.rigid_rotation() @ (fe.mass @ w)
    assert torques.sum() == pytest.approx(-(omega**2) * momentum, rel=1e-8)


def test_a_circular_solid_grain_is_the_continuum_in_the_coupled_system():
    """The minimal vehicle's grain as the axisymmetric continuum and as the 3-D solid with a circular bore:
    the solid's system frequencies approach the continuum's as its mesh is refined (4e-4 to 7e-5 for the
    first, measured)."""
    case = load_case(str(MINIMAL))
    continuum = full_model(case.with_coupling_model("continuum"), "elastic")
    differences = []
    for radial in (3, 5):
        solid_case = case.with_coupling_model("solid")
        coupling = solid_case.sections["coupling"]
        settings = SolidSettings(Bore(CircularBore(0.15)), radial_elements=radial, angular_elements=2)
        solid_case = solid_case.with_section("coupling", dataclasses.replace(coupling, solid=settings))
        solid = full_model(solid_case, "elastic")
        assert solid.settings["coupling_model"] == "solid"
        low = [np.sort(np.abs(np.linalg.eigvals(np.asarray(m.ss.A)))) for m in (continuum, solid)]
        low = [w[w > 1][:8:2] for w in low]
        differences.append(np.abs(low[1] / low[0] - 1))
    assert (differences[1] < differences[0]).all() and differences[1].max() < 3e-4


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: _grain(Bore(CircularBore(0.4))), "coupling.solid"),  # crosses R0
        (lambda: _grain(Bore(StarBore(6, 0.39, 0.1))), "coupling.solid"),  # the points cross R0
        (lambda: StarBore(2, 0.15, 0.08), "coupling.solid.points"),
        (lambda: StarBore(6, 0.15, 0.08, 0.2), "coupling.solid.fillet_radius"),
        (lambda: StarBore(6, 0.08, 0.15), "coupling.solid.valley_radius"),
        (lambda: PolygonBore(((0.1, 0.0), (0.0, 0.1), (0.1, 0.1), (0.0, -0.1))), "coupling.solid.vertices"),
        (lambda: _grain(STAR, 0.5), "coupling.solid.poisson_ratio"),
        (lambda: _grain(STAR, 0.0), "coupling.solid.poisson_ratio"),
    ],
)
def test_bad_geometry_is_refused_naming_the_field(make, field):
    with pytest.raises(InputError) as info:
        make()
    assert info.value.field == field


def test_a_bad_solid_table_exits_2_in_one_line(tmp_path, capsys):
    from tests.helpers import run

    text = Path(CHAIN).read_text().replace("[coupling]\n", '[coupling]\nmodel = "solid"\n')
    text += (
        '\n[coupling.solid]\nbore = "star"\npoints = 2\npoint_radius = "0.2 m"\nvalley_radius = "0.15 m"\n'
    )
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code, _out, err = run(capsys, "system", str(path), "--assumption", "elastic")
    assert code == 2 and "coupling.solid.points" in err and len(err.strip().splitlines()) == 1


def test_the_bond_stress_over_the_face_carries_the_bond_torque():
    """atlas-fire-star at 40 Hz: the traction recovered over the whole face, integrated, is the total bond
    torque the state space gives (the vehicle's equilibrium at the stations): two routes, one torque, to
    the reduction's residual (the field is the Craig-Bampton one, which leaves the interior equations a
    residual: 4.9e-3 measured for the elastic law); and the Prony law's stress is its complex modulus's, not
    G0's (with G0 its traction would carry a fifth of the torque)."""
    import control

    from modal_model.models import FULL, torsion_model
    from response.bond_stress import bond_stress_at

    case = load_case("atlas-fire-star")
    coupling = case.sections["coupling"]
    coarse = dataclasses.replace(coupling.solid, radial_elements=4, angular_elements=4, axial_elements=18)
    case = case.with_section("coupling", dataclasses.replace(coupling, solid=coarse))  # the test's cost
    w = 2 * np.pi * 40.0
    for law in ("elastic", "prony"):
        model = torsion_model(case, law, FULL)
        k = list(model.output_units).index("propellant_interface_torque")
        expected = abs(np.asarray(control.frequency_response(model.ss, [w]).complex)[k, 0, 0]) * 1e4
        answer = bond_stress_at(case, law, 40.0, 1e4)
        assert abs(answer.stress.torque) == pytest.approx(expected, rel=1e-2), law
        assert answer.peak[0] > np.abs(answer.stress.stress).mean()


def test_a_polygon_bore_close_to_a_circle_gives_the_circle_s_torsion_modes():
    """A regular 48-gon inscribed in the circle (no symmetry assumed: the whole section meshed, 48 nodes
    around), a short grain: its torsional modes (the whole section also has the others) within 3e-3 of the
    circle's half-sector ones (the polygon's bore area is 0.3 % smaller)."""
    corners = 2 * np.pi * np.arange(48) / 48
    polygon = PolygonBore(tuple((RI * np.cos(a), RI * np.sin(a)) for a in corners))
    fe = solid_mesh(_grain(Bore(polygon), length=0.5), radial_elements=2, angular_elements=6)
    assert fe.sectors == 1
    omega, shapes = fixed_face_modes(fe, 16)
    torsional = omega[np.array(mode_characters(fe, shapes)) == "torsional"][:2]
    circle = solid_mesh(_grain(Bore(CircularBore(RI)), length=0.5), radial_elements=2, angular_elements=2)
    reference, _ = fixed_face_modes(circle, 2)
    assert torsional.size == 2 and np.abs(torsional / reference - 1).max() < 3e-3


def test_a_polygon_given_as_an_array_is_the_same_bore():
    """A script's vertices as a numpy array or lists: the same bore as tuples (equal, hashable: the grain's
    geometry is cached by its bore), and a grain builds on it with the same section area."""
    corners = 2 * np.pi * np.arange(12) / 12
    points = np.stack([RI * np.cos(corners), RI * np.sin(corners)], axis=1)
    as_tuples = PolygonBore(tuple(map(tuple, points)))
    for given in (points, points.tolist()):
        bore = PolygonBore(given)
        assert bore == as_tuples and hash(bore) == hash(as_tuples)
        assert _grain(Bore(bore)).area(0.3) == _grain(Bore(as_tuples)).area(0.3)
    # the area against the polygon's own closed form, ½ Σ (y_k z_k+1 − y_k+1 z_k)
    y, z = points.T
    hole = 0.5 * abs(np.sum(y * np.roll(z, -1) - np.roll(y, -1) * z))
    assert _grain(Bore(as_tuples)).area(0.3) == pytest.approx(np.pi * R0**2 - hole, rel=1e-6)


def test_a_finocyl_is_the_star_over_its_part_and_the_circle_elsewhere():
    bore = Bore(StarBore(6, 0.1564, 0.08, 0.01), start=0.4, end=1.0, outside_radius=RI, blend=0.1)
    theta = np.linspace(0, 2 * np.pi, 7)
    np.testing.assert_allclose(bore.radius_at(theta, 0.1), RI)
    np.testing.assert_allclose(bore.radius_at(theta, 0.7), STAR.radius_at(theta, 0.7))
    inertias = [_grain(b).polar_inertia() for b in (Bore(CircularBore(RI)), bore, STAR)]
    assert min(inertias[0], inertias[2]) < inertias[1] < max(inertias[0], inertias[2])
    fe = solid_mesh(_grain(bore), radial_elements=2, angular_elements=3)
    omega, _ = fixed_face_modes(fe, 2)
    assert np.all(np.isfinite(omega)) and omega[0] > 0


@pytest.mark.parametrize("kind", ["solid", "continuum"])
def test_a_grain_of_another_material_is_its_mesh_rescaled_exactly(kind):
    """Modulus and density samples of a study reuse one mesh (:meth:`GrainReduction.scaled`): against a
    rebuild of the reduction on a new mesh at the new material, every reduced matrix, frequency and shape."""
    stations = np.array([0.1, 0.7, 1.3])
    if kind == "solid":
        base = _grain(STAR)

        def build(grain):
            return craig_bampton(solid_mesh(grain, radial_elements=2, angular_elements=3, breaks=stations),
                                 ("a", "b", "c"), stations, 6)  # fmt: skip
    else:
        base = Grain(R0, BoreProfile((0.0, LENGTH), (RI, 1.3 * RI)), DENSITY, G)

        def build(grain):
            return craig_bampton(grain_mesh(grain, radial_elements=3, breaks=stations), ("a", "b", "c"),
                                 stations, 6)  # fmt: skip

    reference = build(base)
    for change in (
        {"shear_modulus": 0.37 * G},
        {"density": 1.9 * DENSITY},
        {"shear_modulus": 2.2 * G, "density": 0.6 * DENSITY},
    ):
        other = dataclasses.replace(base, **change)
        scaled, rebuilt = reference.scaled(other), build(other)
        # each eigensolve picks its own signs: align the rebuilt shapes to the scaled ones
        sign = np.sign(np.einsum("ij,ij->j", scaled.basis, rebuilt.basis))
        for name in ("mass", "stiffness", "shear", "omega", "basis"):
            a, b = getattr(scaled, name), getattr(rebuilt, name)
            b = b * sign if name == "basis" else b if name == "omega" else sign[:, None] * b * sign[None, :]
            assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max(), (change, name)
        assert (
            np.abs(scaled.fe.stiffness - rebuilt.fe.stiffness).max()
            <= 1e-10 * np.abs(rebuilt.fe.stiffness).max()
        )
        assert np.abs(scaled.fe.mass - rebuilt.fe.mass).max() <= 1e-10 * np.abs(rebuilt.fe.mass).max()
    with pytest.raises(ValueError, match="same geometry"):
        reference.scaled(dataclasses.replace(base, outer_radius=1.1 * R0))


@pytest.mark.parametrize("asked", [1e-3, 1e-4])
def test_a_circular_bore_is_within_the_accuracy_asked_and_says_so(asked):
    """Against the exact free-pinned Bessel modes with axial harmonics: the first ten torsional frequencies
    within the accuracy asked (the default 1e-3, and 1e-4: measured 7.3e-5), on P2/P1 (a circle is
    cheaper on it at any accuracy), and each mode's two-mesh estimate within a factor 3 of its true error
    (the estimate's own check, on a field with no notch: measured 0.79-0.93 and 0.86-0.96)."""
    case = load_case("atlas-fire").with_coupling_model("solid").with_grain_accuracy(asked)
    from modal_model.coupled.grain_coupling import grain_reduction

    red = grain_reduction(case.system, 24)
    accuracy = red.accuracy
    assert accuracy.requested == asked and accuracy.reached and accuracy.modes.size == 10
    assert accuracy.mesh.elements == "taylor-hood"
    c = case.propellant
    exact, _ = closed_form_modes(Grain(c.outer_radius, BoreProfile.uniform(c.inner_radius, c.length),
                                       c.density, c.shear_modulus), 4, 12)  # fmt: skip
    error = np.abs(red.omega[accuracy.modes] / exact[:10] - 1.0)
    assert error.max() < asked
    ratio = accuracy.estimate / error
    assert (ratio > 1 / 3).all() and (ratio < 3).all(), ratio
    record = full_model(case, "elastic").settings["solid"]["accuracy_estimate"]
    assert record["estimated_largest"] == pytest.approx(accuracy.largest) and record["reached"]


def test_a_mesh_given_outright_is_estimated_and_not_refined():
    grain = _grain(STAR, length=0.4)
    ends = np.array([0.0, 0.4])
    settings = SolidSettings(STAR, radial_elements=2, angular_elements=2, axial_elements=2)
    red = converged_reduction(grain, settings, ("a", "b"), ends, 6)
    assert red.accuracy.given and red.accuracy.mesh.describe()["radial_elements"] == 2
    assert red.accuracy.coarse.radial == 1 and red.accuracy.ratio == 2.0  # even counts: nested


@pytest.mark.parametrize(
    ("accuracy", "fragment"), [(0.0, "[1e-6, 0.1]"), (1.0, "[1e-6, 0.1]"), ("high", "[1e-6, 0.1]")]
)
def test_a_bad_accuracy_is_refused_naming_the_field(accuracy, fragment):
    with pytest.raises(InputError, match=r"coupling\.solid\.accuracy") as info:
        SolidSettings(STAR, accuracy=accuracy)
    assert fragment in str(info.value)


def test_an_accuracy_beyond_the_machine_is_refused_before_meshing():
    with pytest.raises(InputError, match="ask for less"):
        mesh_density(_grain(STAR), SolidSettings(STAR, accuracy=1e-6))


def test_grain_accuracy_acts_on_a_solid_only_and_not_on_a_mesh_given(tmp_path, capsys):
    from response.cli import main

    assert main(["propellant", "atlas-fire", "--grain-accuracy", "1e-3"]) == 2
    assert "acts on a solid grain" in capsys.readouterr().err
    case = tmp_path / "given.toml"
    text = (
        Path(__file__).parents[2] / "modal_model" / "case" / "builtin" / "atlas-fire-star.toml"
    ).read_text()
    case.write_text(text.replace("poisson_ratio = 0.4995", "poisson_ratio = 0.4995\nradial_elements = 2"))
    assert main(["propellant", str(case), "--grain-accuracy", "1e-3"]) == 2
    assert "outright" in capsys.readouterr().err


def test_one_mesh_gives_the_same_modes_to_the_bit_at_every_call():
    """ARPACK (below the block iteration's size) starts from a fixed vector: the same mesh's modes, and
    the accuracy estimate made from them, are the same bits at every build (ARPACK's own start is drawn
    afresh per call: the star's estimate had differed by 1e-16 from one build to the next)."""
    fe = solid_mesh(_grain(STAR, length=0.3), radial_elements=2, angular_elements=2, axial_elements=2)
    first, again = fixed_face_modes(fe, 8), fixed_face_modes(fe, 8)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))


def test_a_refinement_beyond_the_machine_says_what_the_mesh_solved_would_count_as_reached(monkeypatch):
    """The circle at 1e-3 needs one refinement after its first estimate; with the machine's cap below it
    the refusal says the accuracy the mesh already solved would count as reached (1.5 times its estimate),
    which is worse than the one asked for."""
    import modal_model.grain.solid as solid
    import modal_model.grain.solid_accuracy as solid_accuracy

    def capped(grain, settings, level=None):
        if level is not None:  # a refinement: nothing fits
            monkeypatch.setattr(solid, "MAX_DOFS", 1)
        return mesh_density(grain, settings, level)

    monkeypatch.setattr(solid_accuracy, "mesh_density", capped)
    bore = Bore(CircularBore(0.1564))
    grain = SolidGrain(0.377, 0.3, bore, 1757.0, 1.379e6, 0.4995)
    with pytest.raises(
        InputError, match=r"ask for less: the mesh solved \([\d,]+ unknowns\) would count \S+ as reached"
    ) as info:
        converged_reduction(grain, SolidSettings(bore, accuracy=1e-3), ("a", "b"), np.array([0.0, 0.3]), 12)
    reached = float(str(info.value).split("would count ")[1].split(" ")[0])
    assert reached > 1e-3


def test_the_cubic_element_converges_to_the_bessel_modes_faster_than_h4():
    """Taylor-Hood P3/P2 on the circular bore against the exact free-pinned modes: the first three
    torsional frequencies' error falls faster than P2's h⁴ between two meshes (measured 5.0-5.3), and on
    the finer one it is several times below P2/P1's on as many unknowns (measured 6-14 times: 4 778 against
    4 976)."""
    grain = _grain(Bore(CircularBore(RI)))
    exact, _pairs = closed_form_modes(Grain(R0, BoreProfile.uniform(RI, LENGTH), DENSITY, G), 3, 3)

    def errors(n: int, elements: str) -> np.ndarray:
        fe = solid_mesh(grain, radial_elements=n, angular_elements=2, axial_elements=6 * n, elements=elements)
        omega, shapes = fixed_face_modes(fe, 3)
        assert mode_characters(fe, shapes) == ["torsional"] * 3
        return np.abs(omega / exact[:3] - 1)

    coarse, fine = errors(1, "taylor-hood-3"), errors(2, "taylor-hood-3")
    rates = np.log2(coarse / fine)
    assert (rates > 4.5).all(), (coarse, fine, rates)
    assert (fine < errors(4, "taylor-hood") / 4).all()


def test_a_cubic_mesh_holds_the_grain_s_inertia_and_finds_its_faces_by_their_facets():
    """The star's half-sector on P3/P2 (tetrahedra sorted, not oriented; cubic geometry): a unit rotation's
    kinetic energy is the grain's polar inertia (its own quadrature of the bore, not the mesh's) where the
    quadratic geometry of P2/P1 on the same counts misses the fillets' share; the bonded face's nodes
    are all the face's ((3a + 1)(3x + 1) on a face of a x x cells); the bore and the bonded rows read a
    field whose rotation is the radius, u = r² e_θ, as the bore's mean radius and as R0 (mixed up, they
    would differ by the wall); and the corner weights lump each bonded node onto its face's corners."""
    grain = _grain(STAR, length=0.3)
    counts = {"radial_elements": 2, "angular_elements": 2, "axial_elements": 2}
    fe = solid_mesh(grain, **counts, elements="taylor-hood-3")
    rotation = fe.rigid_rotation()
    assert rotation @ fe.mass @ rotation == pytest.approx(grain.polar_inertia(), rel=1e-5)  # 2.9e-6
    quadratic = solid_mesh(grain, **counts)  # P2/P1's quadratic map of the fillets: 1.3e-4 off
    assert (
        quadratic.rigid_rotation() @ quadratic.mass @ quadratic.rigid_rotation()
        < 0.99995 * grain.polar_inertia()
    )
    assert fe.faces["bonded"].size == (3 * 2 + 1) * (3 * 2 + 1)
    x, y, z = fe._nodes
    r = np.hypot(y, z)
    u = np.zeros(fe.displacement.N)
    index = fe.displacement.split_indices()
    u[index[1]], u[index[2]] = -z * r, y * r
    w = np.asarray(fe.expand.T @ u).ravel()
    assert fe.rotation_rows(0.15, "bonded") @ w == pytest.approx(R0, rel=1e-5)
    bore = fe.faces["bore"]  # every one of the bore face's nodes on the bore, by the bore's own radius
    assert bore.size == fe.faces["bonded"].size
    np.testing.assert_allclose(r[bore], STAR.radius_at(np.arctan2(z[bore], y[bore]), x[bore]), rtol=1e-9)
    on_bore = bore[np.isclose(x[bore], 0.15)]
    assert fe.rotation_rows(0.15, "bore") @ w == pytest.approx(r[on_bore].mean(), rel=1e-12)
    assert r[on_bore].mean() < 0.7 * R0
    weights = fe.corner_weights
    assert np.allclose(np.asarray(weights.sum(axis=1)).ravel()[fe.faces["bonded"]], 1.0)
    corners = np.flatnonzero(np.asarray(abs(weights).sum(axis=0)).ravel())
    assert np.allclose(r[corners], R0, rtol=1e-12) and weights.min() >= 0.0


def test_an_element_not_known_is_refused_naming_the_choices():
    with pytest.raises(InputError, match="taylor-hood-3"):
        solid_mesh(_grain(STAR, length=0.3), radial_elements=1, angular_elements=1, elements="p4")


def test_a_tighter_accuracy_meshes_a_star_with_cubic_elements_and_says_so():
    """accuracy = 1e-4 on the star: Taylor-Hood P3/P2 (its cost at that accuracy, docs/VALIDATION.md
    section 17), said in the mesh's description; the default stays on P2/P1, calibrated."""
    c = load_case("atlas-fire").propellant
    star = SolidGrain(c.outer_radius, c.length, STAR, c.density, c.shear_modulus)
    density = mesh_density(star, SolidSettings(STAR, accuracy=1e-4))
    assert density.elements == "taylor-hood-3" and "P3/P2" in density.describe()["elements"]
    assert mesh_density(star, SolidSettings(STAR)).elements == "taylor-hood"


@pytest.mark.parametrize("elements", ["taylor-hood", "taylor-hood-3"])
def test_the_bond_torque_of_a_slow_rigid_twist_is_the_grain_s_inertia_torque(elements):
    """The bonded face turned uniformly at ω well below the first fixed-interface mode: the traction
    recovered over the face (the corners' lumping of either element) carries −ω² I θ, I the grain's polar
    inertia by its own quadrature, plus the grain's dynamic amplification, which grows as ω² (measured
    1.6e-3 at 0.05 ω₁ on both elements; a quarter of it at half the frequency). A bonded node missing from
    the face's set would drop its reaction from the torque."""
    grain = _grain(STAR, length=0.3)
    fe = solid_mesh(grain, radial_elements=2, angular_elements=3, axial_elements=3, elements=elements)
    first = fixed_face_modes(fe, 1)[0][0]
    face = fe.interface(np.array([0.0, grain.length])).sum(axis=1)  # a uniform unit rotation
    inner = np.setdiff1d(np.arange(fe.n_dofs), fe.bonded)
    excess = []
    for omega in (0.05 * first, 0.025 * first):
        dynamic = (fe.stiffness - omega**2 * fe.mass).tocsr()
        w = np.zeros(fe.n_dofs)
        w[fe.bonded] = face
        w[inner] = spsolve(dynamic[inner][:, inner].tocsc(), -(dynamic[inner][:, fe.bonded] @ face))
        torque = bond_stress(fe, w, omega).torque
        excess.append(torque.real / (-(omega**2) * grain.polar_inertia()) - 1.0)
    assert 0.0 < excess[0] < 4e-3 and excess[1] == pytest.approx(excess[0] / 4, rel=0.1), excess
