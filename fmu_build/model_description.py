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
from xml.etree import ElementTree

import numpy as np

from modal_model import tool_version
from modal_model.statespace.model import TorsionStateSpace
from modal_model.statespace.outputs import DISPLAY_UNITS, UNITS
from modal_model.statespace.parametric import TunableParameter
from modal_model.statespace.ports import Signals

#: The log categories of every backend: each one logs its refusals (status fmi2Error) under this one.
LOG_CATEGORIES = {"logStatusError": "Errors: calls the FMI state machine forbids, refused inputs and steps"}


def model_identifier(case_name: str, assumption: str) -> str:
    """``lvtorsion_<case>_<assumption>``, a valid C and Python identifier."""
    return re.sub(r"\W", "_", f"lvtorsion_{case_name}_{assumption}")


def variable_descriptions(model: TorsionStateSpace) -> dict[str, str]:
    """Signal name -> description, inputs first, then the outputs in value-reference order (from the
    output table, :mod:`modal_model.statespace.outputs`)."""
    signals_station = model.settings.get("input_station", "?")
    relative = model.settings.get("rigid_roll") == "exclude"
    out = {}
    ports = model.settings.get("input_ports", {})
    for name in model.input_units:
        at = ports.get(name, signals_station)
        out[name] = f"roll torque applied at station {at}" + (" (port)" if name in ports else "")
    signals = _signals(model)
    for o in model.outputs:
        text = o.description(signals, model.attach_station)
        if relative and o.motion:
            text += ", relative to the rigid-body roll (not in this FMU)"
        out[o.name] = text
    return out


def _signals(model: TorsionStateSpace) -> Signals:
    """The model's default input (its name and station) for the descriptions."""
    name = next(iter(model.input_units)).removesuffix("_torque")
    return Signals(model.settings.get("input_station", "?"), name)


#: The FMU's full provenance, in its resources folder (:func:`provenance`; ``lvtorsion fmu --info``).
PROVENANCE_FILE = "resources/lvtorsion.json"


def provenance(model: TorsionStateSpace, backend: str) -> str:
    """What produced the model (case, law, damping applied, settings, reduction with its error per
    output), the backend and the tool version, as JSON: the FMU's resources carry it."""
    meta = model.record() | {"backend": backend, "tool": f"lvtorsion {tool_version()}"}
    return json.dumps(meta, sort_keys=True, indent=1, default=_plain)


def summary_sentence(
    model: TorsionStateSpace, backend: str, parameters: Sequence[TunableParameter] = ()
) -> str:
    """The description attribute, one sentence for the people a simulator shows it to: case, law (with its
    temperature), states and the reduction's measured error, the tunable parameters, backend and tool."""
    reduction = model.settings.get("reduction", {})
    if reduction.get("method", "none") == "none":
        order = f"{model.nstates} states (full model)"
    else:
        error = reduction["max_measured_error_relative"]
        band = reduction.get("bandwidth_hz")
        inside = "" if band is None else f" up to {band:.4g} Hz"
        above = reduction.get("max_measured_error_above_band_relative")
        outside = "" if band is None or above is None else f", {above:.2g} above it"
        order = (
            f"{model.nstates} of {reduction['full_states']} states (measured error {error:.2g} of each "
            f"output's peak{inside}{outside})"
        )
    for p in parameters:
        order += f", {p.name} a parameter from {p.shown(p.low)} to {p.shown(p.high)}"
    return (
        f"lvtorsion torsion model of {model.case}, propellant {model.law.text()}, {order}, {backend} "
        f"backend, lvtorsion {tool_version()}; the full provenance is in {PROVENANCE_FILE} (lvtorsion fmu "
        "--info)."
    )


def _plain(value):
    """JSON for numpy scalars and arrays in the record."""
    return value.tolist() if isinstance(value, np.ndarray | np.generic) else str(value)


def model_guid(
    model: TorsionStateSpace, identifier: str, metadata: str, backend: str, extra: Mapping | None = None
) -> str:
    """A GUID that is a hash of the model (matrices, names, units, `extra` arrays such as a tunable model's
    terms), its provenance (`metadata`), the backend and the tool version: the same inputs always build the
    same FMU, a different model never shares a GUID."""
    digest = hashlib.sha256(f"{identifier}|{backend}|{tool_version()}|{metadata}".encode())
    for name, array in sorted((model.arrays() | dict(extra or {})).items()):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return str(uuid.UUID(digest.hexdigest()[:32]))


@dataclass(frozen=True)
class ContinuousStates:
    """The continuous states of a Model Exchange FMU and the model's sparsity (indices from 0).

    Attributes
    ----------
    names, descriptions : tuple of str
        One per state, in value-reference order; the derivative of ``x`` is named ``der(x)``.
    output_states, derivative_states : tuple of tuple of int
        Per output, per state derivative: the states it depends on.
    derivative_inputs : tuple of tuple of int
        Per state derivative: the inputs it depends on (an output's are where D is nonzero).
    """

    names: tuple[str, ...]
    descriptions: tuple[str, ...]
    output_states: tuple[tuple[int, ...], ...]
    derivative_states: tuple[tuple[int, ...], ...]
    derivative_inputs: tuple[tuple[int, ...], ...]


