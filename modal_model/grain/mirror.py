"""The grain's mirror symmetry about its mid-length: two problems of half the size instead of one.

A grain whose bore is the same section along its whole length (a star, a circle, any polygon; not a
finocyl) is its own mirror image under x → L − x, and so is its mesh where the mesh is built so
(:func:`modal_model.grain.solid.solid_mesh`: the stations' nodes mirrored, the upper half's tetrahedra the
lower half's reflected). The reflection R maps each unknown onto its image's, u_x changing sign and u_y,
u_z, u_θ and p not; R K Rᵀ = K and R M Rᵀ = M (tested). Every vector is the sum of an even part (R w = w)
and an odd one (R w = −w), which K and M never couple, so K w = b is two problems of half the size
(:func:`modal_model.grain.continuum.factorized`), and the fixed-interface modes are the two classes' modes
together (a prismatic grain's torsional modes alternate between them: ~cos(mπx/L), even m even).

Why: a solid grain's factorization, a band along the axis, costs in proportion to the length, so the two
halves cost what the whole did, but they run on the two cores at once, and each class's block Lanczos
works on vectors of half the length: 1.3 times faster on the star at 1e-4 with the second core free, about
1.0-1.3 with it busy (docs/VALIDATION.md section 17).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import sparse


@dataclass(frozen=True, eq=False)
class Mirror:
    """The reflection of a model's unknowns: unknown k's image is ``image[k]``, with the sign ``sign[k]``
    ((R w)[image[k]] = sign[k] w[k]; an unknown on the mid-plane may be its own image)."""

    image: np.ndarray = field(repr=False)
    sign: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        image = self.image
        if not (np.array_equal(image[image], np.arange(image.size))
                and np.array_equal(self.sign[image], self.sign)):  # fmt: skip
            raise ValueError("a reflection is its own inverse: image[image] = identity, equal signs")

    def restricted(self, keep: np.ndarray) -> Mirror:
        """The reflection of the unknowns `keep` (a set closed under it), renumbered 0..len(keep)−1."""
        position = np.full(self.image.size, -1)
        position[keep] = np.arange(keep.size)
        image = position[self.image[keep]]
        if (image < 0).any():
            raise ValueError("the unknowns kept are not closed under the reflection")
        return Mirror(image, self.sign[keep])

    def classes(self) -> tuple[sparse.csr_matrix, sparse.csr_matrix]:
        """Orthonormal bases (unknowns, class size) of the even and the odd vectors: (e_a ± s e_b)/√2 for a
        pair a < b = image[a] of sign s, e_a alone for an unknown that is its own image (even for s = +1,
        odd for s = −1)."""
        n = self.image.size
        index = np.arange(n)
        pair = index < self.image
        own = index == self.image
        a, b, s = index[pair], self.image[pair], self.sign[pair]
        bases = []
        for parity in (1.0, -1.0):
            alone = index[own & (self.sign == parity)]
            columns = a.size + alone.size
            rows = np.concatenate([a, b, alone])
            cols = np.concatenate([np.arange(a.size), np.arange(a.size), a.size + np.arange(alone.size)])
            values = np.concatenate([np.full(a.size, np.sqrt(0.5)), parity * s * np.sqrt(0.5),
                                     np.ones(alone.size)])  # fmt: skip
            bases.append(sparse.csr_matrix((values, (rows, cols)), shape=(n, columns)))
        return bases[0], bases[1]
