"""Turns a state-space torsion model into an FMU: FMI 2.0 or 3.0, co-simulation, native Model Exchange.

Public names (``__all__``, the reference in docs/PYTHON.md) load with their modules on first use.
"""

from modal_model.lazy import lazy_names

#: Public name -> the module that defines it.
_WHERE = {
    "build_fmu": ".builder",
    "fmu_file_name": ".builder",
    "read_provenance": ".builder",
    "BACKENDS": ".builder",
    "FMI_VERSIONS": ".native",
}

__all__ = sorted(_WHERE)

__getattr__, __dir__ = lazy_names(__name__, _WHERE)
