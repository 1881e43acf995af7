"""Build an FMU of a state-space torsion model, with the backend and FMI version asked for.

Each backend lays out its FMU in a temporary folder (:mod:`fmu_build.pythonfmu_backend`,
:mod:`fmu_build.native`); both take their modelDescription from :mod:`fmu_build.model_description`. This
module checks the request, names the model and writes the result atomically.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from modal_model import InputError
from modal_model.statespace import TorsionStateSpace

from .model_description import Identity, build_metadata, model_guid, model_identifier, variable_descriptions
from .native import build_native
from .pythonfmu_backend import build_pythonfmu

BACKENDS = ("pythonfmu", "native")


def build_fmu(
    model: TorsionStateSpace,
    path: str | Path,
    *,
    case_name: str,
    attach_station: str,
    backend: str = "pythonfmu",
    experiment: tuple[float, float] | None = None,
    fmi_version: int = 2,
) -> Path:
    """Write an FMU of `model` to `path` (atomically).

    Parameters
    ----------
    model : TorsionStateSpace
        From :meth:`modal_model.Case.statespace`.
    path : str or Path
        Target ``.fmu`` file; its folder must exist.
    case_name : str
        Case name, part of the model identifier ``lvtorsion_<case>_<assumption>``.
    attach_station : str
        Name of the attachment station (for the variable descriptions).
    backend : {"pythonfmu", "native"}
        A pythonfmu FMU (needs Python with numpy where it runs) or a native one compiled from generated C
        (:mod:`fmu_build.native`).
    experiment : tuple of float, optional
        (stop time, communication step) [s] for the modelDescription's ``DefaultExperiment``.
    fmi_version : {2, 3}
        FMI 3.0 from the native backend only (pythonfmu writes FMI 2.0).

    Returns
    -------
    Path
        The FMU written.
    """
    path = Path(path)
    if backend not in BACKENDS:
        raise InputError("--backend", f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    if fmi_version not in (2, 3):
        raise InputError("--fmi-version", f"must be 2 or 3; got {fmi_version!r}")
    if fmi_version == 3 and backend != "native":
        raise InputError("--fmi-version", "FMI 3.0 FMUs come from the native backend (--backend native)")
    if path.suffix != ".fmu":
        raise InputError("-o", f"the FMU file name must end in .fmu; got {str(path)!r}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError("-o", f"folder {str(folder)!r} does not exist")
    identifier = model_identifier(case_name, model.assumption)
    description = build_metadata(model, case_name, backend)
    identity = Identity(
        identifier,
        model_guid(model, identifier, description, f"{backend}-fmi{fmi_version}"),
        description,
        variable_descriptions(model, attach_station),
        experiment,
    )
    with tempfile.TemporaryDirectory(prefix="lvtorsion_fmu_") as tmp:
        if backend == "native":
            final = build_native(model, Path(tmp), identity, fmi_version)
        else:
            final = build_pythonfmu(model, Path(tmp), identity)
        partial = folder / f".{path.name}.partial"
        try:
            shutil.copyfile(final, partial)
            partial.replace(path)
        except OSError as exc:
            partial.unlink(missing_ok=True)
            raise InputError("-o", f"cannot write {str(path)!r}: {exc.strerror}") from None
    return path
