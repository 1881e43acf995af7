"""Coupling kinds as types, as the propellant laws are: how the propellant's component model meets the
vehicle (the slices in either basis, the continuum, the solid, or a kind of one's own), each building its
part of the coupled second-order model for a deformable law and for a rigid one (the law's limit).

A kind is a :class:`CouplingKind` subclass decorated with :func:`register`; :func:`modal_model.coupled.
assembly.assemble` looks it up by the system's coupling model and the basis, so nothing switches on
them. Registering also lets a case name the kind's coupling model (``[coupling] model``). The seam test
(``tests/modal_model/test_coupling_kinds.py``) registers a toy kind, a torsional oscillator per station,
and runs it through the state space and an FMU.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import InputError
from ..grain.continuum import RADIAL_ELEMENTS
from ..propellant.shear_modes import check_modes
from .system import accept_coupling_model


@dataclass(frozen=True)
class AssemblyOptions:
    """What a kind builds with: the basis, its modes (None: the kind's default), the vehicle's, the
    fixed-interface residual vector, the continuum mesh across the wall, the free-free stress rows."""

    basis: str = "fixed-interface"
    propellant_modes: int | None = None
    vehicle_modes: int | None = None
    residual: bool = True
    grain_radial_elements: int = RADIAL_ELEMENTS
    stress_constraint: bool = False

    def modes(self, kind: CouplingKind) -> int:
        return check_modes(kind.default_modes if self.propellant_modes is None else self.propellant_modes)


class CouplingKind:
    """One coupling kind (`coupling_model`, `basis`: what selects it; `default_modes`)."""

    coupling_model: ClassVar[str]
    basis: ClassVar[str]
    default_modes: ClassVar[int] = 12

    def deformable(self, system, law, damping, options: AssemblyOptions):
        """The :class:`~modal_model.coupled.coupled_model.CoupledModel` of a propellant that deforms."""
        raise NotImplementedError

    def rigid(self, system, law, damping, options: AssemblyOptions):
        """The coupled model of a propellant rigid in shear (no propellant coordinates)."""
        raise NotImplementedError


#: (coupling model, basis) -> kind.
_KINDS: dict[tuple[str, str], CouplingKind] = {}


def register(cls: type[CouplingKind]) -> type[CouplingKind]:
    """Class decorator: make `cls` the kind of its (coupling model, basis)."""
    _KINDS[(cls.coupling_model, cls.basis)] = cls()
    accept_coupling_model(cls.coupling_model)
    return cls


def unregister(cls: type[CouplingKind]) -> None:
    """Remove a kind (a test's toy)."""
    _KINDS.pop((cls.coupling_model, cls.basis), None)


def coupling_kind(coupling_model: str, basis: str) -> CouplingKind:
    """The kind of a coupling model in a basis, or InputError naming the bases it has."""
    kind = _KINDS.get((coupling_model, basis))
    if kind is None:
        bases = " and ".join(b for m, b in _KINDS if m == coupling_model) or "no"
        raise InputError(
            "basis",
            f"the {coupling_model} grain is reduced in its {bases} basis only (free-free is the report's "
            "synthesis of the slices)",
        )
    return kind
