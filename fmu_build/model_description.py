"""The one modelDescription writer of every backend, and the model's identity: identifier, GUID, metadata.

Each backend says only what is its own (the CoSimulation capabilities, its source files, its generation
tool); variables, units, log categories and the model structure come from the model here, so the backends
cannot drift apart. Nothing here depends on the build time or host: the same model always gives the same
bytes (FMI 2.0 schema, element order fmiModelDescription > CoSimulation, UnitDefinitions, LogCategories,
DefaultExperiment, ModelVariables, ModelStructure).
"""

from __future__ import annotations

import hashlib
import json
import re
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import metadata
from xml.etree import ElementTree

import numpy as np

from modal_model.statespace import TorsionStateSpace, slice_output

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

#: The log categories of every backend: each one logs its refusals (status fmi2Error) under this one.
LOG_CATEGORIES = {"logStatusError": "Errors: calls the FMI state machine forbids, refused inputs and steps"}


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
    relative = model.settings.get("rigid_roll") == "exclude"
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
        if relative and key in ("attach_angle", "attach_rate", "attach_accel", "angle"):
            out[name] += ", relative to the rigid-body roll (not in this FMU)"
    return out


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


def model_guid(model: TorsionStateSpace, identifier: str, description: str, backend: str) -> str:
    """A GUID that is a hash of the model (matrices, names, units), its metadata, the backend and the tool
    version: the same inputs always build the same FMU, a different model never shares a GUID."""
    digest = hashlib.sha256(f"{identifier}|{backend}|{tool_version()}|{description}".encode())
    for name, array in sorted(model.arrays().items()):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return str(uuid.UUID(digest.hexdigest()[:32]))


@dataclass(frozen=True)
class Identity:
    """What names one FMU, whatever the backend.

    Attributes
    ----------
    identifier, guid, description : str
        Model identifier, GUID (:func:`model_guid`) and description attribute (:func:`build_metadata`).
    descriptions : mapping
        Variable name -> description (:func:`variable_descriptions`).
    experiment : tuple of float, optional
        The ``DefaultExperiment``: (stop time, step) [s], e.g. the case's chug run.
    """

    identifier: str
    guid: str
    description: str
    descriptions: Mapping[str, str]
    experiment: tuple[float, float] | None = None


def model_description(
    model: TorsionStateSpace,
    identity: Identity,
    *,
    generation_tool: str,
    cosimulation: Mapping[str, str],
    source_files: Sequence[str] = (),
) -> bytes:
    """The modelDescription.xml of `model` (FMI 2.0 co-simulation), as UTF-8 bytes.

    Parameters
    ----------
    model : TorsionStateSpace
        Its input and outputs become the variables: value reference 0 the input, 1..n the outputs in the
        model's order; an output depends on the input where D has a nonzero entry (direct feedthrough).
    identity : Identity
    generation_tool : str
        Who generated it (the backend says which).
    cosimulation : mapping
        The backend's CoSimulation capability flags, as FMI attribute name -> "true"/"false".
    source_files : sequence of str
        Files under ``sources/`` (FMI 2.0 ``SourceFiles``), for a backend that ships its C code.
    """
    identifier = identity.identifier
    root = ElementTree.Element(
        "fmiModelDescription",
        fmiVersion="2.0",
        modelName=identifier,
        guid=identity.guid,
        description=identity.description,
        author="lvtorsion",
        version=tool_version(),
        generationTool=generation_tool,
        variableNamingConvention="structured",
    )
    cs = ElementTree.SubElement(root, "CoSimulation", modelIdentifier=identifier, **cosimulation)
    if source_files:
        files = ElementTree.SubElement(cs, "SourceFiles")
        for name in source_files:
            ElementTree.SubElement(files, "File", name=name)
    units = {**model.input_units, **model.output_units}
    definitions = ElementTree.SubElement(root, "UnitDefinitions")
    for ours in dict.fromkeys(units.values()):
        name, exponents = UNITS[ours]
        unit = ElementTree.SubElement(definitions, "Unit", name=name)
        ElementTree.SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})
    categories = ElementTree.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES.items():
        ElementTree.SubElement(categories, "Category", name=name, description=text)
    if identity.experiment is not None:
        stop, step = identity.experiment
        ElementTree.SubElement(
            root, "DefaultExperiment", startTime="0", stopTime=repr(float(stop)), stepSize=repr(float(step))
        )
    variables = ElementTree.SubElement(root, "ModelVariables")
    (input_name,) = model.input_units
    for vr, name in enumerate(units):
        causality = "input" if name == input_name else "output"
        variable = ElementTree.SubElement(
            variables,
            "ScalarVariable",
            name=name,
            valueReference=str(vr),
            description=identity.descriptions[name],
            causality=causality,
            variability="continuous",
        )
        real = {"unit": UNITS[units[name]][0]}
        if causality == "input":
            real["start"] = "0"
        ElementTree.SubElement(variable, "Real", real)
    # ModelStructure indices are 1-based positions in ModelVariables: the input is 1, output k is k + 2.
    structure = ElementTree.SubElement(root, "ModelStructure")
    outputs = ElementTree.SubElement(structure, "Outputs")
    initial = ElementTree.SubElement(structure, "InitialUnknowns")
    for k, feedthrough in enumerate(np.asarray(model.ss.D)[:, 0]):
        deps = "1" if feedthrough != 0.0 else ""
        for parent in (outputs, initial):
            ElementTree.SubElement(parent, "Unknown", index=str(k + 2), dependencies=deps)
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)
