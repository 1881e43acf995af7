"""The scikit-fem forms of the grain models, at module level, their material constants given at assembly
(``form.assemble(basis, g=..., rho=...)``, read as ``w.g``, ``w.rho``). Imported by the mesh builders when
they run, so that importing the package does not load scikit-fem.

Continuum (:mod:`modal_model.grain.continuum`), the rotation ψ(x, r) on the meridian section:
U = ½ ∫ G r² (a (∂ψ/∂x)² + (∂ψ/∂r)²) 2π r dr dx, T = ½ ∫ δ r² ψ̇² 2π r dr dx.

Solid: the bonded face's P1 mass (the solid's own matrices are assembled vectorized,
:mod:`modal_model.grain.solid_assembly`).
"""

from __future__ import annotations

import numpy as np
from skfem import BilinearForm


@BilinearForm
def torsion_stiffness(u, v, w):
    r = w.x[1]
    return 2.0 * np.pi * w.g * r**3 * (w.axial * u.grad[0] * v.grad[0] + u.grad[1] * v.grad[1])


@BilinearForm
def torsion_mass(u, v, w):
    r = w.x[1]
    return 2.0 * np.pi * w.rho * r**3 * u * v


@BilinearForm
def face_mass(u, v, _):
    return u * v
