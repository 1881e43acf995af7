"""The scikit-fem forms of the grain models, at module level, their material constants given at assembly
(``form.assemble(basis, g=..., rho=...)``, read as ``w.g``, ``w.rho``). Imported by the mesh builders when
they run, so that importing the package does not load scikit-fem.

Continuum (:mod:`modal_model.grain.continuum`), the rotation ψ(x, r) on the meridian section:
U = ½ ∫ G r² (a (∂ψ/∂x)² + (∂ψ/∂r)²) 2π r dr dx, T = ½ ∫ δ r² ψ̇² 2π r dr dx.

Solid (:mod:`modal_model.grain.solid`), displacement u and the scaled pressure p̂ (p = G p̂):
2G dev ε(u) : dev ε(v), K div u div v, G div u q, (G²/K) p q, δ u · v; and the bonded face's P1 mass.
"""

from __future__ import annotations

import numpy as np
from skfem import BilinearForm
from skfem.helpers import ddot, div, dot, sym_grad, trace


@BilinearForm
def torsion_stiffness(u, v, w):
    r = w.x[1]
    return 2.0 * np.pi * w.g * r**3 * (w.axial * u.grad[0] * v.grad[0] + u.grad[1] * v.grad[1])


@BilinearForm
def torsion_mass(u, v, w):
    r = w.x[1]
    return 2.0 * np.pi * w.rho * r**3 * u * v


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


@BilinearForm
def face_mass(u, v, _):
    return u * v
