"""Physics of lvtorsion: propellant shear modes, vehicle torsion modes, coupling, state-space reduction.

This layer imports no FMU, fmpy, plotting or command-line code.
"""

from importlib import metadata

from .asymptotic import asymptotic_shear_modes
from .case import Case, builtin_cases, load_case
from .errors import InputError
from .propellant import BOUNDARIES, HollowCylinder, ShearModes, shear_modes
from .radial_fe import radial_fe_modes
from .viscoelastic import ViscoelasticModulus, loss_factor, viscoelastic_frequency

__all__ = [
    "BOUNDARIES",
    "Case",
    "HollowCylinder",
    "InputError",
    "ShearModes",
    "ViscoelasticModulus",
    "asymptotic_shear_modes",
    "builtin_cases",
    "load_case",
    "loss_factor",
    "radial_fe_modes",
    "shear_modes",
    "tool_version",
    "viscoelastic_frequency",
]


def tool_version() -> str:
    """The installed lvtorsion version (every answer and FMU records it)."""
    try:
        return metadata.version("lvtorsion")
    except metadata.PackageNotFoundError:  # a source tree without installation
        return "unknown (source tree)"
