"""The solid grain's vectorized element matrices against scikit-fem's generic forms of the same bilinear
forms (written here from the weak form, not from the vectorized index algebra under test), on a mapped
isoparametric star mesh: the deviatoric stiffness, the volumetric one, the divergence, the compliance and
the mass, entry by entry."""

from __future__ import annotations

import pytest
from skfem import Basis, BilinearForm, ElementTetP1, ElementTetP2, ElementVector
from skfem.helpers import ddot, div, dot, sym_grad, trace

from modal_model.grain.bore import Bore, StarBore
from modal_model.grain.solid import SolidGrain, solid_mesh
from modal_model.grain.solid_assembly import solid_matrices

MATERIAL = {"g": 1.3e6, "bulk": 2.1e9, "rho": 1700.0}


@BilinearForm
def deviatoric(u, v, w):
    eu, ev = sym_grad(u), sym_grad(v)
    return 2.0 * w.g * (ddot(eu, ev) - trace(eu) * trace(ev) / 3.0)


@BilinearForm
def volumetric(u, v, w):
    return w.bulk * div(u) * div(v)


@BilinearForm
def divergence(u, q, w):
    return w.g * div(u) * q


@BilinearForm
def compliance(p, q, w):
    return w.g * w.g / w.bulk * p * q


@BilinearForm
def inertia(u, v, w):
    return w.rho * dot(u, v)


@pytest.fixture(scope="module")
def bases():
    grain = SolidGrain(0.377, 0.4, Bore(StarBore(6, 0.1564, 0.08, 0.01)), 1757.0, 1.379e6, 0.49)
    mesh = solid_mesh(grain, radial_elements=2, angular_elements=2, axial_elements=2).mesh  # curved P2
    return (
        Basis(mesh, ElementVector(ElementTetP2()), intorder=4),
        Basis(mesh, ElementTetP2(), intorder=4),
        Basis(mesh, ElementTetP1(), intorder=4),
    )


def test_the_vectorized_matrices_are_scikit_fem_s_forms(bases):
    vector, scalar, pressure = bases
    mixed = solid_matrices(scalar, pressure, **MATERIAL)
    displacement_only = solid_matrices(scalar, None, **MATERIAL)
    reference = {
        "a": deviatoric.assemble(vector, **MATERIAL),
        "m": inertia.assemble(vector, **MATERIAL),
        "b": divergence.assemble(vector, pressure, **MATERIAL),
        "c": compliance.assemble(pressure, **MATERIAL),
    }
    for name, expected in reference.items():
        difference = abs(mixed[name] - expected).max()
        assert difference <= 1e-13 * abs(expected).max(), name
    expected = volumetric.assemble(vector, **MATERIAL)
    assert abs(displacement_only["v"] - expected).max() <= 1e-13 * abs(expected).max()
    assert set(mixed) == {"a", "m", "b", "c"} and set(displacement_only) == {"a", "m", "v"}
