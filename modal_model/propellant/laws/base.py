"""What a propellant law is: the few quantities through which it enters every model.

A law says how the propellant's shear modulus depends on frequency (and time). Every coupled model
(slices, continuum grain, solid grain) is built from stiffness matrices that scale with the modulus (the
correspondence principle: a homogeneous propellant's stiffness in any fixed shapes is its modulus times a
shape matrix), so a law contributes only

* the modulus of the static (constraint-mode) stiffness, and per shear mode the frequency whose square
  times the mode's generalized mass is its stiffness (:meth:`PropellantLaw.mode_frequencies`);
* Maxwell branches (τ_i, g_i / G0): internal states that relax part of the stiffness, for a causal
  lossy material;
* its complex modulus G*(ω), for the exact frequency-domain reference, where it is a material law;
* its storage modulus, for the loss-modulus damping;
* whether the propellant deforms at all (the rigid law), and whether it damps itself (then the
  ``[damping]`` propellant settings do not apply and reports give its damped poles).

The registry (:mod:`modal_model.propellant.laws`) feeds the assumptions, the command-line choices, the plot
styles and the compatibility checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..prony import PronyMaterial
from ..viscoelastic import ViscoelasticModulus


@dataclass(frozen=True)
class Materials:
    """The propellant's material data beyond G0, as the case gives it (each law takes what it needs).

    Attributes
    ----------
    viscoelastic : ViscoelasticModulus or None
        The report's storage (and loss) power laws, eqs 2-37, 2-38.
    prony : PronyMaterial or None
        The Prony series with its fit and WLF shift.
    temperature : float or None
        The propellant's temperature [K].
    """

    viscoelastic: ViscoelasticModulus | None = None
    prony: PronyMaterial | None = None
    temperature: float | None = None


@dataclass(frozen=True)
class PropellantLaw:
    """The elastic behaviour; each law overrides what differs (one module per law).

    Class attributes: `name` (the assumption's name on the command line and in case files), `label`
    (titles and legends), `color` (every figure), `needs` (what a case must give, for the refusal),
    `deformable` (False: a propellant rigid in shear), `own_loss` (damped by the material itself),
    `temperature_dependent` (``--temperature`` acts on it), `rank` (the order of the assumptions).
    """

    name: ClassVar[str] = ""
    rank: ClassVar[int] = 100  # report order: elastic, viscoelastic, prony, rigid, then any other law
    label: ClassVar[str] = ""
    color: ClassVar[str] = "tab:olive"
    needs: ClassVar[str] = ""
    deformable: ClassVar[bool] = True
    own_loss: ClassVar[bool] = False
    per_mode: ClassVar[bool] = False  # a modulus per mode (at its own frequency), not a material law
    temperature_dependent: ClassVar[bool] = False

    @classmethod
    def from_materials(cls, materials: Materials) -> PropellantLaw | None:
        """The law with the case's data, or None if the case lacks it."""
        return cls()

    def static_modulus(self, g0: float) -> float:
        """The modulus [Pa] of the static stiffness (constraint modes, the zero-frequency limit)."""
        return g0

    def mode_frequencies(self, omega: np.ndarray, g0: float) -> np.ndarray:
        """Frequencies [rad/s] whose squares times the generalized masses are the modes' stiffnesses, given
        the elastic (G0) mode frequencies `omega`."""
        return np.asarray(omega, dtype=float) * np.sqrt(self.static_modulus(g0) / g0)

    def branches(self, g0: float) -> tuple[tuple[float, float], ...]:
        """Maxwell branches (τ_i [s], g_i / G0): a branch adds g_i / G0 of the elastic stiffness through an
        internal state that relaxes with τ_i."""
        return ()

    def complex_modulus(self, omega: np.ndarray, g0: float) -> np.ndarray | None:
        """G*(ω) [Pa] for ω [rad/s] (None: not a material law, so no exact frequency-domain reference)."""
        return np.full(np.shape(omega), g0, dtype=complex)

    def storage_modulus(self, omega: np.ndarray, g0: float) -> np.ndarray:
        """G′(ω) [Pa], the loss-modulus damping's denominator."""
        return np.full(np.shape(omega), g0)

    def at_temperature(self, temperature: float) -> PropellantLaw:
        """The law at another temperature [K] (only a temperature-dependent law changes)."""
        return self

    def describe(self) -> dict:
        """What the law is, as plain data for the records of an answer."""
        return {"law": self.name}

    def text(self) -> str:
        """What the law is, in words for a report."""
        return self.name
