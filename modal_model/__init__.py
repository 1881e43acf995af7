"""Physics of lvtorsion: propellant shear modes, vehicle torsion modes, coupling, state-space reduction.

This layer imports no FMU, fmpy, plotting or command-line code. Its public names (``__all__``, the
reference in docs/PYTHON.md) load with their modules on first use (:mod:`modal_model.lazy`).
"""

from .lazy import lazy_names

#: Public name -> the module that defines it.
_WHERE = {
    "Case": ".case",
    "builtin_cases": ".case",
    "load_case": ".case",
    "InputError": ".errors",
    "ToolchainError": ".errors",
    "ModelOptions": ".models",
    "torsion_model": ".models",
    "full_torsion_model": ".models",
    "case_models": ".models",
    "Reduction": ".statespace.reduction",
    "reduce_model": ".statespace.reduction",
    "TorsionStateSpace": ".statespace.model",
    "parametric_model": ".tunable",
    "ParametricModel": ".statespace.parametric",
    "BOUNDARIES": ".propellant.shear_modes",
    "HollowCylinder": ".propellant.shear_modes",
    "ShearModes": ".propellant.shear_modes",
    "shear_modes": ".propellant.shear_modes",
    "asymptotic_shear_modes": ".propellant.asymptotic",
    "radial_fe_modes": ".grain.radial_fe",
    "ViscoelasticModulus": ".propellant.viscoelastic",
    "loss_factor": ".propellant.viscoelastic",
    "viscoelastic_frequency": ".propellant.viscoelastic",
}

__all__ = sorted([*_WHERE, "tool_version"])

__getattr__, __dir__ = lazy_names(__name__, _WHERE)


def tool_version() -> str:
    """The installed lvtorsion version (every answer and FMU records it)."""
    from importlib import metadata  # here: 50 ms that `import modal_model` and `--help` need not pay

    try:
        return metadata.version("lvtorsion")
    except metadata.PackageNotFoundError:  # a source tree without installation
        return "unknown (source tree)"
