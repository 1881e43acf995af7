"""Build an FMI 2.0 co-simulation FMU of a state-space torsion model with pythonfmu.

The FMU holds one slave module generated from :mod:`fmu_build.slave_template` under a name unique to the
case and assumption, the matrices as an .npz resource, and a modelDescription.xml that pythonfmu writes
and this module completes: unit definitions and ``unit`` attributes (pythonfmu has no unit argument),
``ModelStructure/InitialUnknowns`` (pythonfmu omits it, which fails validation) and output dependencies,
and the build metadata in the description.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import tempfile
import uuid
import zipfile
from importlib import metadata
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from modal_model import InputError
from modal_model.statespace import TorsionStateSpace, slice_output

from . import slave_template

TEMPLATE_CLASS = "TorsionSlave"

#: Our unit strings -> (FMI unit name, SI base-unit exponents).
UNITS = {
    "N*m": ("N.m", {"kg": 1, "m": 2, "s": -2}),
    "rad": ("rad", {"rad": 1}),
    "rad/s": ("rad/s", {"rad": 1, "s": -1}),
    "rad/s^2": ("rad/s2", {"rad": 1, "s": -2}),
    "Pa": ("Pa", {"kg": 1, "m": -1, "s": -2}),
}

DESCRIPTIONS = {
    "torque": "roll torque applied at station {station}",
    "attach_angle": "vehicle roll angle at the propellant attachment station {attach}",
    "attach_rate": "vehicle roll rate at the propellant attachment station {attach}",
    "attach_accel": "vehicle roll acceleration at the propellant attachment station {attach}",
    "angle": "vehicle roll angle at the input station {station}",
    "twist": "attach_angle minus the roll angle at the input station",
    "propellant_interface_torque": "torque carried by the propellant bonds, all slices",
}

#: Per-slice outputs: prefix -> description of the slice bonded at {slice}.
SLICE_DESCRIPTIONS = {
    "propellant_twist": "rotation of the free face of the propellant slice at station {slice} relative to "
    "its bonded face",
    "propellant_interface_torque": "torque carried by the bond of the propellant slice at station {slice}",
    "propellant_interface_shear_stress": "bond shear stress of the propellant slice at station {slice}: its "
    "bond torque / (2 pi a^2 l_s)",
}


def model_identifier(case_name: str, assumption: str) -> str:
    """``lvtorsion_<case>_<assumption>``, a valid C and Python identifier."""
    return re.sub(r"\W", "_", f"lvtorsion_{case_name}_{assumption}")


def tool_version() -> str:
    try:
        return metadata.version("lvtorsion")
    except metadata.PackageNotFoundError:  # running from a source tree without installation
        return "unknown"


def variable_descriptions(model: TorsionStateSpace, attach: str) -> dict[str, str]:
    """Signal name -> description, input first, then the outputs in value-reference order."""
    station = model.settings.get("input_station", "?")
    slices = {}
    if model.second_order is not None:
        for s in model.second_order.coupled.slices:
            for prefix in SLICE_DESCRIPTIONS:
                slices[slice_output(prefix, s.station)] = SLICE_DESCRIPTIONS[prefix].format(slice=s.station)
    out = {}
    for name in [*model.input_units, *model.output_units]:
        if name in slices:
            out[name] = slices[name]
            continue
        key = "torque" if name.endswith("_torque") and name != "propellant_interface_torque" else name
        key = "angle" if name.endswith("_angle") and name != "attach_angle" else key
        out[name] = DESCRIPTIONS[key].format(station=station, attach=attach)
    return out


def slave_source(identifier: str) -> str:
    """The template module's source with its slave class renamed to `identifier`."""
    source = Path(slave_template.__file__).read_text()
    pattern = rf"^class {TEMPLATE_CLASS}\(Fmi2Slave\):"
    if len(re.findall(pattern, source, flags=re.M)) != 1:
        raise RuntimeError("slave template: expected exactly one slave class declaration")
    return re.sub(pattern, f"class {identifier}(Fmi2Slave):", source, flags=re.M)


def model_guid(model: TorsionStateSpace, identifier: str, description: str, backend: str) -> str:
    """A GUID that is a hash of the model (matrices, names, units), its metadata, the backend and the tool
    version: the same inputs always build the same FMU, a different model never shares a GUID."""
    digest = hashlib.sha256(f"{identifier}|{backend}|{tool_version()}|{description}".encode())
    for name, array in sorted(model.arrays().items()):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return str(uuid.UUID(digest.hexdigest()[:32]))


