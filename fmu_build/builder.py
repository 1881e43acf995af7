"""Build an FMU of a state-space torsion model, with the backend and FMI version asked for.

Each backend lays out its FMU in a temporary folder (:mod:`fmu_build.pythonfmu_backend`,
:mod:`fmu_build.native`); both take their modelDescription from :mod:`fmu_build.model_description`. This
module checks the request, names the model and writes the result atomically.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile
from pathlib import Path

from modal_model import InputError
from modal_model.errors import require
from modal_model.statespace.model import TorsionStateSpace
from modal_model.statespace.parametric import TunableStateSpace
from modal_model.units import quantity_in

from .model_description import (
    PROVENANCE_FILE,
    Identity,
    model_guid,
    model_identifier,
    provenance,
    summary_sentence,
    variable_descriptions,
)
from .native import FMI_VERSIONS, build_native
from .pythonfmu_backend import build_pythonfmu

#: The backends, each with the FMI versions it writes.
BACKENDS = {"pythonfmu": (2,), "native": FMI_VERSIONS}


def check_request(backend: str, fmi_version: int) -> None:
    """Refuse an unknown backend or a version the backend does not write (naming the field)."""
    if backend not in BACKENDS:
        raise InputError("backend", f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    if fmi_version not in BACKENDS[backend]:
        versions = ", ".join(str(v) for v in BACKENDS[backend])
        hint = "; FMI 3.0 FMUs come from the native backend" if fmi_version == 3 else ""
        message = f"the {backend} backend writes FMI {versions}; got {fmi_version!r}{hint}"
        raise InputError("fmi_version", message)


def fmu_file_name(model: TorsionStateSpace) -> str:
    """The default file name: the model identifier and a tag for each setting that changes the answer away
    from the case's defaults (temperature, coupling model, basis, rigid roll, reduction, undamped).

    Parameters
    ----------
    model : TorsionStateSpace

    Returns
    -------
    str
    """
    require(model, TorsionStateSpace, "model", "a model (torsion_model)")
    settings = model.settings
    tags = []
    temperature = settings.get("temperature_k")
    if temperature is not None:
        tags.append(f"T{temperature - 273.15:+.0f}C")
    if settings.get("coupling_model", "slices") != "slices":
        tags.append(settings["coupling_model"])
    if settings.get("basis") == "free-free":
        tags.append("free-free")
    if settings.get("rigid_roll") == "exclude":
        tags.append("elastic-part")
    if settings.get("undamped"):
        tags.append("undamped")
    reduction = settings.get("reduction", {})
    if reduction.get("method") == "none":
        tags.append("full")
    elif "tolerance" not in reduction and "states" in reduction:
        tags.append(f"{reduction['states']}states")
    return "_".join([model_identifier(model.case, model.assumption), *tags]) + ".fmu"


def build_fmu(
    model: TorsionStateSpace | TunableStateSpace,
    path: str | Path,
    *,
    backend: str = "pythonfmu",
    experiment: tuple[float, float] | None = None,
    fmi_version: int = 2,
) -> Path:
    """Write an FMU of `model` to `path` (atomically).

    Parameters
    ----------
    model : TorsionStateSpace or TunableStateSpace
        From :func:`modal_model.models.torsion_model`; it names its case and attachment station. A
        :class:`~modal_model.statespace.parametric.TunableStateSpace` (e.g.
        :meth:`~modal_model.statespace.parametric.TemperatureModel.tunable`) gives an FMU whose parameters
        (FMI ``causality="parameter"``, ``variability="fixed"``) are set before initialization ends.
    path : str or Path
        Target ``.fmu`` file; its folder must exist.
    backend : {"pythonfmu", "native"}
        A pythonfmu FMU (needs Python with numpy where it runs) or a native one compiled from generated C
        (:mod:`fmu_build.native`).
    experiment : tuple, optional
        (stop time, communication step) [s] or with units, for the modelDescription's
        ``DefaultExperiment``.
    fmi_version : {2, 3}
        FMI 3.0 from the native backend only (pythonfmu writes FMI 2.0).

    Returns
    -------
    Path
        The FMU written.
    """
    require(
        model, TorsionStateSpace | TunableStateSpace, "model", "a model of torsion_model or parametric_model"
    )
    require(path, str | Path, "output", "a file name ending in .fmu")
    path = Path(path)
    check_request(backend, fmi_version)
    if experiment is not None:
        if not (isinstance(experiment, tuple | list) and len(experiment) == 2):
            raise InputError("experiment", f"must be (stop time, step); got {experiment!r}")
        experiment = tuple(quantity_in(v, "s", "experiment") for v in experiment)
    if path.suffix != ".fmu":
        raise InputError("output", f"the FMU file name must end in .fmu; got {str(path)!r}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError("output", f"folder {str(folder)!r} does not exist")
    fixed, parameters, terms = model, (), {}
    if isinstance(model, TunableStateSpace):
        fixed, parameters, terms = model.model, model.parameters, model.arrays()
    identifier = model_identifier(fixed.case, fixed.assumption)
    record = provenance(model, backend)
    identity = Identity(
        identifier,
        model_guid(fixed, identifier, record, f"{backend}-fmi{fmi_version}", terms),
        summary_sentence(fixed, backend, parameters),
        variable_descriptions(fixed),
        experiment,
    )
    with tempfile.TemporaryDirectory(prefix="lvtorsion_fmu_") as tmp:
        if backend == "native":
            final = build_native(model, Path(tmp), identity, fmi_version)
        else:
            final = build_pythonfmu(model, Path(tmp), identity)
        with zipfile.ZipFile(final, "a", compression=zipfile.ZIP_DEFLATED) as fmu:
            fmu.writestr(zipfile.ZipInfo(PROVENANCE_FILE, date_time=(1980, 1, 1, 0, 0, 0)), record)
        partial = folder / f".{path.name}.partial"
        try:
            shutil.copyfile(final, partial)
            partial.replace(path)
        except OSError as exc:
            partial.unlink(missing_ok=True)
            raise InputError("output", f"cannot write {str(path)!r}: {exc.strerror}") from None
    return path


def read_provenance(path: str | Path) -> dict:
    """The provenance an lvtorsion FMU carries (:data:`~fmu_build.model_description.PROVENANCE_FILE`), or
    InputError for a file that is not one.

    Parameters
    ----------
    path : str or Path
        An FMU lvtorsion wrote.

    Returns
    -------
    dict
        The model's record, the builder's settings and versions.
    """
    require(path, str | Path, "fmu", "the path of an FMU")
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as fmu:
            return json.loads(fmu.read(PROVENANCE_FILE))
    except FileNotFoundError:
        raise InputError("fmu", f"no such file {str(path)!r}") from None
    except (zipfile.BadZipFile, IsADirectoryError):
        raise InputError("fmu", f"{str(path)!r} is not an FMU (not a zip archive)") from None
    except KeyError:
        raise InputError(
            "fmu", f"{str(path)!r} has no {PROVENANCE_FILE}: not written by this lvtorsion"
        ) from None