@dataclass(frozen=True)
class Identity:
    """What names one FMU, whatever the backend.

    Attributes
    ----------
    identifier, guid, description : str
        Model identifier, GUID (:func:`model_guid`) and description attribute (:func:`summary_sentence`).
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


@dataclass(frozen=True)
class Variable:
    """One scalar variable of either FMI version (value reference = its position)."""

    name: str
    causality: str
    description: str
    unit: str | None = None  # ours (UNITS)
    start: str | None = None
    initial: str | None = None
    derivative_of: int | None = None  # value reference of the state
    variability: str = "continuous"
    bounds: tuple[str, str] | None = None  # (min, max)
    display_unit: str | None = None


def parameter_variables(parameters: Sequence[TunableParameter]) -> list[Variable]:
    """A tunable model's parameters: fixed (set before initialization ends), with start, min and max."""
    return [
        Variable(
            p.name,
            "parameter",
            f"{p.description}; the model is right from {p.shown(p.low)} to {p.shown(p.high)}",
            p.unit,
            repr(p.start),
            "exact",
            variability="fixed",
            bounds=(repr(p.low), repr(p.high)),
            display_unit=p.display_unit,
        )
        for p in parameters
    ]


def variables(
    model: TorsionStateSpace,
    identity: Identity,
    states: ContinuousStates | None,
    parameters: Sequence[TunableParameter] = (),
) -> list[Variable]:
    """Inputs (start 0), outputs, then the states (start 0: at rest) and their derivatives, then the
    parameters."""
    units = {**model.input_units, **model.output_units}
    out = [
        Variable(
            name,
            "input" if name in model.input_units else "output",
            identity.descriptions[name],
            unit,
            "0" if name in model.input_units else None,
        )
        for name, unit in units.items()
    ]
    if states is not None:
        first = len(out)
        out += [
            Variable(n, "local", d, None, "0", "exact")
            for n, d in zip(states.names, states.descriptions, strict=True)
        ]
        out += [
            Variable(f"der({n})", "local", f"time derivative of {n}", derivative_of=first + k)
            for k, n in enumerate(states.names)
        ]
    return out + parameter_variables(parameters)


def unknowns(model: TorsionStateSpace, states: ContinuousStates | None) -> list[tuple[str, int, list[int]]]:
    """The model structure: (kind "output" or "derivative", value reference, the value references it
    depends on: inputs where D (or the mode's input weight) is nonzero, and states)."""
    m, n_signals = len(model.input_units), len(model.input_units) + len(model.output_units)
    n_states = len(states.names) if states is not None else 0
    out = []
    for k, row in enumerate(np.asarray(model.ss.D)):
        on = states.output_states[k] if states is not None else ()
        out.append(("output", m + k, [int(j) for j in np.flatnonzero(row)] + [n_signals + i for i in on]))
    for i in range(n_states):
        deps = [*states.derivative_inputs[i], *(n_signals + j for j in states.derivative_states[i])]
        out.append(("derivative", n_signals + n_states + i, deps))
    return out


