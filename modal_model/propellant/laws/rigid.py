"""The rigid propellant: infinitely stiff in shear, its inertia moves with the case (the elastic models tend
to it as G0 → ∞, tested)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import PropellantLaw
from .registry import register


@register
@dataclass(frozen=True)
class Rigid(PropellantLaw):
    name = "rigid"
    rank = 3
    label = "rigid"
    color = "tab:gray"
    deformable = False

    def complex_modulus(self, omega, g0):
        return np.full(np.shape(omega), np.inf, dtype=complex)
