"""The grain's mirror symmetry about its mid-length: the mesh is its own mirror image (its matrices commute
with the reflection), the split solves and modes equal the whole's, and what is not mirrored (a finocyl,
stations against their images) falls back to the whole; and the band order the halves are factored in."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import sparse
from scipy.sparse.linalg import splu

from modal_model.grain import continuum
from modal_model.grain.bore import Bore, CircularBore, StarBore
from modal_model.grain.continuum import ClassSolver, band_order, craig_bampton, factorized, fixed_face_modes
from modal_model.grain.mirror import Mirror
from modal_model.grain.solid import SolidGrain, solid_mesh

R0, LENGTH, DENSITY, G = 0.377, 1.42, 1757.0, 1.379e6
STAR = Bore(StarBore(6, 0.1564, 0.08, 0.01))
#: Stations not symmetric about the mid-length (atlas-fire's two inside the grain, and one beyond each end).
STATIONS = np.array([-0.0381, 0.4953, 1.0033, 1.4605])


def _star(elements: str = "taylor-hood", bore: Bore = STAR, stations: np.ndarray = STATIONS):
    grain = SolidGrain(R0, LENGTH, bore, DENSITY, G, 0.49)
    return solid_mesh(grain, radial_elements=2, angular_elements=2, axial_elements=6, elements=elements,
                      breaks=stations)  # fmt: skip


def _reflection(mirror: Mirror) -> sparse.csr_matrix:
    n = mirror.image.size
    return sparse.csr_matrix((mirror.sign, (mirror.image, np.arange(n))), shape=(n, n))


@pytest.mark.parametrize("elements", ["taylor-hood", "taylor-hood-3"])
def test_the_mesh_is_its_own_mirror_image(elements):
    """R K Rᵀ = K and R M Rᵀ = M to round-off, with nodes at every station inside the grain and at its image;
    the classes' bases orthonormal, each other's complement, even and odd under R. Without the upper half's
    cells reflected (all cut along one diagonal) R K Rᵀ differs from K at the order of K itself."""
    fe = _star(elements)
    r = _reflection(fe.mirror)
    for matrix in (fe.stiffness, fe.mass, fe.shear):
        assert abs(r @ matrix @ r.T - matrix).max() < 1e-13 * abs(matrix).max()
    planes = np.unique(np.round(fe.mesh.p[0], 12))
    for x in STATIONS[(STATIONS > 0) & (STATIONS < LENGTH)]:
        assert np.abs(planes - x).min() < 1e-12 and np.abs(planes - (LENGTH - x)).min() < 1e-12
    even, odd = fe.mirror.classes()
    both = sparse.hstack([even, odd]).toarray()
    assert np.allclose(both.T @ both, np.eye(fe.n_dofs), atol=1e-14)
    assert abs(r @ even - even).max() < 1e-15 and abs(r @ odd + odd).max() < 1e-15
    assert even.shape[1] > 0.45 * fe.n_dofs and odd.shape[1] > 0.45 * fe.n_dofs


def test_the_split_solver_equals_the_whole_one():
    """K⁻¹ b over the two classes against SuperLU on the whole interior, for a vector and a block."""
    fe = _star("taylor-hood-3")
    free = np.setdiff1d(np.arange(fe.n_dofs), fe.bonded)
    k = fe.stiffness[free][:, free].tocsc()
    solve = factorized(k, fe.mirror.restricted(free))
    assert isinstance(solve, ClassSolver)
    whole = splu(k)
    rng = np.random.default_rng(3)
    for b in (rng.standard_normal(free.size), rng.standard_normal((free.size, 5))):
        reference = whole.solve(b)
        assert np.abs(solve(b) - reference).max() < 1e-10 * np.abs(reference).max()


@pytest.mark.parametrize("margin", [0, continuum.CLASS_MARGIN])
@pytest.mark.parametrize("n_modes", [3, 8, 13])
def test_the_two_classes_modes_are_the_whole_s(monkeypatch, margin, n_modes):
    """The lowest modes from the classes equal those of the whole (same mesh, the split off), also with no
    margin, where a class asked for half the modes may hold more below the n-th and is solved again."""
    monkeypatch.setattr(continuum, "CLASS_MARGIN", margin)
    fe = _star()
    omega, shapes = fixed_face_modes(fe, n_modes)
    whole, whole_shapes = fixed_face_modes(dataclasses.replace(fe, mirror=None), n_modes)
    assert np.abs(omega / whole - 1).max() < 1e-10
    overlap = np.abs(np.einsum("ij,ij->j", shapes, fe.mass @ whole_shapes))  # mass-normalized: |cos| = 1
    gap = np.diff(whole) > 1e-6 * whole[1:]
    distinct = np.r_[True, gap] & np.r_[gap, True]
    assert np.abs(overlap[distinct] - 1).max() < 1e-8


def test_the_reduction_is_the_whole_s():
    """The Craig–Bampton reduction (statics, modes, residual vectors) with the split and without: the same
    frequencies, stiffness, and mass up to the modes' signs."""
    fe = _star("taylor-hood-3")
    names = tuple(f"s{k}" for k in range(STATIONS.size))
    split = craig_bampton(fe, names, STATIONS, 10)
    whole = craig_bampton(dataclasses.replace(fe, mirror=None), names, STATIONS, 10)
    assert np.abs(split.omega / whole.omega - 1).max() < 1e-10
    assert np.abs(split.stiffness - whole.stiffness).max() < 1e-10 * np.abs(whole.stiffness).max()
    assert np.abs(np.abs(split.mass) - np.abs(whole.mass)).max() < 1e-10 * np.abs(whole.mass).max()


