"""The pythonfmu backend: an FMI 2.0 co-simulation FMU that runs the model in Python (numpy) at run time.

The FMU holds the slave module generated from :mod:`fmu_build.slave_template` and a copy of
:mod:`modal_model.statespace.zoh`, both under names unique to the case and assumption, the matrices as an .npz
resource, pythonfmu's C wrapper as the binary, and the modelDescription of
:func:`fmu_build.model_description.model_description` in place of the one pythonfmu writes (which has a
random, time-based GUID, its build time, no units and no InitialUnknowns).
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import numpy as np

from modal_model import tool_version
from modal_model.statespace import zoh
from modal_model.statespace.model import TorsionStateSpace
from modal_model.statespace.parametric import TunableStateSpace

from .model_description import Identity, model_description
from .slave_template import MODEL_FILE

TEMPLATE = Path(__file__).with_name("slave_template.py")
TEMPLATE_CLASS = "TorsionSlave"
STEPPER_IMPORT = "from modal_model.statespace.zoh import ZohStepper"

#: What this backend can do, as the CoSimulation element says it.
COSIMULATION = {
    "needsExecutionTool": "true",  # a Python with numpy where it runs
    "canHandleVariableCommunicationStepSize": "true",
    "canInterpolateInputs": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "true",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
}


def slave_source(identifier: str) -> str:
    """The template module's source with its slave class renamed to `identifier` and its stepper import
    pointed at the FMU's own copy ``<identifier>_zoh``."""
    source = TEMPLATE.read_text()
    pattern = rf"^class {TEMPLATE_CLASS}\(Fmi2Slave\):"
    if len(re.findall(pattern, source, flags=re.M)) != 1 or source.count(STEPPER_IMPORT) != 1:
        raise RuntimeError("slave template: expected one slave class and one stepper import")
    source = source.replace(STEPPER_IMPORT, f"from {identifier}_zoh import ZohStepper")
    return re.sub(pattern, f"class {identifier}(Fmi2Slave):", source, flags=re.M)


def build_pythonfmu(
    model: TorsionStateSpace | TunableStateSpace,
    tmp: Path,
    identity: Identity,
) -> Path:
    """Lay out and zip the pythonfmu FMU of `model` in the folder `tmp`; returns its path."""
    from pythonfmu import __version__ as pythonfmu_version
    from pythonfmu.builder import FmuBuilder

    identifier = identity.identifier
    script = tmp / f"{identifier}.py"
    script.write_text(slave_source(identifier))
    stepper = tmp / f"{identifier}_zoh.py"
    stepper.write_text(Path(zoh.__file__).read_text())
    fixed, parameters = model, ()
    if isinstance(model, TunableStateSpace):
        fixed, parameters = model.model, model.parameters
    np.savez(tmp / MODEL_FILE, **model.arrays(), guid=np.array(identity.guid))
    built = FmuBuilder.build_FMU(
        script, dest=tmp / "build" / f"{identifier}.fmu", project_files=[tmp / MODEL_FILE, stepper]
    )
    xml = model_description(
        fixed,
        identity,
        generation_tool=f"lvtorsion {tool_version()} (pythonfmu backend, PythonFMU {pythonfmu_version})",
        cosimulation=COSIMULATION,
        parameters=parameters,
    )
    final = tmp / "final.fmu"
    with zipfile.ZipFile(built) as source, zipfile.ZipFile(final, "w", zipfile.ZIP_DEFLATED) as target:
        for item in source.infolist():
            data = xml if item.filename == "modelDescription.xml" else source.read(item.filename)
            target.writestr(item, data)
    return final
