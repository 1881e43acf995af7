"""The cubic tetrahedron against polynomials: each shape function one at its node and zero at the others, and
any cubic field reproduced exactly (value and gradient) on a mesh whose tetrahedra are sorted, which an
unsorted mesh breaks (the reason the grain sorts them)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from skfem import Basis, MeshTet

from modal_model.grain.cubic_element import ElementTetP3

#: The 20 monomials of degree <= 3 in (x, y, z), as exponent triples.
MONOMIALS = [(i, j, k) for i in range(4) for j in range(4) for k in range(4) if i + j + k <= 3]


def _cubic(coefficients: np.ndarray):
    def value(x):
        return sum(
            c * x[0] ** i * x[1] ** j * x[2] ** k
            for c, (i, j, k) in zip(coefficients, MONOMIALS, strict=True)
        )

    def d_dx(x):
        return sum(c * i * x[0] ** max(i - 1, 0) * x[1] ** j * x[2] ** k
                   for c, (i, j, k) in zip(coefficients, MONOMIALS, strict=True))  # fmt: skip

    return value, d_dx


def _mesh(sort: bool) -> MeshTet:
    """A 3 x 2 x 2 box of tetrahedra with each one's vertices listed in a random order (then sorted)."""
    box = MeshTet.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.7, 3), np.linspace(0, 0.5, 3))
    rng = np.random.default_rng(7)
    t = np.stack([rng.permutation(column) for column in box.t.T], axis=1)
    return MeshTet(box.p, np.sort(t, axis=0) if sort else t)


def test_each_shape_function_is_one_at_its_node_and_zero_at_the_others():
    element = ElementTetP3()
    nodes = element.doflocs.T
    values = np.array([element.lbasis(nodes, i)[0] for i in range(20)])
    assert np.abs(values - np.eye(20)).max() < 1e-14
    points = np.random.default_rng(0).uniform(0.0, 0.3, (3, 11))
    gradients = np.array([element.lbasis(points, i)[1] for i in range(20)])
    assert np.abs(gradients.sum(axis=0)).max() < 1e-12  # the functions sum to one: their gradients to zero


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=20, max_size=20))
def test_a_cubic_field_is_reproduced_exactly_on_a_sorted_mesh(coefficients):
    value, d_dx = _cubic(np.array(coefficients))
    basis = Basis(_mesh(sort=True), ElementTetP3(), intorder=6)
    field = basis.interpolate(value(basis.doflocs))
    x = basis.mapping.F(basis.X)
    scale = 1.0 + np.abs(coefficients).sum()
    assert np.abs(np.asarray(field) - value(x)).max() < 1e-12 * scale
    assert np.abs(field.grad[0] - d_dx(x)).max() < 1e-11 * scale


def test_an_unsorted_mesh_swaps_an_edge_s_two_nodes():
    value, _ = _cubic(np.arange(20.0) / 20.0)
    basis = Basis(_mesh(sort=False), ElementTetP3(), intorder=6)
    field = basis.interpolate(value(basis.doflocs))
    assert np.abs(np.asarray(field) - value(basis.mapping.F(basis.X))).max() > 1e-3