def finish_model_description(
    root: ElementTree.Element, model: TorsionStateSpace, description: str, guid: str
) -> bytes:
    """Complete a modelDescription tree: GUID, description, version, units, model structure; return the XML.

    Shared by both backends: the pythonfmu one parses what pythonfmu wrote (its random, time-based GUID and
    its build time are replaced, so the file is reproducible), the native one starts from
    :func:`base_model_description`.
    """
    root.set("guid", guid)
    root.attrib.pop("generationDateAndTime", None)
    root.set("description", description)
    root.set("version", tool_version())
    units = {**model.input_units, **model.output_units}
    # UnitDefinitions follows CoSimulation in the FMI 2.0 schema's element order.
    definitions = ElementTree.Element("UnitDefinitions")
    for ours in dict.fromkeys(units.values()):
        name, exponents = UNITS[ours]
        unit = ElementTree.SubElement(definitions, "Unit", name=name)
        ElementTree.SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})
    position = list(root).index(root.find("CoSimulation")) + 1
    root.insert(position, definitions)
    index = {}
    for i, variable in enumerate(root.find("ModelVariables"), start=1):
        index[variable.get("name")] = i
        variable.find("Real").set("unit", UNITS[units[variable.get("name")]][0])
    # Outputs: direct feedthrough (D != 0) depends on the input; the rest on the state only.
    d = np.asarray(model.ss.D)[:, 0]
    input_index = str(index[next(iter(model.input_units))])
    structure = root.find("ModelStructure")
    if structure is None:
        structure = ElementTree.SubElement(root, "ModelStructure")
    for child in list(structure):
        structure.remove(child)
    outputs = ElementTree.SubElement(structure, "Outputs")
    initial = ElementTree.SubElement(structure, "InitialUnknowns")
    for name, feedthrough in zip(model.output_units, d, strict=True):
        deps = input_index if feedthrough != 0.0 else ""
        for parent in (outputs, initial):
            ElementTree.SubElement(parent, "Unknown", index=str(index[name]), dependencies=deps)
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_metadata(model: TorsionStateSpace, case_name: str, backend: str) -> str:
    """The description attribute: case, assumption, damping, settings, backend, tool version."""
    meta = {
        "case": case_name,
        "assumption": model.assumption,
        "damping": model.damping.describe(),
        "settings": model.settings,
        "backend": backend,
        "tool": f"lvtorsion {tool_version()}",
    }
    return f"lvtorsion torsion model, {json.dumps(meta, sort_keys=True)}"


BACKENDS = ("pythonfmu", "native")


def build_fmu(
    model: TorsionStateSpace,
    path: str | Path,
    *,
    case_name: str,
    attach_station: str,
    backend: str = "pythonfmu",
) -> Path:
    """Write an FMI 2.0 co-simulation FMU of `model` to `path` (atomically).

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

    Returns
    -------
    Path
        The FMU written.
    """
    path = Path(path)
    if backend not in BACKENDS:
        raise InputError("--backend", f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    if path.suffix != ".fmu":
        raise InputError("-o", f"the FMU file name must end in .fmu; got {str(path)!r}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError("-o", f"folder {str(folder)!r} does not exist")
    identifier = model_identifier(case_name, model.assumption)
    description = build_metadata(model, case_name, backend)
    descriptions = variable_descriptions(model, attach_station)
    with tempfile.TemporaryDirectory(prefix="lvtorsion_fmu_") as tmp:
        if backend == "native":
            from .native import build_native

            final = build_native(model, Path(tmp), identifier, description, descriptions)
        else:
            final = _build_pythonfmu(model, Path(tmp), identifier, description, descriptions)
        partial = folder / f".{path.name}.partial"
        try:
            shutil.copyfile(final, partial)
            partial.replace(path)
        except OSError as exc:
            partial.unlink(missing_ok=True)
            raise InputError("-o", f"cannot write {str(path)!r}: {exc.strerror}") from None
    return path


def _build_pythonfmu(
    model: TorsionStateSpace, tmp_path: Path, identifier: str, description: str, descriptions: dict[str, str]
) -> Path:
    """The pythonfmu FMU in `tmp_path`; returns its path."""
    from pythonfmu.builder import FmuBuilder

    script = tmp_path / f"{identifier}.py"
    script.write_text(slave_source(identifier))
    np.savez(
        tmp_path / slave_template.MODEL_FILE,
        **model.arrays(),
        description_keys=np.array(list(descriptions), dtype=str),
        description_values=np.array(list(descriptions.values()), dtype=str),
    )
    built = FmuBuilder.build_FMU(
        script,
        dest=tmp_path / "build" / f"{identifier}.fmu",
        project_files=[tmp_path / slave_template.MODEL_FILE],
        canGetAndSetFMUstate=True,
        canSerializeFMUstate=True,
    )
    final = tmp_path / "final.fmu"
    with zipfile.ZipFile(built) as source, zipfile.ZipFile(final, "w", zipfile.ZIP_DEFLATED) as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                guid = model_guid(model, identifier, description, "pythonfmu")
                data = finish_model_description(ElementTree.fromstring(data), model, description, guid)
            target.writestr(item, data)
    return final