def model_description(
    model: TorsionStateSpace,
    identity: Identity,
    *,
    generation_tool: str,
    cosimulation: Mapping[str, str],
    source_files: Sequence[str] = (),
    model_exchange: Mapping[str, str] | None = None,
    states: ContinuousStates | None = None,
    fmi_version: int = 2,
    parameters: Sequence[TunableParameter] = (),
) -> bytes:
    """The modelDescription.xml of `model` (co-simulation, and Model Exchange), as UTF-8 bytes.

    One function, long, because the XML's elements are written in the schema's order, top to bottom.

    Parameters
    ----------
    model : TorsionStateSpace
        Its inputs and outputs become the variables: value references 0..m-1 the inputs, m..m+n-1 the
        outputs, in the model's order; an output depends on an input where D has a nonzero entry (direct
        feedthrough).
    identity : Identity
    generation_tool : str
        Who generated it (the backend says which).
    cosimulation : mapping
        The backend's CoSimulation capability flags, as FMI attribute name -> "true"/"false".
    source_files : sequence of str
        Files under ``sources/`` (FMI 2.0 ``SourceFiles``), for a backend that ships its C code.
    model_exchange : mapping, optional
        The ModelExchange capability flags, for a backend that offers it; it then needs `states`.
    states : ContinuousStates, optional
        The states, after the outputs in value-reference order (start 0: at rest), then their
        derivatives; the outputs' dependencies then include the states.
    fmi_version : {2, 3}
        FMI 3.0 has the same variables and value references (``Float64``), the GUID as the instantiation
        token, dependencies by value reference, and the independent variable ``time`` last.
    parameters : sequence of TunableParameter
        A tunable model's parameters, after everything else (before FMI 3.0's ``time``): the state
        derivatives' initial values depend on them.
    """
    identifier = identity.identifier
    three = fmi_version == 3
    root = ElementTree.Element(
        "fmiModelDescription",
        fmiVersion="3.0" if three else "2.0",
        modelName=identifier,
        **({"instantiationToken": identity.guid} if three else {"guid": identity.guid}),
        description=identity.description,
        author="lvtorsion",
        version=tool_version(),
        generationTool=generation_tool,
        variableNamingConvention="structured",
    )
    interfaces = [("CoSimulation", cosimulation)]
    if model_exchange is not None:
        interfaces.insert(0, ("ModelExchange", model_exchange))
    for element, flags in interfaces:
        interface = ElementTree.SubElement(root, element, modelIdentifier=identifier, **flags)
        if source_files and not three:  # FMI 3.0 lists them in sources/buildDescription.xml only
            files = ElementTree.SubElement(interface, "SourceFiles")
            for name in source_files:
                ElementTree.SubElement(files, "File", name=name)
    listed = variables(model, identity, states, parameters)
    used = [v.unit for v in listed if v.unit] + (["s"] if three else [])
    definitions = ElementTree.SubElement(root, "UnitDefinitions")
    for ours in dict.fromkeys(used):
        name, exponents = UNITS[ours]
        unit = ElementTree.SubElement(definitions, "Unit", name=name)
        ElementTree.SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})
        for shown, (factor, offset) in DISPLAY_UNITS.get(ours, {}).items():
            ElementTree.SubElement(unit, "DisplayUnit", name=shown, factor=repr(factor), offset=repr(offset))
    categories = ElementTree.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES.items():
        ElementTree.SubElement(categories, "Category", name=name, description=text)
    if identity.experiment is not None:
        stop, step = identity.experiment
        ElementTree.SubElement(
            root, "DefaultExperiment", startTime="0", stopTime=repr(float(stop)), stepSize=repr(float(step))
        )
    elements = ElementTree.SubElement(root, "ModelVariables")
    for vr, v in enumerate(listed):
        attributes = {"name": v.name, "valueReference": str(vr), "description": v.description}
        attributes |= {"causality": v.causality, "variability": v.variability}
        if v.initial:
            attributes["initial"] = v.initial
        real = {}
        if v.unit:
            real["unit"] = UNITS[v.unit][0]
        if v.display_unit:
            real["displayUnit"] = v.display_unit
        if v.bounds:
            real["min"], real["max"] = v.bounds
        if v.start is not None:
            real["start"] = v.start
        if v.derivative_of is not None:  # FMI 2.0: the 1-based index of the state; 3.0: its value reference
            real["derivative"] = str(v.derivative_of if three else v.derivative_of + 1)
        if three:
            ElementTree.SubElement(elements, "Float64", attributes | real)
        else:
            ElementTree.SubElement(
                ElementTree.SubElement(elements, "ScalarVariable", attributes), "Real", real
            )
    if three:
        ElementTree.SubElement(
            elements,
            "Float64",
            name="time",
            valueReference=str(len(listed)),
            description="simulation time",
            causality="independent",
            variability="continuous",
            unit="s",
        )
    # FMI 2.0: dependencies and unknowns by 1-based position in ModelVariables (value reference + 1);
    # FMI 3.0: by value reference.
    ref = (lambda vr: str(vr)) if three else (lambda vr: str(vr + 1))
    structure = ElementTree.SubElement(root, "ModelStructure")
    found = unknowns(model, states)
    # Initially the derivatives depend on the parameters too (A does); afterwards they are fixed.
    tuned = list(range(len(listed) - len(parameters), len(listed)))
    initial_found = [(kind, vr, deps + tuned if kind == "derivative" else deps) for kind, vr, deps in found]

    def add(parent, tag, vr, deps):
        key = "valueReference" if three else "index"
        ElementTree.SubElement(parent, tag, {key: ref(vr), "dependencies": " ".join(map(ref, deps))})

    if three:
        for kind, vr, deps in found:
            add(structure, "Output" if kind == "output" else "ContinuousStateDerivative", vr, deps)
        for _, vr, deps in initial_found:
            add(structure, "InitialUnknown", vr, deps)
    else:
        outputs = ElementTree.SubElement(structure, "Outputs")
        derivatives = ElementTree.SubElement(structure, "Derivatives") if states is not None else None
        initial = ElementTree.SubElement(structure, "InitialUnknowns")
        for kind, vr, deps in found:
            add(outputs if kind == "output" else derivatives, "Unknown", vr, deps)
        for _, vr, deps in initial_found:
            add(initial, "Unknown", vr, deps)
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)