def test_what_cannot_be_mirrored_is_solved_whole():
    """A finocyl (a star over part of the length) and a station a hair from another's image (a sliver
    element otherwise) mesh as before, unsplit, and still reduce."""
    finocyl = Bore(StarBore(6, 0.1564, 0.08, 0.01), start=0.2, end=1.0, outside_radius=0.114)
    near = np.array([0.4953, LENGTH - 0.4953 + 1e-4])
    for fe, stations in ((_star(bore=finocyl), STATIONS), (_star(stations=near), near)):
        assert fe.mirror is None
        red = craig_bampton(fe, tuple(f"s{k}" for k in range(stations.size)), stations, 4)
        assert np.all(np.isfinite(red.omega))
    circle = _star(bore=Bore(CircularBore(0.114)), stations=np.array([LENGTH / 2]))
    assert circle.mirror is not None  # a station on the mid-plane is its own image


def test_a_reflection_is_checked():
    """Not an involution, or signs that differ between images, or a subset not closed under it: refused."""
    with pytest.raises(ValueError, match="own inverse"):
        Mirror(np.array([1, 2, 0]), np.ones(3))
    with pytest.raises(ValueError, match="own inverse"):
        Mirror(np.array([1, 0]), np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="closed"):
        Mirror(np.array([1, 0, 2]), np.ones(3)).restricted(np.array([0, 2]))


@given(st.integers(min_value=2, max_value=300), st.integers(min_value=0, max_value=2**32 - 1))
@settings(max_examples=25, deadline=None)
def test_the_band_order_of_a_shuffled_chain_is_the_chain(n, seed):
    """A chain numbered at random: breadth first from a pseudo-peripheral node (an end) puts every link next
    to each other (bandwidth 1, the least there is), whatever the numbering."""
    shuffle = np.random.default_rng(seed).permutation(n)
    links = sparse.diags([np.ones(n - 1), np.ones(n - 1)], [-1, 1], shape=(n, n)).tocsr()
    k = (links + sparse.eye(n)).tocsr()[shuffle][:, shuffle]
    order = band_order(k)
    assert np.array_equal(np.sort(order), np.arange(n))
    banded = k[order][:, order].tocoo()
    assert np.abs(banded.row - banded.col).max() == 1


def test_a_pattern_in_pieces_is_still_ordered():
    """Two separate chains (no breadth-first search reaches every node): every node once, in a band."""
    k = sparse.block_diag([sparse.diags([1.0, 2.0, 1.0], [-1, 0, 1], shape=(n, n)) for n in (4, 7)]).tocsr()
    order = band_order(k)
    assert np.array_equal(np.sort(order), np.arange(11))
