"""Physics of lvtorsion: propellant shear modes, vehicle torsion modes, coupling, state-space reduction.

This layer imports no FMU, fmpy, plotting or command-line code. Its public names load with their modules
on first use (PEP 562), so ``import modal_model`` and the command line's ``--version`` and ``--help``
load none of numpy's heavier companions until a name that needs them is asked for.
"""

import importlib
from importlib import metadata

#: Public name -> the module that defines it.
_WHERE = {
    "BOUNDARIES": ".propellant.shear_modes",
    "HollowCylinder": ".propellant.shear_modes",
    "ShearModes": ".propellant.shear_modes",
    "shear_modes": ".propellant.shear_modes",
    "Case": ".case",
    "builtin_cases": ".case",
    "load_case": ".case",
    "InputError": ".errors",
    "asymptotic_shear_modes": ".propellant.asymptotic",
    "radial_fe_modes": ".grain.radial_fe",
    "ViscoelasticModulus": ".propellant.viscoelastic",
    "loss_factor": ".propellant.viscoelastic",
    "viscoelastic_frequency": ".propellant.viscoelastic",
}

__all__ = sorted([*_WHERE, "tool_version"])


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_WHERE[name], __name__), name)
    globals()[name] = value  # once: later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


def tool_version() -> str:
    """The installed lvtorsion version (every answer and FMU records it)."""
    try:
        return metadata.version("lvtorsion")
    except metadata.PackageNotFoundError:  # a source tree without installation
        return "unknown (source tree)"
